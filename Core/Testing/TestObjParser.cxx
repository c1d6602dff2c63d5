// SPDX-License-Identifier: BSD-3-Clause
#include "ObjParser.h"

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <random>
#include <string>
#include <vector>

using namespace treeremodel;

namespace
{

const char* const Name = "tree.obj";

ObjMesh Parse(const std::string& text, int threads = 1)
{
  ObjMesh mesh;
  std::string error;
  ObjParseOptions options;
  options.NumThreads = threads;
  const bool ok = ParseObjBuffer(text.data(), text.size(), Name, mesh, error, options);
  EXPECT_TRUE(ok) << error;
  EXPECT_TRUE(error.empty());
  return mesh;
}

std::string ParseError(const std::string& text, int threads = 1)
{
  ObjMesh mesh;
  std::string error;
  ObjParseOptions options;
  options.NumThreads = threads;
  const bool ok = ParseObjBuffer(text.data(), text.size(), Name, mesh, error, options);
  EXPECT_FALSE(ok);
  // the mesh is left empty
  EXPECT_EQ(mesh.NumPoints(), 0u);
  EXPECT_EQ(mesh.NumFaces(), 0u);
  EXPECT_TRUE(mesh.GroupNames.empty());
  return error;
}

/// The message must be "tree.obj:<line>: ..." and contain `what`.
void ExpectError(const std::string& text, long line, const std::string& what)
{
  for (int threads : { 1, 3 })
  {
    const std::string error = ParseError(text, threads);
    const std::string prefix = std::string(Name) + ":" + std::to_string(line) + ": ";
    EXPECT_EQ(error.compare(0, prefix.size(), prefix), 0)
      << "expected prefix '" << prefix << "' in: " << error << "\ninput:\n"
      << text;
    EXPECT_NE(error.find(what), std::string::npos)
      << "expected '" << what << "' in: " << error << "\ninput:\n"
      << text;
  }
}

void ExpectSameMesh(const ObjMesh& a, const ObjMesh& b, const std::string& what)
{
  ASSERT_EQ(a.Positions.size(), b.Positions.size()) << what;
  EXPECT_EQ(
    std::memcmp(a.Positions.data(), b.Positions.data(), a.Positions.size() * sizeof(float)), 0)
    << what;
  EXPECT_EQ(a.NumTexCoords, b.NumTexCoords) << what;
  EXPECT_EQ(a.NumNormals, b.NumNormals) << what;
  EXPECT_EQ(a.FaceOffsets, b.FaceOffsets) << what;
  EXPECT_EQ(a.FaceVertices, b.FaceVertices) << what;
  EXPECT_EQ(a.FaceGroup, b.FaceGroup) << what;
  EXPECT_EQ(a.FaceSmoothing, b.FaceSmoothing) << what;
  EXPECT_EQ(a.FaceLine, b.FaceLine) << what;
  EXPECT_EQ(a.GroupNames, b.GroupNames) << what;
  EXPECT_EQ(a.NumSkippedStatements, b.NumSkippedStatements) << what;
}

const std::string Quad = "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\n";

} // namespace

TEST(ObjParser, Vertices)
{
  const ObjMesh m = Parse("v 1 2 3\nv -4.5 5e2 .25 1\nv 7 8 9 0.1 0.2 0.3\nv +1 -0 1E-3\n");
  EXPECT_EQ(
    m.Positions, (LargeVector<float>{ 1, 2, 3, -4.5f, 500, 0.25f, 7, 8, 9, 1, -0.0f, 1e-3f }));
  EXPECT_TRUE(std::signbit(m.Positions[10]));
  EXPECT_EQ(m.NumPoints(), 4u);
  EXPECT_EQ(m.NumFaces(), 0u);
  EXPECT_EQ(m.FaceOffsets, LargeVector<std::int64_t>{ 0 });
  EXPECT_EQ(m.GroupNames, std::vector<std::string>{ "default" });
}

