// SPDX-License-Identifier: BSD-3-Clause
#include "LeafAttachment.h"

#include <glm/geometric.hpp>

#include <algorithm>
#include <cmath>
#include <limits>

namespace treeremodel
{

glm::dvec3 ClosestPointOnSegment(const glm::dvec3& a,
  const glm::dvec3& b,
  const glm::dvec3& p,
  double& t)
{
  const glm::dvec3 d = b - a;
  const double dd = glm::dot(d, d);
  t = dd > 0.0 ? std::clamp(glm::dot(p - a, d) / dd, 0.0, 1.0) : 0.0;
  return a + t * d;
}

namespace
{
struct Closest
{
  int Bone = -1;
  double Distance2 = std::numeric_limits<double>::infinity();
  double Parameter = 0.0;
  glm::dvec3 Point{ 0.0 };
};

/// The closest (bone, point) to any of `points` among `bones`.
template<typename Bones>
Closest ClosestBone(const LeafAttachmentInput& in,
  const std::vector<std::int64_t>& points,
  const Bones& bones)
{
  Closest best;
  for (const int bone : bones)
  {
    const auto b = static_cast<std::size_t>(bone);
    for (const std::int64_t p : points)
    {
      double t = 0.0;
      const glm::dvec3& x = in.Points[static_cast<std::size_t>(p)];
      const glm::dvec3 c = ClosestPointOnSegment(in.BoneStart[b], in.BoneEnd[b], x, t);
      const glm::dvec3 e = c - x;
      const double d2 = glm::dot(e, e);
      if (d2 < best.Distance2)
      {
        best = { bone, d2, t, c };
      }
    }
  }
  return best;
}

using Leaf = LeafAttachmentResult::Leaf;

/// The input's arrays agree in length and its faces' offsets and point ids are in range;
/// `numLeaves` is one past the largest leaf id. Empty on success, else the error.
std::string CheckLeafInput(const LeafAttachmentInput& in, int& numLeaves)
{
  const std::size_t numBones = in.BoneStart.size();
  if (numBones == 0)
  {
    return "the tree has no bones (BoneStart is empty): leaves cannot be attached";
  }
  if (in.BoneEnd.size() != numBones || in.BoneBranch.size() != numBones ||
    in.BoneParent.size() != numBones || (!in.BoneTree.empty() && in.BoneTree.size() != numBones))
  {
    return "the bone table's arrays (BoneStart, BoneEnd, BoneBranch, BoneParent, "
           "BoneTree) differ in length";
  }
  const std::size_t numFaces = in.FaceLeaf.size();
  if (in.FaceOffsets.size() != numFaces + 1 || in.FaceSourceBranch.size() != numFaces)
  {
    return "the leaves' face arrays (offsets, LeafId, BranchId) differ in length";
  }
  numLeaves = 0;
  for (std::size_t f = 0; f < numFaces; ++f)
  {
    const std::int64_t begin = in.FaceOffsets[f], end = in.FaceOffsets[f + 1];
    if (begin < 0 || end < begin || end > static_cast<std::int64_t>(in.FaceConnectivity.size()))
    {
      return "leaf face " + std::to_string(f) + " has a bad offset";
    }
    if (in.FaceLeaf[f] < 0)
    {
      return "leaf face " + std::to_string(f) + " has a negative LeafId";
    }
    numLeaves = std::max(numLeaves, in.FaceLeaf[f] + 1);
  }
  for (const std::int64_t p : in.FaceConnectivity)
  {
    if (p < 0 || p >= static_cast<std::int64_t>(in.Points.size()))
    {
      return "a leaf face refers to point " + std::to_string(p) + " (the leaves have " +
        std::to_string(in.Points.size()) + " points)";
    }
  }
  return std::string();
}

/// The bones a leaf searches: per skeleton branch (a leaf searches only its own), or all.
struct BoneSearch
{
  int NumBranches = 0;
  std::vector<std::vector<int>> BranchBones;
  std::vector<int> AllBones;
  double TreeDiagonal = 0.0; ///< of the bones' bounding box

