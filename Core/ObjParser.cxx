// SPDX-License-Identifier: BSD-3-Clause
#include "ObjParser.h"
#include "ParallelFor.h"

#include <fast_float/fast_float.h>

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <limits>
#include <string_view>

namespace treeremodel
{
namespace
{

using Int64 = std::int64_t;
using Int32 = std::int32_t;

constexpr Int32 Unset = -1;         // chunk-local state not set yet: inherit it
constexpr Int32 NoNameDefault = -2; // `g` without a name: the "default" group
constexpr Int64 MaxIndex = std::numeric_limits<Int32>::max();

enum IndexKind
{
  KindVertex = 0,
  KindTexCoord = 1,
  KindNormal = 2
};

const char* const KindNames[3] = { "vertex", "texture coordinate", "normal" };

/// A reference whose validity depends on how many elements earlier chunks
/// define: valid iff that prefix count >= Need.
struct PendingCheck
{
  Int64 Line;  // chunk-local, 0-based
  Int64 Need;  // minimal prefix count
  Int64 Index; // as written
  Int64 Local; // chunk-local count at that face
  int Kind;
};

/// Current `g` / `o` name (chunk-local name ids, Unset = inherit).
struct GroupState
{
  Int32 G = Unset;
  Int32 O = Unset;
};

struct ChunkResult
{
  const char* Begin = nullptr;
  const char* End = nullptr;

  // The first chunk's arrays become the mesh's (Stitch appends the others),
  // so it reserves for the whole data and its FaceEnds starts with a 0.
  bool First = false;
  std::size_t ReserveBytes = 0; // data size to reserve the arrays for

  LargeVector<float> Positions;
  Int64 NumTexCoords = 0;
  Int64 NumNormals = 0;
  LargeVector<Int64> FaceEnds; // chunk-local corner end offset per face
  LargeVector<Int32> Corners;  // absolute, or chunk-relative where RelBits is set
  std::vector<std::uint64_t> RelBits;
  LargeVector<Int32> FaceState;  // index into States, Unset = state at chunk start
  LargeVector<Int32> FaceSmooth; // Unset = smoothing at chunk start
  LargeVector<Int64> FaceLine;   // chunk-local, 0-based
  std::vector<std::string> Names;
  std::vector<GroupState> States;
  bool HasG = false;
  Int32 LastSmooth = Unset;
  std::vector<PendingCheck> Pending;
  Int64 Lines = 0; // newlines in the chunk
  std::size_t Skipped = 0;

  bool Failed = false;
  Int64 ErrorLine = 0; // chunk-local, 0-based
  std::string ErrorWhat;
};

inline bool IsBlank(char c)
{
  return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v';
}

/// Control bytes that never occur in a text OBJ.
inline bool IsBadByte(unsigned char c)
{
  return c < 9 || (c > 13 && c < 32) || c == 127;
}

const char* FindBadByte(const char* p, const char* e)
{
  for (; p < e; ++p)
  {
    if (IsBadByte(static_cast<unsigned char>(*p)))
    {
      return p;
    }
  }
  return e;
}

/// True if the backslash at `p` joins the next physical line (or ends the data).
inline bool IsContinuation(const char* p, const char* e)
{
  const char* q = p + 1;
  if (q < e && *q == '\r')
  {
    ++q;
  }
  return q >= e || *q == '\n';
}

/// The chunk splitter's view of the same rule: a newline is a continuation if
/// the physical line ends in a backslash (optionally before a CR).
inline bool NewlineContinues(const char* nl, const char* lineStart)
{
  return (nl - 1 >= lineStart && nl[-1] == '\\') ||
    (nl - 2 >= lineStart && nl[-1] == '\r' && nl[-2] == '\\');
}

// The tokenizer's per-byte test: forced inline, since GCC's unit-growth budget otherwise
// leaves it a call in ChunkParser's hot loop (measured: 4 % more instructions per read).
#if defined(__GNUC__)
[[gnu::always_inline]]
#endif
inline bool
IsTokenEnd(const char* p, const char* e)
{
  return p >= e || IsBlank(*p) || *p == '\n' || *p == '#' || (*p == '\\' && IsContinuation(p, e));
}

inline const char* TokenEnd(const char* p, const char* e)
{
  while (!IsTokenEnd(p, e))
  {
    ++p;
  }
  return p;
}

/// Skips blanks and backslash continuations, counting the joined newlines.
inline void SkipBlanks(const char*& p, const char* e, Int64& line)
{
  for (;;)
  {
    while (p < e && IsBlank(*p))
    {
      ++p;
    }
    if (p < e && *p == '\\' && IsContinuation(p, e))
    {
      const char* q = p + 1;
      if (q < e && *q == '\r')
      {
        ++q;
      }
      if (q < e)
      {
        ++line;
        p = q + 1;
        continue;
      }
      p = e;
    }
    return;
  }
}

/// Moves `p` to the newline ending the logical line (or `e`).
inline void SkipLogicalLine(const char*& p, const char* e, Int64& line)
{
  for (;;)
  {
    const char* nl =
      static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(e - p)));
    if (!nl)
    {
      p = e;
      return;
    }
    if (!NewlineContinues(nl, p))
    {
      p = nl;
      return;
    }
    ++line;
    p = nl + 1;
  }
}

inline bool AtEndOfStatement(const char* p, const char* e)
{
  return p >= e || *p == '\n' || *p == '#';
}

/// A printable excerpt of a token for messages.
std::string Excerpt(const char* s, const char* e)
{
  const char* t = TokenEnd(s, e);
  if (t == s && s < e)
  {
    t = s + 1;
  }
  std::string out(s, static_cast<std::size_t>(std::min<std::ptrdiff_t>(t - s, 40)));
  for (char& c : out)
  {
    if (static_cast<unsigned char>(c) < 32 || c == 127)
    {
      c = '?';
    }
  }
  return out;
}

std::string HexByte(unsigned char c)
{
  const char* digits = "0123456789abcdef";
  std::string s = "0x";
  s += digits[c >> 4];
  s += digits[c & 15];
  return s;
}

