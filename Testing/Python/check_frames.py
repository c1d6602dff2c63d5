#!/usr/bin/env python3
"""Checks the PNG files of `tree-remodel animate` and `render --image`.

usage: check_frames.py frames DIR N    DIR holds exactly frame_0000.png .. frame_{N-1}.png
                                       (nothing else, no .tmp left), each a non-empty PNG,
                                       and no two consecutive frames are the same image.
       check_frames.py differ A.png B.png   the two files are PNGs with different content.
"""
import hashlib
import os
import sys

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"


def digest(path):
    with open(path, "rb") as f:
        data = f.read()
    if not data.startswith(PNG_SIGNATURE):
        sys.exit(f"{path} is not a PNG ({len(data)} bytes)")
    return hashlib.sha256(data).hexdigest()


def frames(folder, count):
    expected = [f"frame_{i:04d}.png" for i in range(count)]
    found = sorted(os.listdir(folder))
    if found != expected:
        sys.exit(f"{folder} holds {found[:8]}{'...' if len(found) > 8 else ''}, "
                 f"expected {expected[0]} .. {expected[-1]}")
    digests = [digest(os.path.join(folder, name)) for name in expected]
    for i in range(1, count):
        if digests[i] == digests[i - 1]:
            sys.exit(f"{expected[i - 1]} and {expected[i]} are the same image: the tree did not move")
    print(f"frames OK: {count} PNGs, {len(set(digests))} distinct")


def main():
    if len(sys.argv) == 4 and sys.argv[1] == "frames":
        frames(sys.argv[2], int(sys.argv[3]))
    elif len(sys.argv) == 4 and sys.argv[1] == "differ":
        if digest(sys.argv[2]) == digest(sys.argv[3]):
            sys.exit(f"{sys.argv[2]} and {sys.argv[3]} are the same image")
        print("images differ OK")
    else:
        sys.exit(__doc__)


if __name__ == "__main__":
    main()
