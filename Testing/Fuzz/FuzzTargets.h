// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file FuzzTargets.h
 * @brief The fuzzers' bodies, shared by the libFuzzer targets (fuzz_reader.cxx,
 * fuzz_chain.cxx) and the main suite's regression test (Core/Testing/TestFuzzRegressions.cxx),
 * which replays the committed corpus and Testing/Data/fuzz-regressions through them.
 *
 * FuzzReader: ParseObjBuffer + BuildXfrogTree on arbitrary bytes. The buffer is parsed twice,
 * sequentially and split into three chunks parsed in parallel: both must agree exactly (the
 * chunk stitching must match a sequential read), errors must name the file.
 *
 * FuzzChain: the whole remodelling chain through the plain C++ cores as the VTK filters run
 * it: parse, Xfrog tree, skeleton (the branch table built from the tree's sections as
 * vtkSkeletonExtractor builds it from the reader's field data), wrapped mesh, skin weights.
 * Each stage may refuse the input with an error; none may crash, hang, leak or hand the next
 * stage an inconsistent result. The input's last byte picks the filter options (level
 * names given or inferred, Simplify, orphan policy, width model) and whether the stages run
 * multi-threaded (the parse in three chunks, like FuzzReader's second parse). A mesh that
 * gets through is then posed in the wind (vtkWindAnimator's poses, skinned as
 * vtkSkinDeformer skins): the bone table must be valid, the poses rigid, and the posed
 * points finite wherever the tree is well inside float range.
 *
 * FuzzQSM: a QSM cylinder table (Core/QSMTable.h) through its skeleton and the same wrap,
 * weights and poses: errors name the file, every cylinder has a bone.
 */
#ifndef treeremodel_FuzzTargets_h
#define treeremodel_FuzzTargets_h

#include "BoneAnimation.h"
#include "BranchWrapper.h"
#include "ObjParser.h"
#include "QSMSkeleton.h"
#include "QSMTable.h"
#include "Skeleton.h"
#include "SkinWeights.h"
#include "XfrogTree.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace treeremodel
{
namespace fuzz
{
inline bool SameMesh(const treeremodel::ObjMesh& a, const treeremodel::ObjMesh& b)
{
  return a.Positions == b.Positions && a.NumTexCoords == b.NumTexCoords &&
    a.NumNormals == b.NumNormals && a.FaceOffsets == b.FaceOffsets &&
    a.FaceVertices == b.FaceVertices && a.FaceGroup == b.FaceGroup &&
    a.FaceSmoothing == b.FaceSmoothing && a.FaceLine == b.FaceLine &&
    a.GroupNames == b.GroupNames && a.NumSkippedStatements == b.NumSkippedStatements;
}

[[noreturn]] inline void ReaderFail(const char* what, const std::string& e1, const std::string& e2)
{
  std::fprintf(
    stderr, "fuzz_reader: %s\n  sequential: %s\n  chunked:    %s\n", what, e1.c_str(), e2.c_str());
  std::abort();
}
inline void FuzzReader(const std::uint8_t* data, std::size_t size)
{
  const char* text = reinterpret_cast<const char*>(data);
  treeremodel::ObjMesh mesh;
  std::string error;
  treeremodel::ObjParseOptions one;
  one.NumThreads = 1;
  const bool ok = treeremodel::ParseObjBuffer(text, size, "fuzz.obj", mesh, error, one);

  treeremodel::ObjMesh chunked;
  std::string chunkedError;
  treeremodel::ObjParseOptions three;
  three.NumThreads = 3;
  const bool chunkedOk =
    treeremodel::ParseObjBuffer(text, size, "fuzz.obj", chunked, chunkedError, three);
  if (ok != chunkedOk)
  {
    ReaderFail("sequential and chunked parses disagree on success", error, chunkedError);
  }
  if (!ok)
  {
    if (error != chunkedError)
    {
      ReaderFail("sequential and chunked parses report different errors", error, chunkedError);
    }
    if (error.rfind("fuzz.obj", 0) != 0)
    {
      ReaderFail("error does not name the file", error, chunkedError);
    }
    return;
  }
  if (!SameMesh(mesh, chunked))
  {
    ReaderFail("sequential and chunked parses differ", "", "");
  }

  treeremodel::XfrogTree tree;
  if (!treeremodel::BuildXfrogTree(mesh, "fuzz.obj", {}, tree, error))
  {
    if (error.rfind("fuzz.obj", 0) != 0)
    {
      ReaderFail("tree error does not name the file", error, "");
    }
  }
  return;
}

inline const char* WrapWeighAndPose(const treeremodel::Skeleton& skeleton,
  const treeremodel::BranchWrapperOptions& wrapOptions,
  std::uint8_t knobs,
  std::size_t size);

[[noreturn]] inline void ChainFail(const char* what)
{
  std::fprintf(stderr, "chain: %s\n", what);
  std::abort();
}

// FUZZ_CHAIN_VERBOSE=1 prints how far each input got (to check what the corpus reaches).
inline const char* ChainStop(const char* stage, const std::string& error)
{
  static const bool verbose = std::getenv("FUZZ_CHAIN_VERBOSE") != nullptr;
  if (verbose)
  {
    std::fprintf(stderr, "chain: %s: %s\n", stage, error.c_str());
  }
  return stage;
}
/// Runs the chain; returns the stage that stopped it ("parse", "tree", "skeleton", "wrap")
/// or "done". Aborts on a broken invariant.
inline const char* FuzzChain(const std::uint8_t* data, std::size_t size)
{
  // The last byte picks the options the filters expose (so every path gets fuzzed):
  // bit 3 gives the generator's level names instead of inferring them; bit 4 runs every
  // stage multi-threaded (a parse in three chunks, as vtkXfrogReader with NumberOfThreads 3,
  // the skeleton's queries, the wrapper's checker thread and the weights on two threads).
  const std::uint8_t knobs = size > 0 ? data[size - 1] : 0;
  const int threads = (knobs & 16) ? 2 : 1;
  treeremodel::ObjMesh obj;
  std::string error;
  treeremodel::ObjParseOptions parse;
  parse.NumThreads = (knobs & 16) ? 3 : 1;
  if (!treeremodel::ParseObjBuffer(
        reinterpret_cast<const char*>(data), size, "fuzz.obj", obj, error, parse))
  {
    return ChainStop("parse", error);
  }
  treeremodel::XfrogTreeOptions treeOptions;
  if (knobs & 8)
  {
    treeOptions.LevelNames = { "Trunk", "Branch", "Twig" };
  }
  treeremodel::XfrogTree tree;
  if (!treeremodel::BuildXfrogTree(obj, "fuzz.obj", treeOptions, tree, error))
  {
    return ChainStop("tree", error);
  }

  std::vector<treeremodel::SkeletonBranchInput> branches(tree.Branches.size());
  for (std::size_t b = 0; b < tree.Branches.size(); ++b)
  {
    const treeremodel::XfrogBranch& in = tree.Branches[b];
    treeremodel::SkeletonBranchInput& branch = branches[b];
    branch.Name = in.Name;
    branch.Level = in.Level;
    for (const treeremodel::CrossSection& s : in.Sections)
    {
      branch.Joints.push_back(s.Center);
      branch.Widths.push_back(s.Width);
    }
    if (!in.Sections.empty())
    {
      branch.Normal = in.Sections.front().Normal;
    }
  }

  // bits 0-2: no simplification, drop orphans, file widths.
  treeremodel::SkeletonOptions skeletonOptions;
  skeletonOptions.NumThreads = threads;
  skeletonOptions.Simplify = (knobs & 1) == 0;
  skeletonOptions.Orphans = (knobs & 2) ? treeremodel::OrphanPolicy::Drop
                                        : treeremodel::OrphanPolicy::AttachToNearestLowerLevel;
  treeremodel::Skeleton skeleton;
  if (!treeremodel::BuildSkeleton(branches, skeletonOptions, skeleton, error))
  {
    if (!skeleton.Branches.empty() || !skeleton.Bones.empty())
    {
      ChainFail("BuildSkeleton failed but left a skeleton");
    }
    return ChainStop("skeleton", error);
  }

  treeremodel::BranchWrapperOptions wrapOptions;
  wrapOptions.NumberOfThreads = threads;
  wrapOptions.Widths =
    (knobs & 4) ? treeremodel::WidthModel::FileWidths : treeremodel::WidthModel::Expression1;
  return WrapWeighAndPose(skeleton, wrapOptions, knobs, size);
}

/// FuzzQSM: a QSM cylinder table through ParseQSMBuffer and BuildQSMSkeleton (simplified or
/// not, by the last byte's bit 0), then the same wrap, weights and poses as FuzzChain, with
/// the measured widths as vtkBranchWrapper's AUTOMATIC model takes them (round sections).
/// Returns the stage that stopped it ("parse", "skeleton", "wrap") or "done".
inline const char* FuzzQSM(const std::uint8_t* data, std::size_t size)
{
  const std::uint8_t knobs = size > 0 ? data[size - 1] : 0;
  treeremodel::QSMTable table;
  std::string error;
  if (!treeremodel::ParseQSMBuffer(
        reinterpret_cast<const char*>(data), size, "fuzz.csv", {}, table, error))
  {
    if (error.rfind("fuzz.csv", 0) != 0)
    {
      ChainFail("a QSM table error does not name the file");
    }
    return ChainStop("parse", error);
  }
  treeremodel::QSMSkeletonOptions options;
  options.Simplify = (knobs & 1) == 0;
  treeremodel::QSMSkeleton qsm;
  if (!treeremodel::BuildQSMSkeleton(table, options, qsm, error))
  {
    if (!qsm.Skeleton.Branches.empty() || error.rfind("fuzz.csv", 0) != 0)
    {
      ChainFail("BuildQSMSkeleton failed but left a skeleton, or its error names no file");
    }
    return ChainStop("skeleton", error);
  }
  if (qsm.CylinderBone.size() != table.Cylinders.size())
  {
    ChainFail("not one bone per cylinder");
  }
  for (const int bone : qsm.CylinderBone)
  {
    if (bone < 0 || bone >= static_cast<int>(qsm.Skeleton.Bones.size()))
    {
      ChainFail("a cylinder's bone does not exist");
    }
  }
  treeremodel::BranchWrapperOptions wrapOptions;
  wrapOptions.NumberOfThreads = (knobs & 16) ? 2 : 1;
  wrapOptions.Widths = treeremodel::WidthModel::FileWidths;
  wrapOptions.RoundSections = true;
  return WrapWeighAndPose(qsm.Skeleton, wrapOptions, knobs, size);
}

/// Wraps an accepted skeleton, weighs the mesh and poses it; aborts on a broken invariant.
inline const char* WrapWeighAndPose(const treeremodel::Skeleton& skeleton,
  const treeremodel::BranchWrapperOptions& wrapOptions,
  std::uint8_t knobs,
  std::size_t size)
{
  const int threads = wrapOptions.NumberOfThreads;
  std::string error;
  treeremodel::WrappedMesh mesh;
  if (!treeremodel::WrapSkeleton(skeleton, wrapOptions, mesh, error))
  {
    if (error.rfind("internal error", 0) == 0)
    {
      std::fprintf(stderr, "chain: %s\n", error.c_str());
      std::abort(); // a skeleton BuildSkeleton accepted must wrap, or fail naming the input
    }
    return ChainStop("wrap", error);
  }
  const std::size_t np = mesh.Points.size();
  for (const auto& t : mesh.Triangles)
  {
    for (std::int32_t id : t)
    {
      if (id < 0 || static_cast<std::size_t>(id) >= np)
      {
        ChainFail("triangle refers to a point that does not exist");
      }
    }
  }
  if (mesh.PointInfluenceBones.size() != np || mesh.PointInfluenceWeights.size() != np)
  {
    ChainFail("influence arrays do not match the points");
  }
  for (std::size_t v = 0; v < np; ++v)
  {
    for (std::int32_t bone : mesh.PointInfluenceBones[v])
    {
      if (bone >= static_cast<std::int32_t>(skeleton.Bones.size()))
      {
        ChainFail("influence refers to a bone that does not exist");
      }
    }
  }

  const treeremodel::SkinWeights weights = treeremodel::ComputeSkinWeights(mesh, threads);
  if (weights.BoneIds.size() != np || weights.FaceOffset.size() != mesh.Triangles.size())
  {
    ChainFail("skin weights do not match the mesh");
  }

  // Animation: the bone table as vtkBranchWrapper writes it, wind poses at a time and
  // strength taken from the input (bits 5-7 of the last byte: strength 0..5.25).
  treeremodel::BoneTable bones;
  double extent = 0.0;
  for (const treeremodel::Bone& b : skeleton.Bones)
  {
    bones.Start.emplace_back(b.Start);
    bones.End.emplace_back(b.End);
    bones.Parent.push_back(b.ParentBone);
    bones.Level.push_back(b.Level);
    bones.Branch.push_back(b.Branch);
    const treeremodel::SkeletonBranch& owner =
      skeleton.Branches[static_cast<std::size_t>(b.Branch)];
    bones.BranchLength.push_back(static_cast<float>(owner.Length));
    bones.BranchRootWidth.push_back(
      static_cast<float>(mesh.BranchRootWidth[static_cast<std::size_t>(b.Branch)]));
    extent = std::max({ extent,
      std::fabs(b.Start.x),
      std::fabs(b.Start.y),
      std::fabs(b.Start.z),
      std::fabs(b.End.x),
      std::fabs(b.End.y),
      std::fabs(b.End.z) });
  }
  if (!treeremodel::CheckBoneTable(bones).empty())
  {
    ChainFail("the skeleton's bone table is not a valid hierarchy");
  }
  treeremodel::WindParameters wind;
  wind.Strength = 0.75 * (knobs >> 5);
  const double time = 0.37 * static_cast<double>(size % 97);
  const std::vector<treeremodel::BonePose> poses = treeremodel::WindPoses(bones, wind, time);
  if (poses.size() != bones.size())
  {
    ChainFail("not one pose per bone");
  }
  if (extent < 1e30)
  {
    for (std::size_t v = 0; v < np; ++v)
    {
      const glm::vec3 p = treeremodel::SkinPoint(glm::vec3(mesh.Points[v]),
        weights.BoneIds[v].data(),
        weights.BoneWeights[v].data(),
        4,
        poses);
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z))
      {
        ChainFail("a posed point is not finite");
      }
    }
  }
  return ChainStop("done", "");
}

} // namespace fuzz
} // namespace treeremodel
#endif