/// Clinger's fast path for the common plain decimal ("-1.234567"): with at
/// most 7 significant digits and <= 10 decimals, one float division is exact
/// rounding, so the result equals fast_float's. Returns false to fall back.
inline bool ScalarNumber(const char*& p, const char* e, float& out)
{
  static const float pow10[] = {
    1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f, 1e8f, 1e9f, 1e10f
  };
  const char* q = p;
  const bool negative = q < e && *q == '-';
  q += negative;
  std::uint32_t m = 0;
  int digits = 0;
  const char* start = q;
  while (q < e && static_cast<unsigned char>(*q - '0') < 10 && digits < 8)
  {
    m = m * 10 + static_cast<std::uint32_t>(*q - '0');
    ++q;
    digits += (m != 0);
  }
  const char* intEnd = q;
  int decimals = 0;
  if (q < e && *q == '.')
  {
    ++q;
    while (q < e && static_cast<unsigned char>(*q - '0') < 10 && digits < 8)
    {
      m = m * 10 + static_cast<std::uint32_t>(*q - '0');
      ++q;
      ++decimals;
      digits += (m != 0);
    }
  }
  if ((q == intEnd && intEnd == start) || (q - start == 1 && *start == '.') || digits > 7 ||
    decimals > 10 || m >= (1u << 24) || !IsTokenEnd(q, e))
  {
    return false;
  }
  const float v = static_cast<float>(m) / pow10[decimals];
  out = negative ? -v : v;
  p = q;
  return true;
}

/// Index of the first byte of `v` (little-endian, 8 chars) that is not a
/// digit, or 8. Exact for the first non-digit (the digits before it borrow
/// and carry nothing), which is all that is used.
inline int DigitRun(std::uint64_t v)
{
  const std::uint64_t nonDigit =
    ((v - 0x3030303030303030ull) | (v + 0x4646464646464646ull)) & 0x8080808080808080ull;
  return nonDigit ? __builtin_ctzll(nonDigit) / 8 : 8;
}

/// Value of the first `n` (1..8) digit characters of `v`.
inline std::uint32_t DigitsValue(std::uint64_t v, int n)
{
  // Digits to the high bytes, zeros ("leading zeros") below, then the usual
  // three multiply steps of an 8-digit SWAR conversion.
  v = (v - 0x3030303030303030ull) << (8 * (8 - n));
  v = v * 10 + (v >> 8);
  v = (((v & 0x000000FF000000FFull) * 0x000F424000000064ull) +
        (((v >> 16) & 0x000000FF000000FFull) * 0x0000271000000001ull)) >>
    32;
  return static_cast<std::uint32_t>(v);
}

/// The same fast path for the usual "-d.dddddd", 8 bytes at a time. It takes
/// exactly what ScalarNumber takes (same mantissa, decimals and end), or
/// returns false and lets ScalarNumber decide.
inline bool SwarNumber(const char*& p, const char* e, float& out)
{
  if (e - p < 24)
  {
    return false; // near the end: the scalar loop never reads past `e`
  }
  static const float pow10[] = { 1e0f, 1e1f, 1e2f, 1e3f, 1e4f, 1e5f, 1e6f, 1e7f };
  static const std::uint64_t ipow10[] = { 1, 10, 100, 1000, 10000, 100000, 1000000, 10000000 };
  const char* q = p;
  const bool negative = *q == '-';
  q += negative;
  std::uint64_t v;
  std::memcpy(&v, q, 8);
  const int intDigits = DigitRun(v);
  if (intDigits == 8)
  {
    return false;
  }
  std::uint64_t m = intDigits ? DigitsValue(v, intDigits) : 0;
  q += intDigits;
  int decimals = 0;
  if (*q == '.')
  {
    ++q;
    std::memcpy(&v, q, 8);
    decimals = DigitRun(v);
    if (decimals == 8 || (intDigits == 0 && decimals == 0))
    {
      return false;
    }
    if (decimals)
    {
      m = m * ipow10[decimals] + DigitsValue(v, decimals);
    }
    q += decimals;
  }
  else if (intDigits == 0)
  {
    return false;
  }
  // At most 7 significant digits (ScalarNumber's `digits` is m's digit count).
  if (m >= 10000000 || !IsTokenEnd(q, e))
  {
    return false;
  }
  const float x = static_cast<float>(m) / pow10[decimals];
  out = negative ? -x : x;
  p = q;
  return true;
}

inline bool FastNumber(const char*& p, const char* e, float& out)
{
  return SwarNumber(p, e, out) || ScalarNumber(p, e, out);
}

class ChunkParser
{
public:
  ChunkParser(ChunkResult& result)
    : R(result)
    , P(result.Begin)
    , E(result.End)
  {
  }

  void Run()
  {
    this->Reserve();
    if (this->R.First)
    {
      this->R.FaceEnds.push_back(0);
    }
    Int64 line = 0;
    while (this->P < this->E)
    {
      SkipBlanks(this->P, this->E, line);
      if (this->P >= this->E)
      {
        break;
      }
      if (*this->P == '\n')
      {
        ++this->P;
        ++line;
        continue;
      }
      if (this->PlainVertex() || this->PlainFace(line))
      {
        continue;
      }
      this->StatementLine = line;
      this->StatementBegin = this->P;
      this->SkippedText = false;
      if (!this->Statement(line))
      {
        this->FailAtStatement(line);
        break;
      }
      // Strictly parsed text fails on control bytes by itself; only skipped
      // text (comments, names) needs a scan.
      if (this->SkippedText)
      {
        const char* bad = FindBadByte(this->StatementBegin, this->P);
        if (bad < this->P)
        {
          this->FailBinary(bad);
          break;
        }
      }
    }
    this->R.Lines = line;
  }

private:
  void Reserve()
  {
    // Estimate counts from a sample; the vectors still grow if it is off.
    // Untouched capacity costs no memory, only address space.
    const std::size_t size = static_cast<std::size_t>(this->E - this->P);
    const std::size_t sampleSize = std::min<std::size_t>(size, 1 << 18);
    const std::size_t reserveSize = std::max(size, this->R.ReserveBytes);
    std::size_t verts = 0, faces = 0, blanks = 0;
    const char* s = this->P;
    const char* se = this->P + sampleSize;
    while (s < se)
    {
      const char* nl =
        static_cast<const char*>(std::memchr(s, '\n', static_cast<std::size_t>(se - s)));
      const char* le = nl ? nl : se;
      if (le - s >= 2 && IsBlank(s[1]))
      {
        if (s[0] == 'v')
        {
          ++verts;
        }
        else if (s[0] == 'f')
        {
          ++faces;
          blanks += static_cast<std::size_t>(std::count(s + 1, le, ' '));
        }
      }
      s = le + 1;
    }
    // A generous margin for the first chunk: growing it would copy everything.
    const double margin = reserveSize > size ? 1.2 : 1.05;
    const double scale = sampleSize ? margin * static_cast<double>(reserveSize) / sampleSize : 0.0;
    auto est = [scale](std::size_t n) { return static_cast<std::size_t>(n * scale) + 16; };
    this->R.Positions.reserve(3 * est(verts));
    this->R.FaceEnds.reserve(est(faces) + 1);
    this->R.FaceState.reserve(est(faces));
    this->R.FaceSmooth.reserve(est(faces));
    this->R.FaceLine.reserve(est(faces));
    this->R.Corners.reserve(est(blanks));
  }

