"""Writes an 8-bit RGBA PNG for the tests (no imaging library needed): the left half
opaque green, the right half fully transparent, like a leaf card's outline.
Usage: write_test_png.py OUT.png WIDTH HEIGHT"""
import struct
import sys
import zlib

out, width, height = sys.argv[1], int(sys.argv[2]), int(sys.argv[3])
row = b"".join(bytes((40, 160, 30, 255) if x < width // 2 else (0, 0, 0, 0)) for x in range(width))
raw = b"".join(b"\x00" + row for _ in range(height))


def chunk(kind, body):
    return struct.pack(">I", len(body)) + kind + body + struct.pack(">I", zlib.crc32(kind + body))


with open(out, "wb") as f:
    f.write(b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", width, height, 8, 6, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))