TEST(ObjParser, NumbersRoundLikeStrtof)
{
  // The hand-written fast path must agree bit for bit with a correct parser.
  std::mt19937 rng(7);
  std::string text;
  std::vector<float> expected;
  const char* formats[] = { "%.6f", "%.3f", "%.7g", "%.9g", "%.2e", "%.0f", "%.10f", "%g" };
  for (int i = 0; i < 3000; ++i)
  {
    text += "v";
    for (int k = 0; k < 3; ++k)
    {
      const double mag = std::pow(10.0, std::uniform_real_distribution<double>(-8, 8)(rng));
      const double v = std::uniform_real_distribution<double>(-1, 1)(rng) * mag;
      char buf[64];
      std::snprintf(buf, sizeof(buf), formats[(i + k) % 8], v);
      text += ' ';
      text += buf;
      expected.push_back(std::strtof(buf, nullptr));
    }
    text += '\n';
  }
  const ObjMesh m = Parse(text, 2);
  ASSERT_EQ(m.Positions.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i)
  {
    ASSERT_EQ(std::memcmp(&m.Positions[i], &expected[i], sizeof(float)), 0)
      << "value " << i << ": " << m.Positions[i] << " vs " << expected[i];
  }
}

TEST(ObjParser, TexCoordsAndNormals)
{
  const ObjMesh m = Parse("vt 0.5\nvt 0.5 1\nvt 0 1 0\nvn 0 0 1\nvn 1 0 0\n");
  EXPECT_EQ(m.NumTexCoords, 3u);
  EXPECT_EQ(m.NumNormals, 2u);
  EXPECT_EQ(m.NumPoints(), 0u);
}

TEST(ObjParser, FaceIndexForms)
{
  const ObjMesh m = Parse(Quad +
    "vt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
    "f 1 2 3\n"
    "f 1/1 2/2 3/3\n"
    "f 1//1 3//1 4//1\n"
    "f 1/1/1 2/2/1 3/3/1 4/3/1\n"
    "f 1 2/2 3//1 4/3/1\n"); // mixed forms are accepted
  EXPECT_EQ(m.FaceOffsets, (LargeVector<std::int64_t>{ 0, 3, 6, 9, 13, 17 }));
  EXPECT_EQ(m.FaceVertices,
    (LargeVector<std::int32_t>{ 0, 1, 2, 0, 1, 2, 0, 2, 3, 0, 1, 2, 3, 0, 1, 2, 3 }));
  EXPECT_EQ(m.FaceLine, (LargeVector<std::int64_t>{ 9, 10, 11, 12, 13 }));
  EXPECT_EQ(m.FaceGroup, (LargeVector<std::int32_t>(5, 0)));
  EXPECT_EQ(m.FaceSmoothing, (LargeVector<std::int32_t>(5, 0)));
}

TEST(ObjParser, NegativeIndicesAndPolygons)
{
  const ObjMesh m = Parse(Quad + "vt 0 0\nvn 0 0 1\nf -4/-1/-1 -3/-1/-1 -2//-1 -1\n" + Quad +
    "f -1 -2 -3 -4 -5 -6\nf 8 -1 1 -8\n");
  EXPECT_EQ(
    m.FaceVertices, (LargeVector<std::int32_t>{ 0, 1, 2, 3, 7, 6, 5, 4, 3, 2, 7, 7, 0, 0 }));
  EXPECT_EQ(m.FaceOffsets, (LargeVector<std::int64_t>{ 0, 4, 10, 14 }));
}

TEST(ObjParser, Groups)
{
  const ObjMesh m = Parse(Quad +
    "f 1 2 3\n"
    "g Branch1 extra names\n"
    "f 1 2 3\n"
    "g\n"
    "f 1 2 3\n"
    "g Twig2\n"
    "o ignored_because_file_has_g\n"
    "f 1 2 3\n"
    "g Branch1\n"
    "f 1 2 3\n"
    "g EmptyGroup\n");
  EXPECT_EQ(
    m.GroupNames, (std::vector<std::string>{ "default", "Branch1", "Twig2", "EmptyGroup" }));
  EXPECT_EQ(m.FaceGroup, (LargeVector<std::int32_t>{ 0, 1, 0, 2, 1 }));
}