  // Xfrog files are almost all "v x y z" and "f a b c d" lines with single
  // spaces. These two take exactly those (and nothing that could be an error)
  // without the general statement machinery, leaving P at the newline; any
  // other line is left untouched for Statement().

  bool PlainVertex()
  {
    const char* q = this->P;
    if (this->E - q < 2 || q[0] != 'v' || q[1] != ' ')
    {
      return false;
    }
    q += 2;
    float xyz[3];
    for (int i = 0; i < 3; ++i)
    {
      if (!SwarNumber(q, this->E, xyz[i]) || q >= this->E || *q != (i < 2 ? ' ' : '\n'))
      {
        return false;
      }
      q += i < 2;
    }
    this->R.Positions.insert(this->R.Positions.end(), xyz, xyz + 3);
    this->P = q;
    return true;
  }

  /// Positive indices without '/', 3 to 8 corners.
  bool PlainFace(Int64 line)
  {
    const char* q = this->P;
    if (this->E - q < 2 || q[0] != 'f' || q[1] != ' ')
    {
      return false;
    }
    q += 2;
    constexpr int MaxCorners = 8;
    Int64 index[MaxCorners];
    int n = 0;
    for (;;)
    {
      // 1 to 8 digits, 8 bytes at a time. Index 0, longer indices and
      // everything else odd go the general way, which reports them.
      if (this->E - q < 16 || n == MaxCorners)
      {
        return false;
      }
      std::uint64_t bytes;
      std::memcpy(&bytes, q, 8);
      const int digits = DigitRun(bytes);
      if (digits == 0 || digits == 8)
      {
        return false;
      }
      const Int64 v = DigitsValue(bytes, digits);
      q += digits;
      if (v == 0)
      {
        return false;
      }
      index[n++] = v;
      if (*q == '\n')
      {
        break;
      }
      if (*q != ' ')
      {
        return false;
      }
      ++q;
    }
    if (n < 3)
    {
      return false;
    }
    this->StatementLine = line;
    const Int64 nv = static_cast<Int64>(this->R.Positions.size() / 3);
    for (int k = 0; k < n; ++k)
    {
      Int64 abs = 0;
      this->Resolve(index[k], nv, KindVertex, abs, line); // cannot fail here
      this->R.Corners.push_back(static_cast<Int32>(abs));
    }
    this->R.FaceEnds.push_back(static_cast<Int64>(this->R.Corners.size()));
    this->R.FaceState.push_back(this->CurrentState);
    this->R.FaceSmooth.push_back(this->R.LastSmooth);
    this->R.FaceLine.push_back(line);
    this->P = q;
    return true;
  }

  bool Fail(std::string what)
  {
    this->Error = std::move(what);
    return false;
  }

  void FailAtStatement(Int64 line)
  {
    // Garbage bytes explain most parse errors: report them as such.
    const char* p = this->P < this->E ? this->P : this->E;
    SkipLogicalLine(p, this->E, line);
    const char* bad = FindBadByte(this->StatementBegin, p);
    if (bad < p)
    {
      this->FailBinary(bad);
      return;
    }
    this->R.Failed = true;
    this->R.ErrorLine = this->StatementLine;
    this->R.ErrorWhat = std::move(this->Error);
  }

  void FailBinary(const char* bad)
  {
    this->R.Failed = true;
    this->R.ErrorLine = this->StatementLine;
    this->R.ErrorWhat =
      "binary data (control byte " + HexByte(static_cast<unsigned char>(*bad)) + ")";
  }

  /// Skips the rest of the logical line, to be checked for binary data.
  void SkipRest(Int64& line)
  {
    SkipLogicalLine(this->P, this->E, line);
    this->SkippedText = true;
  }

  bool Statement(Int64& line)
  {
    const char* k = this->P;
    if (*k == '#')
    {
      this->SkipRest(line);
      return true;
    }
    const char* ke = TokenEnd(k, this->E);
    const std::size_t len = static_cast<std::size_t>(ke - k);
    this->P = ke;
    if (len == 1)
    {
      switch (*k)
      {
        case 'v':
          return this->Vertex(line);
        case 'f':
          return this->Face(line);
        case 'g':
          return this->Group(line, true);
        case 'o':
          return this->Group(line, false);
        case 's':
          return this->Smoothing(line);
        case 'l':
        case 'p':
          ++this->R.Skipped;
          this->SkipRest(line);
          return true;
        default:
          break;
      }
    }
    else if (len == 2 && k[0] == 'v' && k[1] == 't')
    {
      return this->TexCoord(line);
    }
    else if (len == 2 && k[0] == 'v' && k[1] == 'n')
    {
      return this->Normal(line);
    }
    const std::string key(k, len);
    if (key == "usemtl" || key == "mtllib")
    {
      // Materials do not matter for the skeleton.
      this->SkipRest(line);
      return true;
    }
    static const char* const skipped[] = { "vp",
      "cstype",
      "deg",
      "curv",
      "curv2",
      "surf",
      "parm",
      "trim",
      "hole",
      "scrv",
      "sp",
      "end",
      "con",
      "mg",
      "bmat",
      "step",
      "ctech",
      "stech",
      "lod",
      "bevel",
      "c_interp",
      "d_interp",
      "shadow_obj",
      "trace_obj",
      "maplib",
      "usemap" };
    for (const char* s : skipped)
    {
      if (key == s)
      {
        ++this->R.Skipped;
        this->SkipRest(line);
        return true;
      }
    }
    return this->Fail("unknown statement '" + Excerpt(k, this->E) + "'");
  }