  explicit BoneSearch(const LeafAttachmentInput& in)
  {
    const std::size_t numBones = in.BoneStart.size();
    for (const int b : in.BoneBranch)
    {
      this->NumBranches = std::max(this->NumBranches, b + 1);
    }
    this->BranchBones.resize(static_cast<std::size_t>(this->NumBranches));
    for (std::size_t b = 0; b < numBones; ++b)
    {
      if (in.BoneBranch[b] >= 0)
      {
        this->BranchBones[static_cast<std::size_t>(in.BoneBranch[b])].push_back(
          static_cast<int>(b));
      }
    }
    this->AllBones.resize(numBones);
    glm::dvec3 treeLo(std::numeric_limits<double>::infinity()), treeHi(-treeLo);
    for (std::size_t b = 0; b < numBones; ++b)
    {
      this->AllBones[b] = static_cast<int>(b);
      treeLo = glm::min(treeLo, glm::min(in.BoneStart[b], in.BoneEnd[b]));
      treeHi = glm::max(treeHi, glm::max(in.BoneStart[b], in.BoneEnd[b]));
    }
    this->TreeDiagonal = numBones > 0 ? glm::length(treeHi - treeLo) : 0.0;
  }
};

/// The bounding box of `points` (indices into in.Points).
void LeafBounds(const LeafAttachmentInput& in,
  const std::vector<std::int64_t>& points,
  glm::dvec3& lo,
  glm::dvec3& hi)
{
  lo = glm::dvec3(std::numeric_limits<double>::infinity());
  hi = -lo;
  for (const std::int64_t p : points)
  {
    lo = glm::min(lo, in.Points[static_cast<std::size_t>(p)]);
    hi = glm::max(hi, in.Points[static_cast<std::size_t>(p)]);
  }
}

/// The closest bone of the leaf's own branch (the first of its faces' that the skeleton
/// knows), else of the whole tree. A leaf with no branch near it (a stray card, whose reader
/// branch is only the least far one) is hung on the nearest bone of the whole tree, and
/// counted for a warning; a leaf near some other branch but read as on its own keeps its own.
Closest FindLeafBone(const LeafAttachmentInput& in,
  const BoneSearch& search,
  const std::vector<std::int64_t>& points,
  const std::vector<std::size_t>& faces,
  double leafDiagonal,
  Leaf& leaf,
  LeafAttachmentResult& out)
{
  int branch = -1;
  for (const std::size_t f : faces)
  {
    const int source = in.FaceSourceBranch[f];
    if (source >= 0 && source < static_cast<int>(in.SourceBranchToBranch.size()))
    {
      const int b = in.SourceBranchToBranch[static_cast<std::size_t>(source)];
      if (b >= 0 && b < search.NumBranches &&
        !search.BranchBones[static_cast<std::size_t>(b)].empty())
      {
        branch = b;
        break;
      }
    }
  }
  leaf.BranchKnown = branch >= 0;
  Closest c = leaf.BranchKnown
    ? ClosestBone(in, points, search.BranchBones[static_cast<std::size_t>(branch)])
    : ClosestBone(in, points, search.AllBones);
  if (!leaf.BranchKnown)
  {
    ++out.UnknownBranchLeaves;
  }
  const double farLimit = std::max(5.0 * leafDiagonal, 0.05 * search.TreeDiagonal);
  if (std::sqrt(c.Distance2) > farLimit)
  {
    const Closest nearest = leaf.BranchKnown ? ClosestBone(in, points, search.AllBones) : c;
    if (std::sqrt(nearest.Distance2) > farLimit)
    {
      c = nearest;
      ++out.FarLeaves;
      out.FarthestLeafGap = std::max(out.FarthestLeafGap, std::sqrt(c.Distance2));
    }
  }
  return c;
}

/// Hangs `leaf` at `c`; on a joint of its branch, blended across it.
void HangLeaf(const LeafAttachmentInput& in, const BoneSearch& search, const Closest& c, Leaf& leaf)
{
  leaf.Bone = c.Bone;
  leaf.Parameter = c.Parameter;
  leaf.AttachPoint = c.Point;
  const auto bone = static_cast<std::size_t>(c.Bone);
  leaf.Branch = in.BoneBranch[bone];
  leaf.Tree = in.BoneTree.empty() ? 0 : in.BoneTree[bone];
  const double tol = in.JointTolerance;
  if (c.Parameter <= tol)
  {
    const int parent = in.BoneParent[bone];
    if (parent >= 0 && parent < static_cast<int>(in.BoneStart.size()) &&
      in.BoneBranch[static_cast<std::size_t>(parent)] == leaf.Branch)
    {
      leaf.OtherBone = parent;
      leaf.Parameter = 0.0;
      leaf.AttachPoint = in.BoneStart[bone];
    }
  }
  else if (c.Parameter >= 1.0 - tol && leaf.Branch >= 0)
  {
    for (const int next : search.BranchBones[static_cast<std::size_t>(leaf.Branch)])
    {
      if (in.BoneParent[static_cast<std::size_t>(next)] == c.Bone)
      {
        leaf.OtherBone = next;
        leaf.Parameter = 1.0;
        leaf.AttachPoint = in.BoneEnd[bone];
        break;
      }
    }
  }
}

/// The leaf's size (the largest distance between two of its vertices, rotation invariant;
/// the bounding-box diagonal for a piece too large to compare all pairs) and its unit normal.
void MeasureLeaf(const LeafAttachmentInput& in,
  const std::vector<std::int64_t>& points,
  const std::vector<std::size_t>& faces,
  double leafDiagonal,
  Leaf& leaf)
{
  leaf.Size = 0.0;
  if (points.size() <= 256)
  {
    for (std::size_t a = 0; a < points.size(); ++a)
    {
      for (std::size_t b = a + 1; b < points.size(); ++b)
      {
        leaf.Size = std::max(leaf.Size,
          glm::distance(in.Points[static_cast<std::size_t>(points[a])],
            in.Points[static_cast<std::size_t>(points[b])]));
      }
    }
  }
  else
  {
    leaf.Size = leafDiagonal;
  }
  glm::dvec3 normal(0.0);
  for (const std::size_t f : faces)
  {
    const std::int64_t begin = in.FaceOffsets[f], end = in.FaceOffsets[f + 1];
    for (std::int64_t k = begin; k < end; ++k)
    {
      const std::int64_t k1 = k + 1 < end ? k + 1 : begin;
      const glm::dvec3& a =
        in.Points[static_cast<std::size_t>(in.FaceConnectivity[static_cast<std::size_t>(k)])];
      const glm::dvec3& b =
        in.Points[static_cast<std::size_t>(in.FaceConnectivity[static_cast<std::size_t>(k1)])];
      normal += glm::cross(a, b); // Newell: twice the area vector, summed over edges
    }
  }
  const double n = glm::length(normal);
  leaf.Normal = n > 0.0 && std::isfinite(n) ? normal / n : glm::dvec3(0.0);
}

/// The leaf's texture frame (along it from the attach point, across it in its plane), and its
/// points' bones, weights and texture coordinates; a point two leaves share stays with the
/// first (`assigned`).
void SkinLeafPoints(const LeafAttachmentInput& in,
  const std::vector<std::int64_t>& points,
  const glm::dvec3& lo,
  const glm::dvec3& hi,
  Leaf& leaf,
  std::vector<char>& assigned,
  LeafAttachmentResult& out)
{
  glm::dvec3 centroid(0.0);
  for (const std::int64_t p : points)
  {
    centroid += in.Points[static_cast<std::size_t>(p)];
  }
  centroid /= static_cast<double>(points.size());
  glm::dvec3 along = centroid - leaf.AttachPoint;
  along -= glm::dot(along, leaf.Normal) * leaf.Normal;
  if (!(glm::length(along) > 0.0))
  {
    along = hi - lo;
  }
  along = glm::length(along) > 0.0 ? glm::normalize(along) : glm::dvec3(0, 1, 0);
  const glm::dvec3 across = glm::cross(leaf.Normal, along);
  leaf.Across = across;
  double vMin = std::numeric_limits<double>::infinity(), vMax = -vMin;
  double uMin = vMin, uMax = vMax;
  for (const std::int64_t p : points)
  {
    const glm::dvec3 d = in.Points[static_cast<std::size_t>(p)] - leaf.AttachPoint;
    vMin = std::min(vMin, glm::dot(d, along));
    vMax = std::max(vMax, glm::dot(d, along));
    uMin = std::min(uMin, glm::dot(d, across));
    uMax = std::max(uMax, glm::dot(d, across));
  }
  for (const std::int64_t p : points)
  {
    const auto i = static_cast<std::size_t>(p);
    if (assigned[i])
    {
      continue;
    }
    assigned[i] = 1;
    const glm::dvec3 d = in.Points[i] - leaf.AttachPoint;
    out.PointTCoords[2 * i] =
      static_cast<float>(uMax > uMin ? (glm::dot(d, across) - uMin) / (uMax - uMin) : 0.5);
    out.PointTCoords[2 * i + 1] =
      static_cast<float>(vMax > vMin ? (glm::dot(d, along) - vMin) / (vMax - vMin) : 0.5);
    out.PointBoneIds[4 * i] = leaf.Bone;
    out.PointBoneWeights[4 * i] = leaf.OtherBone >= 0 ? 0.5f : 1.0f;
    if (leaf.OtherBone >= 0)
    {
      out.PointBoneIds[4 * i + 1] = leaf.OtherBone;
      out.PointBoneWeights[4 * i + 1] = 0.5f;
    }
  }
}
} // namespace

LeafAttachmentResult AttachLeaves(const LeafAttachmentInput& in)
{
  LeafAttachmentResult out;
  int numLeaves = 0;
  out.Error = CheckLeafInput(in, numLeaves);
  if (!out.Error.empty())
  {
    return out;
  }
  const BoneSearch search(in);

  // Faces and points of each leaf.
  std::vector<std::vector<std::int64_t>> leafPoints(static_cast<std::size_t>(numLeaves));
  std::vector<std::vector<std::size_t>> leafFaces(static_cast<std::size_t>(numLeaves));
  for (std::size_t f = 0; f < in.FaceLeaf.size(); ++f)
  {
    const auto leaf = static_cast<std::size_t>(in.FaceLeaf[f]);
    leafFaces[leaf].push_back(f);
    for (std::int64_t k = in.FaceOffsets[f]; k < in.FaceOffsets[f + 1]; ++k)
    {
      leafPoints[leaf].push_back(in.FaceConnectivity[static_cast<std::size_t>(k)]);
    }
  }

  out.Leaves.resize(static_cast<std::size_t>(numLeaves));
  out.PointBoneIds.assign(4 * in.Points.size(), -1);
  out.PointBoneWeights.assign(4 * in.Points.size(), 0.0f);
  out.PointTCoords.assign(2 * in.Points.size(), 0.0f);
  std::vector<char> assigned(in.Points.size(), 0);
  for (std::size_t l = 0; l < leafPoints.size(); ++l)
  {
    std::vector<std::int64_t>& points = leafPoints[l];
    if (points.empty())
    {
      continue;
    }
    std::sort(points.begin(), points.end());
    points.erase(std::unique(points.begin(), points.end()), points.end());
    Leaf& leaf = out.Leaves[l];
    glm::dvec3 lo, hi;
    LeafBounds(in, points, lo, hi);
    const double diagonal = glm::length(hi - lo);
    HangLeaf(in, search, FindLeafBone(in, search, points, leafFaces[l], diagonal, leaf, out), leaf);
    MeasureLeaf(in, points, leafFaces[l], diagonal, leaf);
    SkinLeafPoints(in, points, lo, hi, leaf, assigned, out);
  }
  if (out.FarLeaves > 0)
  {
    out.Warnings.push_back(std::to_string(out.FarLeaves) +
      " leaves sit far from every branch (the farthest " + std::to_string(out.FarthestLeafGap) +
      " from a bone): each is attached to the nearest bone");
  }
  if (out.UnknownBranchLeaves > 0)
  {
    out.Warnings.push_back(std::to_string(out.UnknownBranchLeaves) +
      " leaves sit on no branch the skeleton holds: each is attached to the nearest bone");
  }
  out.Ok = true;
  return out;
}

namespace
{
/// The flutter angle of `leaf` at `time`.
double FlutterAngle(int leaf, double time, double strength, const LeafFlutterOptions& options)
{
  // splitmix64 of (seed, leaf): a phase in [0, 2 pi)
  std::uint64_t x =
    (static_cast<std::uint64_t>(options.Seed) << 32) ^ static_cast<std::uint32_t>(leaf);
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  x ^= x >> 31;
  const double phase = 6.283185307179586 * static_cast<double>(x >> 11) * 0x1.0p-53;
  const double amplitude = std::min(1.0, options.Amplitude * std::max(strength, 0.0));
  return amplitude * std::sin(6.283185307179586 * options.Frequency * time + phase);
}

/// Rodrigues' rotation of v about the unit axis k by angle a.
glm::dvec3 Turn(const glm::dvec3& v, const glm::dvec3& k, double a)
{
  const double c = std::cos(a), s = std::sin(a);
  return v * c + glm::cross(k, v) * s + k * glm::dot(k, v) * (1.0 - c);
}
} // namespace

glm::dvec3 FlutterPoint(const glm::dvec3& point,
  int leaf,
  const glm::dvec3& pivot,
  const glm::dvec3& axis,
  double time,
  double strength,
  const LeafFlutterOptions& options)
{
  if (glm::dot(axis, axis) == 0.0)
  {
    return point;
  }
  return pivot + Turn(point - pivot, axis, FlutterAngle(leaf, time, strength, options));
}

glm::dvec3 FlutterDirection(const glm::dvec3& direction,
  int leaf,
  const glm::dvec3& axis,
  double time,
  double strength,
  const LeafFlutterOptions& options)
{
  if (glm::dot(axis, axis) == 0.0)
  {
    return direction;
  }
  return Turn(direction, axis, FlutterAngle(leaf, time, strength, options));
}

//------------------------------------------------------------------------------
double LeafRank(long long leafId)
{
  const double golden = 0.61803398874989484820;
  const double x = static_cast<double>(leafId + 1) * golden;
  return x - std::floor(x);
}

double LeafKeptFraction(double distance, const LeafThinningOptions& options)
{
  if (!(options.StartDistance > 0.0) || !(distance > options.StartDistance))
  {
    return 1.0;
  }
  const double minimum = std::clamp(options.MinimumFraction, 1e-6, 1.0);
  return std::clamp(
    std::pow(options.StartDistance / distance, std::max(0.0, options.Exponent)), minimum, 1.0);
}

double LeafCardScale(double rank, double distance, const LeafThinningOptions& options)
{
  const double f = LeafKeptFraction(distance, options);
  const double w = std::max(1e-6, options.FadeWidth);
  const double a = f, b = f * (1.0 + w);
  // The mean squared fade over ranks 0..1 (the fade is 1 to a, linear to 0 at b).
  double meanSquare = 1.0;
  if (b <= 1.0)
  {
    meanSquare = a + (b - a) / 3.0;
  }
  else if (a < 1.0)
  {
    const double cut = (b - 1.0) / (b - a);
    meanSquare = a + (b - a) / 3.0 * (1.0 - cut * cut * cut);
  }
  const double fade = rank <= a ? 1.0 : rank >= b ? 0.0 : (b - rank) / (b - a);
  return fade / std::sqrt(meanSquare);
}

} // namespace treeremodel