TEST(ObjParser, ObjectNamesWithoutGroups)
{
  const ObjMesh m = Parse(Quad + "f 1 2 3\no Trunk1\nf 1 2 3\no Branch1\nf 2 3 4\n");
  EXPECT_EQ(m.GroupNames, (std::vector<std::string>{ "default", "Trunk1", "Branch1" }));
  EXPECT_EQ(m.FaceGroup, (LargeVector<std::int32_t>{ 0, 1, 2 }));
  // a single `g` anywhere (even later) makes `o` plain object names
  const ObjMesh g = Parse(Quad + "o Trunk1\nf 1 2 3\ng Branch1\nf 2 3 4\n");
  EXPECT_EQ(g.GroupNames, (std::vector<std::string>{ "default", "Branch1" }));
  EXPECT_EQ(g.FaceGroup, (LargeVector<std::int32_t>{ 0, 1 }));
}

TEST(ObjParser, Smoothing)
{
  const ObjMesh m = Parse(Quad +
    "f 1 2 3\ns 1\nf 1 2 3\ns off\nf 1 2 3\ns 12\nf 1 2 3\ns 0\n"
    "f 1 2 3\ns 7 # comment\nf 1 2 3\n");
  EXPECT_EQ(m.FaceSmoothing, (LargeVector<std::int32_t>{ 0, 1, 0, 12, 0, 7 }));
}

TEST(ObjParser, WhitespaceCommentsAndLineEnds)
{
  const std::string text = "# header\r\n"
                           "mtllib tree.mtl\r\n"
                           "\r\n"
                           "\tv\t1 2 3   # trailing comment\r\n"
                           "v 4 5 6#no space\r\n"
                           "   \r\n"
                           "v 7 \\\r\n"
                           "  8 \\\n"
                           "  9\n"
                           "usemtl bark\n"
                           "g \\\n"
                           "Branch3\n"
                           "\f\vf 1 \\\n"
                           "2 3 # end\n"
                           "# comment continued \\\n"
                           "v 100 100 100\n"
                           "f -1 -2 -3"; // no final newline
  const ObjMesh m = Parse(text);
  EXPECT_EQ(m.Positions, (LargeVector<float>{ 1, 2, 3, 4, 5, 6, 7, 8, 9 }));
  EXPECT_EQ(m.FaceVertices, (LargeVector<std::int32_t>{ 0, 1, 2, 2, 1, 0 }));
  EXPECT_EQ(m.FaceLine, (LargeVector<std::int64_t>{ 13, 17 }));
  EXPECT_EQ(m.GroupNames, (std::vector<std::string>{ "default", "Branch3" }));
  EXPECT_EQ(m.FaceGroup, (LargeVector<std::int32_t>{ 1, 1 }));
}

TEST(ObjParser, SkippedStatements)
{
  const ObjMesh m = Parse(Quad +
    "l 1 2\np 3\nvp 0.5 0.5\ncstype bspline\ndeg 3\n"
    "curv 0 1 1 2 \\\n 3 4\nparm u 0 1\nend\nsurf 0 1 0 1 1 2 3 4\n"
    "trim 0 1 1\nhole 0 1 1\nscrv 0 1 1\nsp 1\ncon 1 0 1 1\nmg 1 1\n"
    "bmat u 1 0\nstep 1\nctech cparm 1\nstech cparma 1 1\nlod 1\n"
    "bevel off\nc_interp off\nd_interp off\nshadow_obj s.obj\n"
    "trace_obj t.obj\nmaplib a.map\nusemap off\ncurv2 1 2\n"
    "f 1 2 3\n");
  EXPECT_EQ(m.NumSkippedStatements, 28u);
  EXPECT_EQ(m.NumFaces(), 1u);
  EXPECT_EQ(m.FaceLine, LargeVector<std::int64_t>{ 34 });
}