  bool Number(float& out)
  {
    if (FastNumber(this->P, this->E, out))
    {
      return true;
    }
    const char* s = this->P;
    const char* p = s;
    if (p < this->E && *p == '+' && p + 1 < this->E && p[1] != '-')
    {
      ++p; // fast_float rejects a leading '+'
    }
    auto r = fast_float::from_chars(p, this->E, out);
    if (r.ec != std::errc() || r.ptr == p || !IsTokenEnd(r.ptr, this->E))
    {
      return this->Fail("malformed number '" + Excerpt(s, this->E) + "'");
    }
    if (!std::isfinite(out))
    {
      const char c = *(p + (*p == '-'));
      const bool named = c == 'i' || c == 'I' || c == 'n' || c == 'N';
      return this->Fail(std::string(named ? "non-finite number '" : "number out of range '") +
        Excerpt(s, this->E) + "'");
    }
    this->P = r.ptr;
    return true;
  }

  /// Reads up to `maxCount` numbers to the end of the statement.
  bool Numbers(Int64& line, float* out, int maxCount, int& count, const char* what)
  {
    count = 0;
    for (;;)
    {
      SkipBlanks(this->P, this->E, line);
      if (AtEndOfStatement(this->P, this->E))
      {
        break;
      }
      if (count == maxCount)
      {
        return this->Fail(std::string("too many numbers in '") + what + "' (unexpected '" +
          Excerpt(this->P, this->E) + "')");
      }
      if (!this->Number(out[count]))
      {
        return false;
      }
      ++count;
    }
    return this->EndStatement(line);
  }

  bool EndStatement(Int64& line)
  {
    SkipBlanks(this->P, this->E, line);
    if (this->P < this->E && *this->P == '#')
    {
      this->SkipRest(line);
    }
    else if (this->P < this->E && *this->P != '\n')
    {
      return this->Fail("unexpected '" + Excerpt(this->P, this->E) + "'");
    }
    return true;
  }

  bool Vertex(Int64& line)
  {
    float xyz[6];
    int n = 0;
    if (!this->Numbers(line, xyz, 6, n, "v"))
    {
      return false;
    }
    // x y z, x y z w, or x y z r g b (vertex colours).
    if (n < 3)
    {
      return this->Fail("missing coordinates in 'v' (" + std::to_string(n) + " of 3)");
    }
    if (n != 3 && n != 4 && n != 6)
    {
      return this->Fail("'v' takes 3, 4 or 6 numbers, not " + std::to_string(n));
    }
    this->R.Positions.insert(this->R.Positions.end(), xyz, xyz + 3);
    return true;
  }

  bool TexCoord(Int64& line)
  {
    float uvw[3];
    int n = 0;
    if (!this->Numbers(line, uvw, 3, n, "vt"))
    {
      return false;
    }
    if (n < 1)
    {
      return this->Fail("missing coordinates in 'vt'");
    }
    ++this->R.NumTexCoords;
    return true;
  }

  bool Normal(Int64& line)
  {
    float xyz[3];
    int n = 0;
    if (!this->Numbers(line, xyz, 3, n, "vn"))
    {
      return false;
    }
    if (n != 3)
    {
      return this->Fail("missing coordinates in 'vn' (" + std::to_string(n) + " of 3)");
    }
    ++this->R.NumNormals;
    return true;
  }

  /// Reads one index; false if there are no digits.
  bool Index(Int64& value)
  {
    const char* p = this->P;
    bool negative = false;
    if (p < this->E && *p == '-')
    {
      negative = true;
      ++p;
    }
    const char* digits = p;
    Int64 v = 0;
    while (p < this->E && static_cast<unsigned char>(*p - '0') < 10)
    {
      if (v <= MaxIndex + 1)
      {
        v = v * 10 + (*p - '0');
      }
      ++p;
    }
    if (p == digits)
    {
      return false;
    }
    this->P = p;
    value = negative ? -v : v;
    return true;
  }

  /// Checks `raw` against the chunk-local count; defers what depends on
  /// earlier chunks. Returns the index, chunk-relative if `raw` < 0.
  bool Resolve(Int64 raw, Int64 local, int kind, Int64& resolved, Int64 line)
  {
    if (raw == 0)
    {
      return this->Fail(std::string(KindNames[kind]) + " index 0 is invalid (indices start at 1)");
    }
    if (raw > MaxIndex || raw < -MaxIndex)
    {
      // Index() stops accumulating past the limit, so `raw` is not the file's
      // number: name the limit instead of quoting a number the file does not hold.
      return this->Fail(std::string(KindNames[kind]) + " index beyond " + (raw < 0 ? "-" : "") +
        std::to_string(MaxIndex) + " out of range");
    }
    Int64 need;
    if (raw > 0)
    {
      resolved = raw - 1;
      need = raw - local;
    }
    else
    {
      resolved = local + raw;
      need = -resolved;
    }
    if (need > this->MaxNeed[kind])
    {
      // Later checks with a smaller need can only fail if this one does.
      this->MaxNeed[kind] = need;
      this->R.Pending.push_back(PendingCheck{ line, need, raw, local, kind });
    }
    return true;
  }

