// SPDX-License-Identifier: BSD-3-Clause
// Writes the fuzzers' seed corpus: small generated trees (treeremodel::GenerateTree) in
// every layout and quirk the reader accepts, each a few KB.
//   make_fuzz_seeds OUTDIR
#include "QSMGenerator.h"
#include "TreeGenerator.h"

#include <cstdio>
#include <fstream>
#include <string>

int main(int argc, char** argv)
{
  if (argc != 2)
  {
    std::fprintf(stderr, "usage: %s OUTDIR\n", argv[0]);
    return 2;
  }
  const std::string dir = argv[1];
  int written = 0;
  auto write = [&](const std::string& name, treeremodel::TreeGeneratorOptions o)
  {
    const auto tree = treeremodel::GenerateTree(o);
    std::ofstream out(dir + "/seed-" + name + ".obj", std::ios::binary);
    treeremodel::WriteXfrogObj(tree, o, out);
    written += out ? 1 : 0;
  };
  auto small = [](int levels)
  {
    treeremodel::TreeGeneratorOptions o;
    o.Levels = levels;
    o.ChildrenPerBranch = { 2, 2, 1, 1 };
    o.SectionsPerBranch = 3;
    return o;
  };
  using L = treeremodel::SectionLayout;
  const std::pair<const char*, L> layouts[] = { { "quads", L::Quads },
    { "triangles", L::TrianglePairs },
    { "tube", L::Tube },
    { "arbaro", L::Arbaro } };
  for (const auto& [name, layout] : layouts)
  {
    for (int levels : { 1, 2, 3 })
    {
      auto o = small(levels);
      o.Layout = layout;
      o.Seed = static_cast<std::uint32_t>(levels);
      write(std::string(name) + "-l" + std::to_string(levels), o);
    }
  }
  auto o = small(3);
  o.Names = treeremodel::NameStyle::Lowercase;
  o.Leaves = true;
  write("lower-leaves", o);
  o = small(3);
  o.Names = treeremodel::NameStyle::Uppercase;
  o.Whorls = true;
  o.ZUp = true;
  write("upper-whorls-zup", o);
  o = small(3);
  o.ShuffleFaces = true;
  o.ReverseSomeBranches = true;
  o.ZeroWidthFraction = 0.3;
  write("shuffled-reversed-zero", o);
  o = small(3);
  o.DuplicateSomeSquares = true;
  o.SingleSquareTwigs = true;
  o.ChildrenPerBranch = { 3, 3 };
  write("duplicates-single", o);
  o = small(2);
  o.NegativeIndices = true;
  o.CrlfLineEnds = true;
  write("negative-crlf", o);
  o = small(3);
  o.Layout = L::Tube;
  o.DuplicateSomeSquares = true;
  o.Leaves = true;
  write("tube-duplicates-leaves", o);
  // Tubes of other ring sizes and closed ends (Arbaro's cones, Blender's polygons and fans).
  const std::pair<int, treeremodel::TubeEnd> tubes[] = { { 3, treeremodel::TubeEnd::Apex },
    { 6, treeremodel::TubeEnd::Polygon },
    { 8, treeremodel::TubeEnd::CentreFan } };
  for (const auto& [ring, end] : tubes)
  {
    o = small(3);
    o.Layout = L::Tube;
    o.RingVertices = ring;
    o.TipEnd = end;
    o.CapBase = ring == 8;
    write("tube-ring" + std::to_string(ring), o);
  }
  // QSM tables in each format, plain and with every oddity (the QSM fuzzer's seeds; the
  // others read them as garbage OBJ, which is fine too).
  using F = treeremodel::QSMWriteFormat;
  const std::pair<const char*, F> formats[] = {
    { "simpleforest", F::SimpleForest }, { "archi", F::ARchi }, { "treeqsm", F::TreeQSMText }
  };
  for (const auto& [name, format] : formats)
  {
    for (const bool odd : { false, true })
    {
      treeremodel::QSMGeneratorOptions q;
      q.Format = format;
      q.GapsAndOverlaps = q.WiderChildren = q.OffsetChildren = q.AddedCylinders = odd;
      q.StemBaseBelowScan = odd;
      q.ShuffleRows = odd && format != F::TreeQSMText;
      std::ofstream out(dir + "/seed-qsm-" + name + (odd ? "-odd" : "") + ".csv", std::ios::binary);
      out << treeremodel::QSMText(treeremodel::GenerateQSM(small(3), q), q);
      written += out ? 1 : 0;
    }
  }
  std::printf("%d seeds in %s\n", written, dir.c_str());
  return written > 0 ? 0 : 1;
}