TEST(ObjParser, FileMatchesBuffer)
{
  char path[] = "/tmp/treeremodel-objXXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  const std::string text = Quad + "g Trunk1\nf 1 2 3 4\n";
  ASSERT_EQ(write(fd, text.data(), text.size()), static_cast<ssize_t>(text.size()));
  close(fd);
  ObjMesh a;
  std::string error;
  ASSERT_TRUE(ParseObjFile(path, a, error)) << error;
  ExpectSameMesh(a, Parse(text), "file vs buffer");
  unlink(path);
}

TEST(ObjParser, FileErrors)
{
  ObjMesh mesh;
  std::string error;
  EXPECT_FALSE(ParseObjFile("/nonexistent/dir/tree.obj", mesh, error));
  EXPECT_EQ(error.rfind("/nonexistent/dir/tree.obj: cannot open", 0), 0u) << error;
  EXPECT_FALSE(ParseObjFile("/tmp", mesh, error));
  EXPECT_EQ(error, "/tmp: is a directory");

  char path[] = "/tmp/treeremodel-objXXXXXX";
  const int fd = mkstemp(path);
  ASSERT_GE(fd, 0);
  close(fd);
  EXPECT_FALSE(ParseObjFile(path, mesh, error));
  EXPECT_EQ(error, std::string(path) + ": empty file");
  unlink(path);

  EXPECT_FALSE(ParseObjBuffer("", 0, Name, mesh, error));
  EXPECT_EQ(error, "tree.obj: empty file");
}

TEST(ObjParser, Errors)
{
  ExpectError("v 1 2 3\nfoo 1 2\n", 2, "unknown statement 'foo'");
  ExpectError("\n\nv 1 2\n", 3, "missing coordinates");
  ExpectError("v 1 abc 3\n", 1, "malformed number 'abc'");
  ExpectError("v 1 2 3x\n", 1, "malformed number '3x'");
  ExpectError("v 1e999 0 0\n", 1, "out of range");
  ExpectError("v 0 -1e39 0\n", 1, "out of range");
  ExpectError("v nan 0 0\n", 1, "non-finite");
  ExpectError("v 0 inf 0\n", 1, "non-finite");
  ExpectError("v 0 0 -Infinity\n", 1, "non-finite");
  ExpectError("v 1 2 3 4 5\n", 1, "3, 4 or 6");
  ExpectError("v 1 2 3 4 5 6 7\n", 1, "too many numbers");
  ExpectError("v 1 2 3 junk\n", 1, "malformed number 'junk'");
  ExpectError("v\n", 1, "missing coordinates");
  ExpectError("vt\n", 1, "missing coordinates");
  ExpectError("vt 1 2 3 4\n", 1, "too many numbers");
  ExpectError("vn 1 2\n", 1, "missing coordinates");
  ExpectError(Quad + "f 1 2\n", 5, "fewer than 3");
  ExpectError(Quad + "f\n", 5, "fewer than 3");
  ExpectError(Quad + "f 0 1 2\n", 5, "index 0");
  ExpectError(Quad + "f 1 2 5\n", 5, "vertex index 5 out of range (4 defined so far)");
  ExpectError(Quad + "f -1 -2 -5\n", 5, "vertex index -5 out of range");
  ExpectError("f 1 2 3\n" + Quad, 1, "vertex index 1 out of range (0 defined so far)");
  // A huge index is reported by the limit it passes, not by a truncated number.
  ExpectError(
    Quad + "f 1 2 9223372036854775807\n", 5, "vertex index beyond 2147483647 out of range");
  ExpectError(Quad + "f 99999999999 1 2\n", 5, "out of range");
  ExpectError(Quad + "vt 0 0\nf 1/2 2/1 3/1\n", 6, "texture coordinate index 2 out of range");
  ExpectError(Quad + "vt 0 0\nf 1/0 2/1 3/1\n", 6, "index 0");
  ExpectError(Quad + "f 1//1 2//1 3//1\n", 5, "normal index 1 out of range");
  ExpectError(Quad + "f 1/ 2 3\n", 5, "malformed face vertex '1/'");
  ExpectError(Quad + "f 1// 2 3\n", 5, "malformed face vertex");
  ExpectError(Quad + "f 1/1/ 2 3\n", 5, "malformed face vertex");
  ExpectError(Quad + "f 1 2 3x\n", 5, "malformed face vertex '3x'");
  ExpectError(Quad + "f a b c\n", 5, "malformed face vertex 'a'");
  ExpectError(Quad + "f 1 2 3 # ok\nf 1 2 --3\n", 6, "malformed face vertex");
  ExpectError("s\n", 1, "missing smoothing group");
  ExpectError("s on\n", 1, "bad smoothing group 'on'");
  ExpectError("s -1\n", 1, "bad smoothing group");
  ExpectError("s 1 2\n", 1, "unexpected '2'");
  // statements spanning lines report the line they start on
  ExpectError("v 1 2 3\nv 1 \\\n 2 \\\n x\n", 2, "malformed number 'x'");
  ExpectError("v 1 2 3\r\nv 1 2\r\n", 2, "missing coordinates");
  ExpectError("v 1 2 3\nbogus", 2, "unknown statement 'bogus'");
  ExpectError("v 1 2", 1, "missing coordinates");
}