  bool Face(Int64& line)
  {
    const Int64 nv = static_cast<Int64>(this->R.Positions.size() / 3);
    const std::size_t first = this->R.Corners.size();
    for (;;)
    {
      SkipBlanks(this->P, this->E, line);
      if (AtEndOfStatement(this->P, this->E))
      {
        break;
      }
      const char* s = this->P;
      Int64 v = 0, vt = 0, vn = 0, abs = 0;
      bool hasVt = false, hasVn = false;
      if (!this->Index(v))
      {
        return this->Fail("malformed face vertex '" + Excerpt(s, this->E) + "'");
      }
      if (this->P < this->E && *this->P == '/')
      {
        ++this->P;
        if (this->P < this->E && *this->P == '/')
        {
          ++this->P;
          hasVn = true;
          if (!this->Index(vn))
          {
            return this->Fail("malformed face vertex '" + Excerpt(s, this->E) + "'");
          }
        }
        else
        {
          hasVt = true;
          if (!this->Index(vt))
          {
            return this->Fail("malformed face vertex '" + Excerpt(s, this->E) + "'");
          }
          if (this->P < this->E && *this->P == '/')
          {
            ++this->P;
            hasVn = true;
            if (!this->Index(vn))
            {
              return this->Fail("malformed face vertex '" + Excerpt(s, this->E) + "'");
            }
          }
        }
      }
      if (!IsTokenEnd(this->P, this->E))
      {
        return this->Fail("malformed face vertex '" + Excerpt(s, this->E) + "'");
      }
      if (!this->Resolve(v, nv, KindVertex, abs, this->StatementLine))
      {
        return false;
      }
      if (v < 0)
      {
        const std::size_t bit = this->R.Corners.size();
        if (this->R.RelBits.size() <= bit / 64)
        {
          this->R.RelBits.resize(
            std::max<std::size_t>(bit / 64 + 1, this->R.RelBits.size() * 2), 0);
        }
        this->R.RelBits[bit / 64] |= std::uint64_t(1) << (bit % 64);
      }
      this->R.Corners.push_back(static_cast<Int32>(abs));
      Int64 ignored;
      if (hasVt &&
        !this->Resolve(vt, this->R.NumTexCoords, KindTexCoord, ignored, this->StatementLine))
      {
        return false;
      }
      if (hasVn && !this->Resolve(vn, this->R.NumNormals, KindNormal, ignored, this->StatementLine))
      {
        return false;
      }
    }
    if (this->R.Corners.size() - first < 3)
    {
      return this->Fail("face with fewer than 3 vertices");
    }
    this->R.FaceEnds.push_back(static_cast<Int64>(this->R.Corners.size()));
    this->R.FaceState.push_back(this->CurrentState);
    this->R.FaceSmooth.push_back(this->R.LastSmooth);
    this->R.FaceLine.push_back(this->StatementLine);
    return true;
  }

  bool Group(Int64& line, bool isG)
  {
    SkipBlanks(this->P, this->E, line);
    Int32 name = NoNameDefault;
    if (!AtEndOfStatement(this->P, this->E))
    {
      const char* s = this->P;
      this->P = TokenEnd(s, this->E);
      name = static_cast<Int32>(this->R.Names.size());
      this->R.Names.emplace_back(s, this->P);
    }
    // Further names are allowed (a face in several groups); we keep the first.
    this->SkipRest(line);
    GroupState state = this->R.States.empty() || this->CurrentState == Unset
      ? GroupState{}
      : this->R.States[static_cast<std::size_t>(this->CurrentState)];
    (isG ? state.G : state.O) = name;
    this->R.HasG = this->R.HasG || isG;
    this->CurrentState = static_cast<Int32>(this->R.States.size());
    this->R.States.push_back(state);
    return true;
  }

  bool Smoothing(Int64& line)
  {
    SkipBlanks(this->P, this->E, line);
    if (AtEndOfStatement(this->P, this->E))
    {
      return this->Fail("missing smoothing group in 's'");
    }
    const char* s = this->P;
    const char* t = TokenEnd(s, this->E);
    Int64 value = 0;
    if (t - s == 3 && std::memcmp(s, "off", 3) == 0)
    {
      this->P = t;
    }
    else if (!(*s != '-' && this->Index(value)) || this->P != t || value > MaxIndex)
    {
      return this->Fail("bad smoothing group '" + Excerpt(s, this->E) + "'");
    }
    this->R.LastSmooth = static_cast<Int32>(value);
    return this->EndStatement(line);
  }

  ChunkResult& R;
  const char* P;
  const char* E;
  const char* StatementBegin = nullptr;
  bool SkippedText = false;
  Int64 StatementLine = 0;
  Int32 CurrentState = Unset;
  Int64 MaxNeed[3] = { 0, 0, 0 };
  std::string Error;
};

std::vector<ChunkResult> ParseChunks(const char* data,
  std::size_t size,
  const ObjParseOptions& options)
{
  std::size_t n = ResolveThreadCount(options.NumThreads);
  if (options.NumThreads <= 0)
  {
    // Threads are not worth it for small files.
    n = std::min(n, size / (1 << 20) + 1);
  }
  n = std::max<std::size_t>(1, std::min<std::size_t>(n, 256));
  std::vector<ChunkResult> chunks(n);
  const char* e = data + size;
  const char* prev = data;
  for (std::size_t i = 0; i < n; ++i)
  {
    const char* end = e;
    if (i + 1 < n)
    {
      // Split after a newline that is not a continuation.
      const char* p = std::max(prev, data + size / n * (i + 1));
      end = e;
      while (p < e)
      {
        const char* nl =
          static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(e - p)));
        if (!nl)
        {
          break;
        }
        if (!NewlineContinues(nl, data))
        {
          end = nl + 1;
          break;
        }
        p = nl + 1;
      }
    }
    chunks[i].Begin = prev;
    chunks[i].End = end;
    chunks[i].First = i == 0;
    chunks[i].ReserveBytes = i == 0 ? size : 0;
    prev = end;
  }
  ParallelJobs(n, [&chunks](std::size_t i) { ChunkParser(chunks[i]).Run(); });
  return chunks;
}

