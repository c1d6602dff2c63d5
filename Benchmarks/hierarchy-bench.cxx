// SPDX-License-Identifier: BSD-3-Clause
// Issue 12: how exact the hierarchy of a group-less tube file is against the generator's
// ground truth, with the skeleton attaching each piece to the reader's parent
// (BranchPieceParent) and, as before, to the nearest branch of the level above.
//
//   treeremodel-hierarchy-bench [--branches N] [--levels L] [--seeds K]
#include "ObjParser.h"
#include "Skeleton.h"
#include "TreeGenerator.h"
#include "XfrogTree.h"

#include <glm/geometric.hpp>

#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace treeremodel;

namespace
{
struct Counts
{
  std::size_t WrongParents = 0;
  std::size_t FarAttach = 0; ///< attach point more than a tenth of the parent's width off
};

std::size_t TruthIndex(const std::string& pieceName)
{
  // pieces are named <object>/<N> in file order, as the generator writes the branches
  return static_cast<std::size_t>(std::stol(pieceName.substr(pieceName.rfind('/') + 1)) - 1);
}

Counts Compare(const Skeleton& skeleton, const GeneratedTree& truth)
{
  Counts c;
  for (const SkeletonBranch& b : skeleton.Branches)
  {
    const GroundTruthBranch& g = truth.Branches[TruthIndex(b.Name)];
    if (b.Parent < 0 || g.Parent < 0)
    {
      c.WrongParents += (b.Parent < 0) == (g.Parent < 0) ? 0 : 1;
      continue;
    }
    const std::size_t parent =
      TruthIndex(skeleton.Branches[static_cast<std::size_t>(b.Parent)].Name);
    c.WrongParents += parent == static_cast<std::size_t>(g.Parent) ? 0 : 1;
    const double width = truth.Branches[static_cast<std::size_t>(g.Parent)].Widths.front();
    c.FarAttach += glm::distance(b.AttachPoint, g.AttachPoint) <= 0.1 * width ? 0 : 1;
  }
  return c;
}
} // namespace

int main(int argc, char** argv)
{
  std::size_t branches = 10000;
  int levels = 4;
  unsigned seeds = 2;
  for (int i = 1; i + 1 < argc; i += 2)
  {
    if (!std::strcmp(argv[i], "--branches"))
      branches = std::stoul(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--levels"))
      levels = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--seeds"))
      seeds = static_cast<unsigned>(std::stoul(argv[i + 1]));
    else
    {
      std::fprintf(stderr, "usage: %s [--branches N] [--levels L] [--seeds K]\n", argv[0]);
      return 2;
    }
  }
  std::printf(
    "| branches | seed | wrong levels | wrong parents: reader's / nearest | attach points "
    "off: reader's / nearest |\n|---|---|---|---|---|\n");
  for (unsigned seed = 1; seed <= seeds; ++seed)
  {
    TreeGeneratorOptions o = OptionsForBranchCount(branches, levels);
    o.Seed = seed;
    o.Layout = SectionLayout::Tube;
    o.Grouping = BranchGrouping::None;
    const GeneratedTree truth = GenerateTree(o);
    const std::string text = XfrogObjText(truth, o);
    ObjMesh mesh;
    XfrogTree tree;
    std::string error;
    if (!ParseObjBuffer(text.data(), text.size(), "pieces.obj", mesh, error) ||
      !BuildXfrogTree(mesh, "pieces.obj", XfrogTreeOptions{}, tree, error))
    {
      std::fprintf(stderr, "%s\n", error.c_str());
      return 1;
    }
    std::size_t wrongLevels = 0;
    std::vector<SkeletonBranchInput> inputs = SkeletonInputs(tree);
    for (const XfrogBranch& x : tree.Branches)
    {
      wrongLevels += x.Level == truth.Branches[TruthIndex(x.Name)].Level ? 0 : 1;
    }
    Counts counts[2];
    for (int named = 1; named >= 0; --named)
    {
      if (!named)
      {
        for (SkeletonBranchInput& in : inputs)
        {
          in.Parent = -1;
        }
      }
      SkeletonOptions so;
      so.Simplify = false;
      Skeleton skeleton;
      if (!BuildSkeleton(inputs, so, skeleton, error))
      {
        std::fprintf(stderr, "%s\n", error.c_str());
        return 1;
      }
      counts[named] = Compare(skeleton, truth);
    }
    std::printf("| %zu | %u | %zu | %zu / %zu | %zu / %zu |\n",
      tree.Branches.size(),
      seed,
      wrongLevels,
      counts[1].WrongParents,
      counts[0].WrongParents,
      counts[1].FarAttach,
      counts[0].FarAttach);
  }
  return 0;
}