TEST(ObjParser, BinaryGarbage)
{
  ExpectError(
    std::string("v 1 2 3\n# comment \0 with NUL\n", 27), 2, "binary data (control byte 0x00)");
  ExpectError("v 1 2 3\ng Bran\x01"
              "ch\n",
    2,
    "binary data (control byte 0x01)");
  ExpectError("v 1 2 \x02\n", 1, "binary data (control byte 0x02)");
  ExpectError("v 1 2 3 # \x1b[0m\n", 1, "binary data (control byte 0x1b)");
  ExpectError("\x7f"
              "ELF\n",
    1,
    "binary data (control byte 0x7f)");
  ExpectError(std::string("\0\0\0\0", 4), 1, "binary data");
  // UTF-8 in names is text
  const ObjMesh m = Parse("g Zweig\xc3\xa4"
                          "1\n" +
    Quad + "f 1 2 3\n");
  EXPECT_EQ(m.GroupNames[1],
    "Zweig\xc3\xa4"
    "1");
}

TEST(ObjParser, NeverReadsPastTheEnd)
{
  // Every prefix of a file: parsed from an exactly sized heap copy (ASan
  // builds catch overreads), with no NUL terminator to lean on.
  const std::string text = Quad + "vt 0 1\nvn 0 0 1\ng Trunk1 \\\nx\ns 1\nf 1/1/1 2//1 -1 \\\n";
  for (std::size_t n = 1; n <= text.size(); ++n)
  {
    std::vector<char> copy(text.begin(), text.begin() + n);
    for (int threads : { 1, 2, 5 })
    {
      ObjMesh mesh;
      std::string error;
      ObjParseOptions options;
      options.NumThreads = threads;
      ParseObjBuffer(copy.data(), copy.size(), Name, mesh, error, options);
    }
  }
}