/// Group name -> index, open addressing over views of strings that outlive
/// it. Sized once for every name a file can hold: no rehash, and no
/// allocation per name (unlike std::unordered_map, whose nodes are costly to
/// allocate and first touch for ~10^5 groups).
class NameIndex
{
public:
  struct Slot
  {
    const char* Data = nullptr;
    std::size_t Size = 0;
    Int32 Index = -1; // -1: empty
  };

  explicit NameIndex(std::size_t maxNames)
  {
    std::size_t n = 16;
    while (n < 2 * maxNames)
    {
      n *= 2;
    }
    this->Slots.resize(n);
    this->Mask = n - 1;
  }

  /// The slot holding `name`, or the empty one where it belongs.
  Slot& Lookup(std::string_view name)
  {
    std::uint64_t h = 1469598103934665603ull; // FNV-1a
    for (const char c : name)
    {
      h = (h ^ static_cast<unsigned char>(c)) * 1099511628211ull;
    }
    for (std::size_t i = static_cast<std::size_t>(h) & this->Mask;; i = (i + 1) & this->Mask)
    {
      Slot& slot = this->Slots[i];
      if (slot.Index < 0 || std::string_view(slot.Data, slot.Size) == name)
      {
        return slot;
      }
    }
  }

private:
  std::vector<Slot> Slots;
  std::size_t Mask = 0;
};

std::string LineError(const std::string& name, Int64 line, const std::string& what)
{
  return name + ":" + std::to_string(line) + ": " + what;
}

/// Running totals of the chunks before chunk i: where its values go in the mesh.
struct ChunkPrefix
{
  Int64 V = 0, T = 0, N = 0, Lines = 0, Faces = 0, Corners = 0;
};

/// Pass 1: sums each chunk's counts, failing at the first chunk with an error (an
/// index it could not check alone, then its own parse error).
bool CountChunks(const std::vector<ChunkResult>& chunks,
  const std::string& name,
  std::vector<ChunkPrefix>& prefix,
  std::string& error)
{
  const std::size_t n = chunks.size();
  prefix.assign(n + 1, ChunkPrefix());
  for (std::size_t i = 0; i < n; ++i)
  {
    const ChunkResult& c = chunks[i];
    const ChunkPrefix& p = prefix[i];
    const Int64 have[3] = { p.V, p.T, p.N };
    for (const PendingCheck& check : c.Pending)
    {
      if (check.Need > have[check.Kind])
      {
        const Int64 defined = std::max<Int64>(0, have[check.Kind] + check.Local);
        error = LineError(name,
          p.Lines + check.Line + 1,
          std::string(KindNames[check.Kind]) + " index " + std::to_string(check.Index) +
            " out of range (" + std::to_string(defined) + " defined so far)");
        return false;
      }
    }
    if (c.Failed)
    {
      error = LineError(name, p.Lines + c.ErrorLine + 1, c.ErrorWhat);
      return false;
    }
    ChunkPrefix& q = prefix[i + 1];
    q.V = p.V + static_cast<Int64>(c.Positions.size() / 3);
    q.T = p.T + c.NumTexCoords;
    q.N = p.N + c.NumNormals;
    q.Lines = p.Lines + c.Lines;
    q.Faces = p.Faces + static_cast<Int64>(c.FaceEnds.size() - (c.First ? 1 : 0));
    q.Corners = p.Corners + static_cast<Int64>(c.Corners.size());
  }
  const ChunkPrefix& total = prefix[n];
  if (total.V > MaxIndex)
  {
    error = name + ": too many vertices (" + std::to_string(total.V) + ")";
    return false;
  }
  return true;
}

/// Each chunk's group states as mesh group indices, and the group and
/// smoothing group in force where each chunk starts.
struct ResolvedGroups
{
  std::vector<std::vector<Int32>> StateGroup;
  std::vector<Int32> StartGroup, StartSmooth;
};

/// Pass 2: interns the group names in file order into mesh.GroupNames and
/// resolves the states each chunk left unset from the chunks before it.
/// `g` wins; `o` names groups only in files without any `g`.
ResolvedGroups ResolveGroups(std::vector<ChunkResult>& chunks, ObjMesh& mesh)
{
  const std::size_t n = chunks.size();
  bool hasG = false;
  for (const ChunkResult& c : chunks)
  {
    hasG = hasG || c.HasG;
  }
  std::size_t numNames = 1;
  for (const ChunkResult& c : chunks)
  {
    numNames += c.Names.size();
  }
  // Reserved in full, so GroupNames never moves its strings: the index keys
  // are views of them (no second copy of every name).
  mesh.GroupNames.reserve(numNames);
  mesh.GroupNames.assign(1, "default");
  NameIndex groupIndex(numNames);
  groupIndex.Lookup(mesh.GroupNames[0]) =
    NameIndex::Slot{ mesh.GroupNames[0].data(), mesh.GroupNames[0].size(), 0 };
  auto intern = [&](const std::string& s)
  {
    NameIndex::Slot& slot = groupIndex.Lookup(s);
    if (slot.Index < 0)
    {
      mesh.GroupNames.push_back(s); // a copy: states may name it again
      const std::string& kept = mesh.GroupNames.back();
      slot =
        NameIndex::Slot{ kept.data(), kept.size(), static_cast<Int32>(mesh.GroupNames.size() - 1) };
    }
    return slot.Index;
  };
  ResolvedGroups groups;
  groups.StateGroup.resize(n);
  groups.StartGroup.resize(n);
  groups.StartSmooth.resize(n);
  Int32 carriedG = 0, carriedO = 0, carriedSmooth = 0; // resolved: group index / smoothing
  for (std::size_t i = 0; i < n; ++i)
  {
    ChunkResult& c = chunks[i];
    groups.StartGroup[i] = hasG ? carriedG : carriedO;
    groups.StartSmooth[i] = carriedSmooth;
    Int32 g = carriedG, o = carriedO;
    groups.StateGroup[i].resize(c.States.size());
    for (std::size_t s = 0; s < c.States.size(); ++s)
    {
      const GroupState& st = c.States[s];
      auto resolve = [&](Int32 local, Int32 inherited) -> Int32
      {
        if (local == Unset)
        {
          return inherited;
        }
        return local == NoNameDefault ? 0 : intern(c.Names[static_cast<std::size_t>(local)]);
      };
      const Int32 sg = hasG ? resolve(st.G, carriedG) : carriedG;
      const Int32 so = hasG ? carriedO : resolve(st.O, carriedO);
      groups.StateGroup[i][s] = hasG ? sg : so;
      g = sg;
      o = so;
    }
    carriedG = g;
    carriedO = o;
    if (c.LastSmooth != Unset)
    {
      carriedSmooth = c.LastSmooth;
    }
    std::vector<std::string>().swap(c.Names);
  }
  return groups;
}

// Pass 3 moves the first chunk's arrays into the mesh (its values are already
// final or are fixed in place), grows them without filling (every value is
// written) and appends the other chunks array by array. Each array of the
// chunks is freed once copied: the peak stays near one copy of the data plus
// its largest array.

/// Runs fn(i, begin, end) over every chunk i's count(i) values, each chunk's
/// values split over all threads (not one chunk per thread): chunk 0 is in
/// place already, and the first touch of the grown arrays costs more than the
/// copy itself.
template<typename Count, typename Fn>
void EachPart(std::size_t n, Count count, Fn fn)
{
  ParallelJobs(n,
    [&](std::size_t t)
    {
      for (std::size_t i = 0; i < n; ++i)
      {
        const std::size_t m = count(i);
        fn(i, m * t / n, m * (t + 1) / n);
      }
    });
}

void AppendPositions(std::vector<ChunkResult>& chunks,
  const std::vector<ChunkPrefix>& prefix,
  ObjMesh& mesh)
{
  mesh.Positions = std::move(chunks[0].Positions);
  mesh.Positions.resize_uninitialized(static_cast<std::size_t>(prefix.back().V) * 3);
  EachPart(
    chunks.size(),
    [&](std::size_t i) { return i > 0 ? chunks[i].Positions.size() : 0; },
    [&](std::size_t i, std::size_t b, std::size_t e)
    {
      std::copy(chunks[i].Positions.begin() + b,
        chunks[i].Positions.begin() + e,
        mesh.Positions.begin() + prefix[i].V * 3 + b);
    });
  for (ChunkResult& c : chunks)
  {
    LargeVector<float>().swap(c.Positions);
  }
}

/// Shifts the corners stored chunk-relative (RelBits) by the vertices before the
/// chunk. Chunk 0's need no shift (no vertices before it).
void AppendCorners(std::vector<ChunkResult>& chunks,
  const std::vector<ChunkPrefix>& prefix,
  ObjMesh& mesh)
{
  mesh.FaceVertices = std::move(chunks[0].Corners);
  mesh.FaceVertices.resize_uninitialized(static_cast<std::size_t>(prefix.back().Corners));
  EachPart(
    chunks.size(),
    [&](std::size_t i) { return i > 0 ? chunks[i].Corners.size() : 0; },
    [&](std::size_t i, std::size_t b, std::size_t e)
    {
      const ChunkResult& c = chunks[i];
      Int32* out = mesh.FaceVertices.data() + prefix[i].Corners;
      const Int32 add = static_cast<Int32>(prefix[i].V);
      for (std::size_t k = b; k < e; ++k)
      {
        const bool rel = k / 64 < c.RelBits.size() && ((c.RelBits[k / 64] >> (k % 64)) & 1);
        out[k] = c.Corners[k] + (rel ? add : 0);
      }
    });
  for (ChunkResult& c : chunks)
  {
    LargeVector<Int32>().swap(c.Corners);
    std::vector<std::uint64_t>().swap(c.RelBits);
  }
}

/// Chunk 0's FaceEnds already start with 0 and need no shift.
void AppendFaceOffsets(std::vector<ChunkResult>& chunks,
  const std::vector<ChunkPrefix>& prefix,
  ObjMesh& mesh)
{
  mesh.FaceOffsets = std::move(chunks[0].FaceEnds);
  mesh.FaceOffsets.resize_uninitialized(static_cast<std::size_t>(prefix.back().Faces) + 1);
  EachPart(
    chunks.size(),
    [&](std::size_t i) { return i > 0 ? chunks[i].FaceEnds.size() : 0; },
    [&](std::size_t i, std::size_t b, std::size_t e)
    {
      Int64* out = mesh.FaceOffsets.data() + prefix[i].Faces + 1;
      for (std::size_t k = b; k < e; ++k)
      {
        out[k] = chunks[i].FaceEnds[k] + prefix[i].Corners;
      }
    });
  for (ChunkResult& c : chunks)
  {
    LargeVector<Int64>().swap(c.FaceEnds);
  }
}

/// Replaces each face's chunk-local group state and smoothing by the resolved
/// mesh values.
void AppendFaceGroups(std::vector<ChunkResult>& chunks,
  const std::vector<ChunkPrefix>& prefix,
  const ResolvedGroups& groups,
  ObjMesh& mesh)
{
  const std::size_t totalFaces = static_cast<std::size_t>(prefix.back().Faces);
  const std::size_t firstFaces = chunks[0].FaceState.size();
  mesh.FaceGroup = std::move(chunks[0].FaceState);
  mesh.FaceGroup.resize_uninitialized(totalFaces);
  mesh.FaceSmoothing = std::move(chunks[0].FaceSmooth);
  mesh.FaceSmoothing.resize_uninitialized(totalFaces);
  EachPart(
    chunks.size(),
    [&](std::size_t i) { return i == 0 ? firstFaces : chunks[i].FaceState.size(); },
    [&](std::size_t i, std::size_t b, std::size_t e)
    {
      const ChunkResult& c = chunks[i];
      Int32* group = mesh.FaceGroup.data() + prefix[i].Faces;
      Int32* smooth = mesh.FaceSmoothing.data() + prefix[i].Faces;
      // Chunk 0 is resolved in place (each value read before it is written).
      const Int32* state = i == 0 ? group : c.FaceState.data();
      const Int32* smoothIn = i == 0 ? smooth : c.FaceSmooth.data();
      for (std::size_t k = b; k < e; ++k)
      {
        const Int32 st = state[k];
        group[k] =
          st == Unset ? groups.StartGroup[i] : groups.StateGroup[i][static_cast<std::size_t>(st)];
        const Int32 sm = smoothIn[k];
        smooth[k] = sm == Unset ? groups.StartSmooth[i] : sm;
      }
    });
  for (ChunkResult& c : chunks)
  {
    LargeVector<Int32>().swap(c.FaceState);
    LargeVector<Int32>().swap(c.FaceSmooth);
  }
}