namespace
{

/// A file built to put chunk boundaries in awkward places: long continued
/// statements, relative indices, group and smoothing changes, CRLF and comments.
std::string AwkwardFile(unsigned seed, int squares)
{
  std::mt19937 rng(seed);
  std::string s = "# awkward\n";
  for (int q = 0; q < squares; ++q)
  {
    const int kind = static_cast<int>(rng() % 8);
    if (kind == 0)
    {
      s += "g Branch" + std::to_string(rng() % 50) + "\r\n";
    }
    else if (kind == 1)
    {
      s += "s " + std::to_string(rng() % 4) + "\n";
    }
    else if (kind == 2)
    {
      s += "o Object" + std::to_string(q) + "\n";
    }
    for (int k = 0; k < 4; ++k)
    {
      const bool split = rng() % 3 == 0;
      s += "v " + std::to_string(q) + "." + std::to_string(k) + (split ? " \\\n  " : " ") +
        std::to_string(rng() % 1000) + "e-2" + (split ? " \\\r\n" : " ") + "-0.5\n";
    }
    if (rng() % 4 == 0)
    {
      s += "# a comment \\\n that goes on\n\n";
    }
    if (rng() % 2)
    {
      s += "f -4 -3 \\\n -2 -1\n";
    }
    else
    {
      const int a = 4 * q + 1;
      s +=
        "f " + std::to_string(a) + " " + std::to_string(a + 1) + " " + std::to_string(a + 2) + "\n";
    }
    if (rng() % 5 == 0 && q > 2)
    {
      s += "f -12 -1 " + std::to_string(4 * q - 6) + "\n"; // refers back across chunks
    }
  }
  return s;
}

} // namespace

TEST(ObjParser, ChunkBoundariesMatchSequentialParse)
{
  for (unsigned seed = 1; seed <= 6; ++seed)
  {
    const std::string text = AwkwardFile(seed, seed * 40);
    const ObjMesh reference = Parse(text, 1);
    ASSERT_GT(reference.NumFaces(), 0u);
    for (int threads = 2; threads <= 8; ++threads)
    {
      ExpectSameMesh(reference,
        Parse(text, threads),
        "seed " + std::to_string(seed) + ", " + std::to_string(threads) + " threads");
    }
    // many more chunks than lines in places
    ExpectSameMesh(reference, Parse(text, 200), "200 threads");
  }
}

TEST(ObjParser, ChunkBoundariesOnSmallBuffers)
{
  // With tiny buffers every split target lands inside a short statement.
  const std::string texts[] = {
    "v 1 \\\n2 \\\n3\nv 4 5 6\nv 7 8 9\nf -3 \\\n-2 -1\ng A\ns 2\nf 1 2 3\ng B\nf -1 -2 -3\n",
    "g A\nv 0 0 0\nv 1 0 0\nv 0 1 0\ns 1\nf 1 2 3\nf -1 -2 -3\ns off\ng B\nf 1 -1 2\n",
    "o X\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\no Y\nf 3 2 1\r\n# \\\r\n\\\r\nf 1 3 2",
  };
  for (const std::string& text : texts)
  {
    const ObjMesh reference = Parse(text, 1);
    for (int threads = 2; threads <= 16; ++threads)
    {
      ExpectSameMesh(reference, Parse(text, threads), text + "\n" + std::to_string(threads));
    }
  }
}

TEST(ObjParser, ErrorsAcrossChunks)
{
  // The same first error and line whatever the split.
  std::string text = AwkwardFile(3, 200);
  const ObjMesh ok = Parse(text, 1);
  const long lines = static_cast<long>(std::count(text.begin(), text.end(), '\n'));
  const std::string bad[] = {
    "f 1 2 " + std::to_string(ok.NumPoints() + 1) + "\n", // forward reference
    "f -" + std::to_string(ok.NumPoints() + 1) + " 1 2\n",
    "v 1 2\n",
  };
  for (const std::string& tail : bad)
  {
    const std::string t = text + tail + text; // later chunks are fine on their own
    const std::string expected = ParseError(t, 1);
    EXPECT_EQ(expected.rfind("tree.obj:" + std::to_string(lines + 1) + ": ", 0), 0u) << expected;
    for (int threads = 2; threads <= 8; ++threads)
    {
      EXPECT_EQ(ParseError(t, threads), expected) << threads;
    }
  }
}

TEST(ObjParser, DefaultThreadCountOnLargeInput)
{
  std::string text = AwkwardFile(9, 30000); // a few MB: uses several threads
  const ObjMesh one = Parse(text, 1);
  const ObjMesh any = Parse(text, 0);
  ExpectSameMesh(one, any, "default threads");
}