/// Chunk-local 0-based face lines become the file's 1-based lines.
void AppendFaceLines(std::vector<ChunkResult>& chunks,
  const std::vector<ChunkPrefix>& prefix,
  ObjMesh& mesh)
{
  const std::size_t firstLines = chunks[0].FaceLine.size();
  mesh.FaceLine = std::move(chunks[0].FaceLine);
  mesh.FaceLine.resize_uninitialized(static_cast<std::size_t>(prefix.back().Faces));
  EachPart(
    chunks.size(),
    [&](std::size_t i) { return i == 0 ? firstLines : chunks[i].FaceLine.size(); },
    [&](std::size_t i, std::size_t b, std::size_t e)
    {
      Int64* out = mesh.FaceLine.data() + prefix[i].Faces;
      const Int64* in = i == 0 ? out : chunks[i].FaceLine.data();
      for (std::size_t k = b; k < e; ++k)
      {
        out[k] = in[k] + prefix[i].Lines + 1;
      }
    });
  for (ChunkResult& c : chunks)
  {
    LargeVector<Int64>().swap(c.FaceLine);
  }
}

/// Joins the chunks parsed in parallel into one mesh, in file order.
bool Stitch(std::vector<ChunkResult>& chunks,
  const std::string& name,
  ObjMesh& mesh,
  std::string& error)
{
  std::vector<ChunkPrefix> prefix;
  if (!CountChunks(chunks, name, prefix, error))
  {
    return false;
  }
  const ResolvedGroups groups = ResolveGroups(chunks, mesh);
  mesh.NumTexCoords = static_cast<std::size_t>(prefix.back().T);
  mesh.NumNormals = static_cast<std::size_t>(prefix.back().N);
  AppendPositions(chunks, prefix, mesh);
  AppendCorners(chunks, prefix, mesh);
  AppendFaceOffsets(chunks, prefix, mesh);
  AppendFaceGroups(chunks, prefix, groups, mesh);
  AppendFaceLines(chunks, prefix, mesh);
  mesh.NumSkippedStatements = 0;
  for (const ChunkResult& c : chunks)
  {
    mesh.NumSkippedStatements += c.Skipped;
  }
  return true;
}

} // namespace

namespace
{
/// Editors on Windows start UTF-8 files with a byte order mark: it is no OBJ statement.
void SkipByteOrderMark(const char*& data, std::size_t& size)
{
  if (size >= 3 && static_cast<unsigned char>(data[0]) == 0xEF &&
    static_cast<unsigned char>(data[1]) == 0xBB && static_cast<unsigned char>(data[2]) == 0xBF)
  {
    data += 3;
    size -= 3;
  }
}
} // namespace

bool ParseObjBuffer(const char* data,
  std::size_t size,
  const std::string& name,
  ObjMesh& mesh,
  std::string& error,
  const ObjParseOptions& options)
{
  mesh = ObjMesh{};
  error.clear();
  if (data)
  {
    SkipByteOrderMark(data, size);
  }
  if (size == 0 || !data)
  {
    error = name + ": empty file";
    return false;
  }
  // Progress between the two passes: the chunks are parsed in parallel, then stitched.
  const WorkRange work(options.Control);
  if (!ReportOrStop(work, 0.0, name, error))
  {
    return false;
  }
  std::vector<ChunkResult> chunks = ParseChunks(data, size, options);
  if (!ReportOrStop(work, 0.7, name, error) || !Stitch(chunks, name, mesh, error) ||
    !ReportOrStop(work, 1.0, name, error))
  {
    mesh = ObjMesh{};
    return false;
  }
  return true;
}

bool ParseObjFile(const std::string& path,
  ObjMesh& mesh,
  std::string& error,
  const ObjParseOptions& options)
{
  mesh = ObjMesh{};
  error.clear();
  // O_NONBLOCK: opening a FIFO would otherwise wait for a writer forever (fstat refuses it).
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0)
  {
    error = path + ": cannot open (" + std::strerror(errno) + ")";
    return false;
  }
  struct stat st;
  if (::fstat(fd, &st) != 0)
  {
    error = path + ": cannot stat (" + std::strerror(errno) + ")";
    ::close(fd);
    return false;
  }
  if (S_ISDIR(st.st_mode))
  {
    error = path + ": is a directory";
    ::close(fd);
    return false;
  }
  if (!S_ISREG(st.st_mode))
  {
    error = path + ": not a regular file";
    ::close(fd);
    return false;
  }
  const std::size_t size = static_cast<std::size_t>(st.st_size);
  if (size == 0)
  {
    error = path + ": empty file";
    ::close(fd);
    return false;
  }
  void* map = ::mmap(nullptr, size, PROT_READ, MAP_PRIVATE, fd, 0);
  const int mapErrno = errno;
  ::close(fd);
  if (map == MAP_FAILED)
  {
    error = path + ": cannot map (" + std::strerror(mapErrno) + ")";
    return false;
  }
  ::madvise(map, size, MADV_SEQUENTIAL);
  const char* text = static_cast<const char*>(map);
  std::size_t textSize = size;
  SkipByteOrderMark(text, textSize);
  if (textSize == 0)
  {
    ::munmap(map, size);
    error = path + ": empty file";
    return false;
  }
  std::vector<ChunkResult> chunks = ParseChunks(text, textSize, options);
  // Chunks hold no pointers into the data that Stitch reads: unmap first to
  // keep the mapping and the final arrays from peaking together.
  ::munmap(map, size);
  if (!Stitch(chunks, path, mesh, error))
  {
    mesh = ObjMesh{};
    return false;
  }
  return true;
}

} // namespace treeremodel
