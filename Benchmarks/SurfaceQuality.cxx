// SPDX-License-Identifier: BSD-3-Clause
#include "SurfaceQuality.h"

#include "TreeArrayNames.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkIdList.h"
#include "vtkNew.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include <glm/geometric.hpp>
#include <glm/vec3.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <vector>

namespace treebench
{
namespace
{

struct Bone
{
  glm::dvec3 Start, End;
  int Parent, Branch, Level;
  double ArcStart, ArcEnd, BranchLength, RootWidth, TipWidth;

  double WidthAt(double arc) const
  {
    const double f = BranchLength > 0.0 ? std::clamp(arc / BranchLength, 0.0, 1.0) : 0.0;
    return RootWidth + f * (TipWidth - RootWidth);
  }
};

bool ReadBones(vtkPolyData* base, std::vector<Bone>& bones, std::string& error)
{
  vtkFieldData* fd = base->GetFieldData();
  const char* names[] = { treeremodel::arrays::BoneStart,
    treeremodel::arrays::BoneEnd,
    treeremodel::arrays::BoneParent,
    treeremodel::arrays::BoneBranch,
    treeremodel::arrays::BoneLevel,
    treeremodel::arrays::BoneArcLength,
    treeremodel::arrays::BoneBranchLength,
    treeremodel::arrays::BoneBranchWidthRange };
  vtkDataArray* a[8];
  for (int i = 0; i < 8; ++i)
  {
    a[i] = fd->GetArray(names[i]);
    if (!a[i] ||
      a[i]->GetNumberOfTuples() !=
        fd->GetArray(treeremodel::arrays::BoneStart)->GetNumberOfTuples())
    {
      error = std::string("the base mesh lacks the bone table array ") + names[i];
      return false;
    }
  }
  bones.resize(static_cast<std::size_t>(a[0]->GetNumberOfTuples()));
  for (vtkIdType b = 0; b < a[0]->GetNumberOfTuples(); ++b)
  {
    Bone& x = bones[static_cast<std::size_t>(b)];
    const double* s = a[0]->GetTuple3(b);
    x.Start = glm::dvec3(s[0], s[1], s[2]);
    const double* e = a[1]->GetTuple3(b);
    x.End = glm::dvec3(e[0], e[1], e[2]);
    x.Parent = static_cast<int>(a[2]->GetComponent(b, 0));
    x.Branch = static_cast<int>(a[3]->GetComponent(b, 0));
    x.Level = static_cast<int>(a[4]->GetComponent(b, 0));
    x.ArcStart = a[5]->GetComponent(b, 0);
    x.ArcEnd = a[5]->GetComponent(b, 1);
    x.BranchLength = a[6]->GetComponent(b, 0);
    x.RootWidth = a[7]->GetComponent(b, 0);
    x.TipWidth = a[7]->GetComponent(b, 1);
  }
  return true;
}

std::uint64_t EdgeKey(vtkIdType a, vtkIdType b)
{
  if (a > b)
  {
    std::swap(a, b);
  }
  return (static_cast<std::uint64_t>(a) << 32) | static_cast<std::uint64_t>(b);
}

/// Tips (a branch's last bone's end) in a hash grid, each with the radius around it where
/// the surface closes the tube.
class TipGrid
{
public:
  TipGrid(const std::vector<Bone>& bones)
  {
    std::unordered_map<int, std::size_t> last;
    for (std::size_t b = 0; b < bones.size(); ++b)
    {
      auto it = last.find(bones[b].Branch);
      if (it == last.end() || bones[b].ArcEnd > bones[it->second].ArcEnd)
      {
        last[bones[b].Branch] = b;
      }
    }
    std::vector<double> radii;
    for (const auto& entry : last)
    {
      const Bone& bone = bones[entry.second];
      this->Tips.push_back({ bone.End, bone.RootWidth });
      radii.push_back(bone.RootWidth);
    }
    std::sort(radii.begin(), radii.end());
    this->Cell = radii.empty() ? 1.0 : std::max(1e-9, radii[radii.size() / 2]);
    for (std::size_t t = 0; t < this->Tips.size(); ++t)
    {
      const glm::dvec3 lo = this->Tips[t].P - this->Tips[t].R;
      const glm::dvec3 hi = this->Tips[t].P + this->Tips[t].R;
      const auto l = this->CellOf(lo), h = this->CellOf(hi);
      for (long long x = l[0]; x <= h[0]; ++x)
        for (long long y = l[1]; y <= h[1]; ++y)
          for (long long z = l[2]; z <= h[2]; ++z)
            this->Cells[Key(x, y, z)].push_back(t);
    }
  }

  bool NearATip(const glm::dvec3& p) const
  {
    const auto c = this->CellOf(p);
    const auto it = this->Cells.find(Key(c[0], c[1], c[2]));
    if (it == this->Cells.end())
    {
      return false;
    }
    for (const std::size_t t : it->second)
    {
      if (glm::distance(p, this->Tips[t].P) < this->Tips[t].R)
      {
        return true;
      }
    }
    return false;
  }

private:
  struct Tip
  {
    glm::dvec3 P;
    double R;
  };
  std::array<long long, 3> CellOf(const glm::dvec3& p) const
  {
    return { static_cast<long long>(std::floor(p.x / this->Cell)),
      static_cast<long long>(std::floor(p.y / this->Cell)),
      static_cast<long long>(std::floor(p.z / this->Cell)) };
  }
  static std::uint64_t Key(long long x, long long y, long long z)
  {
    const auto h = [](long long v)
    { return static_cast<std::uint64_t>(v) * 0x9E3779B97F4A7C15ull; };
    return h(x) ^ (h(y) >> 1) ^ (h(z) << 1) ^
      (static_cast<std::uint64_t>(z) * 0xC2B2AE3D27D4EB4Full);
  }
  std::vector<Tip> Tips;
  double Cell = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> Cells;
};

/// (max - min) / mean radius of the closed loop where the plane through `centre` across
/// `axis` cuts the surface around `centre`; negative where no closed loop lies there.
double SectionRoundness(const std::vector<glm::dvec3>& points,
  const std::vector<std::array<vtkIdType, 3>>& triangles,
  const glm::dvec3& centre,
  const glm::dvec3& axis,
  double width,
  std::vector<std::size_t>& loopTriangles)
{
  std::unordered_map<std::uint64_t, int> pointOfEdge;
  std::vector<glm::dvec3> cut;
  std::vector<std::array<int, 2>> segments;
  std::vector<std::size_t> segmentTriangle;
  const double reach = 1.5 * width;
  auto edgePoint = [&](vtkIdType a, vtkIdType b, double da, double db)
  {
    const auto key = EdgeKey(a, b);
    const auto it = pointOfEdge.find(key);
    if (it != pointOfEdge.end())
    {
      return it->second;
    }
    const double f = da / (da - db);
    const glm::dvec3& pa = points[static_cast<std::size_t>(a)];
    const glm::dvec3& pb = points[static_cast<std::size_t>(b)];
    cut.push_back(pa + f * (pb - pa));
    pointOfEdge.emplace(key, static_cast<int>(cut.size() - 1));
    return static_cast<int>(cut.size() - 1);
  };
  for (std::size_t ti = 0; ti < triangles.size(); ++ti)
  {
    const auto& t = triangles[ti];
    double d[3];
    bool near = false;
    for (int k = 0; k < 3; ++k)
    {
      const glm::dvec3 v = points[static_cast<std::size_t>(t[k])] - centre;
      d[k] = glm::dot(v, axis);
      near = near || glm::length(v - d[k] * axis) < reach;
    }
    if (!near)
    {
      continue;
    }
    int ends[2], n = 0;
    for (int k = 0; k < 3 && n < 2; ++k)
    {
      const int j = (k + 1) % 3;
      if ((d[k] >= 0.0) != (d[j] >= 0.0) && std::fabs(d[k]) < reach && std::fabs(d[j]) < reach)
      {
        ends[n++] = edgePoint(t[k], t[j], d[k], d[j]);
      }
    }
    if (n == 2)
    {
      segments.push_back({ ends[0], ends[1] });
      segmentTriangle.push_back(ti);
    }
  }
  // Loops: the components of the segment graph. The one whose centre is nearest the bone's
  // is the bone's section; it counts only if closed (every point on two segments).
  std::vector<std::vector<int>> next(cut.size());
  for (const auto& s : segments)
  {
    next[static_cast<std::size_t>(s[0])].push_back(s[1]);
    next[static_cast<std::size_t>(s[1])].push_back(s[0]);
  }
  std::vector<int> component(cut.size(), -1);
  double bestDistance = width;
  double roundness = -1.0;
  for (std::size_t seed = 0; seed < cut.size(); ++seed)
  {
    if (component[seed] >= 0)
    {
      continue;
    }
    std::vector<int> members{ static_cast<int>(seed) };
    component[seed] = static_cast<int>(seed);
    bool closed = true;
    for (std::size_t m = 0; m < members.size(); ++m)
    {
      const auto& around = next[static_cast<std::size_t>(members[m])];
      closed = closed && around.size() == 2;
      for (const int o : around)
      {
        if (component[static_cast<std::size_t>(o)] < 0)
        {
          component[static_cast<std::size_t>(o)] = static_cast<int>(seed);
          members.push_back(o);
        }
      }
    }
    if (!closed || members.size() < 3)
    {
      continue;
    }
    // Centre weighted by the length of loop around each point: dense and sparse stretches
    // of the cut count by their extent, not by their vertex count.
    glm::dvec3 sum(0.0);
    double total = 0.0;
    for (const int m : members)
    {
      const auto& around = next[static_cast<std::size_t>(m)];
      const double w = 0.5 *
        (glm::distance(cut[static_cast<std::size_t>(m)], cut[static_cast<std::size_t>(around[0])]) +
          glm::distance(
            cut[static_cast<std::size_t>(m)], cut[static_cast<std::size_t>(around[1])]));
      sum += w * cut[static_cast<std::size_t>(m)];
      total += w;
    }
    const glm::dvec3 loopCentre = total > 0.0 ? sum / total : cut[seed];
    const double distance = glm::distance(loopCentre, centre);
    if (distance >= bestDistance)
    {
      continue;
    }
    double lo = 1e300, hi = 0.0, mean = 0.0;
    for (const int m : members)
    {
      glm::dvec3 r = cut[static_cast<std::size_t>(m)] - loopCentre;
      r -= glm::dot(r, axis) * axis;
      const double radius = glm::length(r);
      lo = std::min(lo, radius);
      hi = std::max(hi, radius);
      mean += radius;
    }
    mean /= static_cast<double>(members.size());
    if (mean > 0.0)
    {
      bestDistance = distance;
      roundness = (hi - lo) / mean;
      loopTriangles.clear();
      for (std::size_t s = 0; s < segments.size(); ++s)
      {
        if (component[static_cast<std::size_t>(segments[s][0])] == static_cast<int>(seed))
        {
          loopTriangles.push_back(segmentTriangle[s]);
        }
      }
    }
  }
  return roundness;
}

/// The round tubes the knuckles are measured against: each bone a cone with the skeleton's
/// widths at its two joints. A width is the cross-section's (for Xfrog, a square's side), so
/// the radius is calibrated once per tree: the median ratio of the base-mesh vertices'
/// distance from the one bone they hang from (their rings, between joints) to half the width
/// there.
class WidthTubes
{
public:
  bool Build(vtkPolyData* base, vtkPolyData* skeleton, const std::vector<Bone>& bones)
  {
    vtkDataArray* widths =
      skeleton ? skeleton->GetPointData()->GetArray(treeremodel::arrays::Width) : nullptr;
    if (!widths || skeleton->GetNumberOfCells() != static_cast<vtkIdType>(bones.size()))
    {
      return false;
    }
    this->Bones = &bones;
    this->Widths.resize(bones.size());
    for (vtkIdType c = 0; c < skeleton->GetNumberOfCells(); ++c)
    {
      const vtkIdType* ids;
      vtkIdType count;
      skeleton->GetCellPoints(c, count, ids);
      if (count != 2)
      {
        return false;
      }
      this->Widths[static_cast<std::size_t>(c)] = { widths->GetComponent(ids[0], 0),
        widths->GetComponent(ids[1], 0) };
    }
    std::vector<double> ratios;
    vtkDataArray* boneIds = base->GetPointData()->GetArray(treeremodel::arrays::BoneIds);
    vtkDataArray* boneWeights = base->GetPointData()->GetArray(treeremodel::arrays::BoneWeights);
    for (vtkIdType p = 0; boneIds && boneWeights && p < base->GetNumberOfPoints(); ++p)
    {
      const double b = boneIds->GetComponent(p, 0);
      if (boneWeights->GetComponent(p, 0) < 0.999 || !(b >= 0.0) ||
        b >= static_cast<double>(bones.size()))
      {
        continue;
      }
      double x[3];
      base->GetPoint(p, x);
      double t = 0.0;
      const double d = this->Distance(static_cast<std::size_t>(b), glm::dvec3(x[0], x[1], x[2]), t);
      const double half = this->HalfWidth(static_cast<std::size_t>(b), t);
      if (t > 0.02 && t < 0.98 && half > 0.0)
      {
        ratios.push_back(d / half);
      }
    }
    if (!ratios.empty())
    {
      std::nth_element(ratios.begin(), ratios.begin() + ratios.size() / 2, ratios.end());
      this->Scale = ratios[ratios.size() / 2];
    }
    return true;
  }

  /// The tube radius of bone b at t (0..1 along it).
  double Radius(std::size_t b, double t) const { return this->Scale * this->HalfWidth(b, t); }

  /// How far p lies outside bone b's tube (negative inside).
  double Outside(std::size_t b, const glm::dvec3& p) const
  {
    double t = 0.0;
    const double d = this->Distance(b, p, t);
    return d - this->Radius(b, t);
  }

  /// Distance from p to bone b, and the parameter of its closest point.
  double Distance(std::size_t b, const glm::dvec3& p, double& t) const
  {
    const Bone& bone = (*this->Bones)[b];
    const glm::dvec3 ab = bone.End - bone.Start;
    const double length2 = glm::dot(ab, ab);
    t = length2 > 0.0 ? std::clamp(glm::dot(p - bone.Start, ab) / length2, 0.0, 1.0) : 0.0;
    return glm::distance(p, bone.Start + t * ab);
  }

  double Scale = 1.0;

private:
  double HalfWidth(std::size_t b, double t) const
  {
    return 0.5 * (this->Widths[b][0] + t * (this->Widths[b][1] - this->Widths[b][0]));
  }

  const std::vector<Bone>* Bones = nullptr;
  std::vector<std::array<double, 2>> Widths;
};

/// Knuckle protrusion (SurfaceQuality::Junctions ... KnucklesAboveGoal).
void MeasureKnuckles(vtkPolyData* base,
  vtkPolyData* skeleton,
  const std::vector<Bone>& bones,
  const std::vector<glm::dvec3>& points,
  SurfaceQuality& q)
{
  WidthTubes tubes;
  if (!tubes.Build(base, skeleton, bones))
  {
    return;
  }
  q.TubeScale = tubes.Scale;
  struct Junction
  {
    glm::dvec3 Centre;
    double Reach, ChildWidth;
  };
  std::vector<Junction> junctions;
  for (std::size_t b = 0; b < bones.size(); ++b)
  {
    const Bone& child = bones[b];
    if (child.ArcStart > 0.0 || child.Level < 1 || child.Level > 3 || child.Parent < 0 ||
      static_cast<std::size_t>(child.Parent) >= bones.size())
    {
      continue;
    }
    const auto parent = static_cast<std::size_t>(child.Parent);
    double t = 0.0;
    tubes.Distance(parent, child.Start, t);
    const Bone& p = bones[parent];
    const double childRadius = tubes.Radius(b, 0.0);
    if (childRadius <= 0.0)
    {
      continue;
    }
    junctions.push_back({ p.Start + t * (p.End - p.Start),
      tubes.Radius(parent, t) + 4.0 * childRadius,
      2.0 * childRadius });
  }
  if (junctions.empty())
  {
    return;
  }
  // The refined vertices in a hash grid of the median reach.
  std::vector<double> reaches;
  for (const Junction& j : junctions)
  {
    reaches.push_back(j.Reach);
  }
  std::nth_element(reaches.begin(), reaches.begin() + reaches.size() / 2, reaches.end());
  const double cell = std::max(1e-9, reaches[reaches.size() / 2]);
  auto cellOf = [cell](const glm::dvec3& p)
  {
    return std::array<long long, 3>{ static_cast<long long>(std::floor(p.x / cell)),
      static_cast<long long>(std::floor(p.y / cell)),
      static_cast<long long>(std::floor(p.z / cell)) };
  };
  auto key = [](long long x, long long y, long long z)
  {
    return (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull) ^
      (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full) ^
      (static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull);
  };
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> grid;
  for (std::size_t p = 0; p < points.size(); ++p)
  {
    const auto c = cellOf(points[p]);
    grid[key(c[0], c[1], c[2])].push_back(p);
  }
  std::vector<double> protrusions;
  std::vector<std::size_t> near;
  for (const Junction& j : junctions)
  {
    near.clear();
    for (std::size_t b = 0; b < bones.size(); ++b)
    {
      if (tubes.Outside(b, j.Centre) < j.Reach)
      {
        near.push_back(b);
      }
    }
    double worst = 0.0;
    const auto lo = cellOf(j.Centre - j.Reach), hi = cellOf(j.Centre + j.Reach);
    for (long long x = lo[0]; x <= hi[0]; ++x)
      for (long long y = lo[1]; y <= hi[1]; ++y)
        for (long long z = lo[2]; z <= hi[2]; ++z)
        {
          const auto it = grid.find(key(x, y, z));
          if (it == grid.end())
          {
            continue;
          }
          for (const std::size_t p : it->second)
          {
            if (glm::distance(points[p], j.Centre) > j.Reach)
            {
              continue;
            }
            double outside = 1e300;
            for (const std::size_t b : near)
            {
              outside = std::min(outside, tubes.Outside(b, points[p]));
            }
            worst = std::max(worst, outside);
          }
        }
    protrusions.push_back(worst / j.ChildWidth);
  }
  q.Junctions = static_cast<int>(protrusions.size());
  for (const double p : protrusions)
  {
    q.WorstKnuckle = std::max(q.WorstKnuckle, p);
    q.KnucklesAboveGoal += p > 0.1;
  }
  std::nth_element(
    protrusions.begin(), protrusions.begin() + protrusions.size() / 2, protrusions.end());
  q.MedianKnuckle = protrusions[protrusions.size() / 2];
}

}

bool MeasureSurface(vtkPolyData* base,
  vtkPolyData* refined,
  SurfaceQuality& q,
  std::string& error,
  vtkPolyData* skeleton)
{

  std::vector<Bone> bones;
  if (!ReadBones(base, bones, error))
  {
    return false;
  }
  q = SurfaceQuality();
  std::vector<glm::dvec3> points(static_cast<std::size_t>(refined->GetNumberOfPoints()));
  for (vtkIdType p = 0; p < refined->GetNumberOfPoints(); ++p)
  {
    const double* x = refined->GetPoint(p);
    points[static_cast<std::size_t>(p)] = glm::dvec3(x[0], x[1], x[2]);
  }
  std::vector<std::array<vtkIdType, 3>> triangles;
  std::vector<glm::dvec3> normals;
  {
    vtkCellArray* polys = refined->GetPolys();
    vtkNew<vtkIdList> ids;
    for (polys->InitTraversal(); polys->GetNextCell(ids);)
    {
      if (ids->GetNumberOfIds() != 3)
      {
        continue;
      }
      const std::array<vtkIdType, 3> t{ ids->GetId(0), ids->GetId(1), ids->GetId(2) };
      const glm::dvec3 n =
        glm::cross(points[static_cast<std::size_t>(t[1])] - points[static_cast<std::size_t>(t[0])],
          points[static_cast<std::size_t>(t[2])] - points[static_cast<std::size_t>(t[0])]);
      const double length = glm::length(n);
      triangles.push_back(t);
      normals.push_back(length > 0.0 ? n / length : glm::dvec3(0.0));
    }
  }
  // Per refined triangle its base face, and per base face its triangles and bones.
  vtkDataArray* sourceFace = refined->GetCellData()->GetArray(treeremodel::arrays::SourceFaceId);
  vtkDataArray* faceBoneCount = base->GetCellData()->GetArray(treeremodel::arrays::FaceBoneCount);
  std::vector<int> trianglesOfFace(static_cast<std::size_t>(base->GetNumberOfCells()), 0);
  std::vector<vtkIdType> source(triangles.size(), -1);
  if (sourceFace && sourceFace->GetNumberOfTuples() == static_cast<vtkIdType>(triangles.size()))
  {
    for (std::size_t t = 0; t < triangles.size(); ++t)
    {
      const auto f = static_cast<vtkIdType>(sourceFace->GetComponent(static_cast<vtkIdType>(t), 0));
      if (f >= 0 && f < base->GetNumberOfCells())
      {
        source[t] = f;
        ++trianglesOfFace[static_cast<std::size_t>(f)];
      }
    }
  }
  vtkDataArray* faceBoneOffset = base->GetCellData()->GetArray(treeremodel::arrays::FaceBoneOffset);
  vtkDataArray* faceBones = base->GetFieldData()->GetArray(treeremodel::arrays::FaceBones);
  auto severalBranches = [&](vtkIdType f)
  {
    if (!faceBoneOffset || !faceBones || !faceBoneCount || f < 0)
    {
      return false;
    }
    const auto first = static_cast<vtkIdType>(faceBoneOffset->GetComponent(f, 0));
    const auto n = static_cast<vtkIdType>(faceBoneCount->GetComponent(f, 0));
    int branch = -1;
    for (vtkIdType e = first; e < first + n && e < faceBones->GetNumberOfTuples(); ++e)
    {
      const auto b = static_cast<std::size_t>(faceBones->GetComponent(e, 0));
      if (b < bones.size())
      {
        if (branch >= 0 && bones[b].Branch != branch)
        {
          return true;
        }
        branch = bones[b].Branch;
      }
    }
    return false;
  };
  vtkDataArray* levelArray = refined->GetCellData()->GetArray(treeremodel::arrays::Level);
  auto bonesOf = [&](vtkIdType f)
  { return faceBoneCount && f >= 0 ? static_cast<int>(faceBoneCount->GetComponent(f, 0)) : 1; };
  auto trianglesOf = [&](vtkIdType f)
  { return f >= 0 ? trianglesOfFace[static_cast<std::size_t>(f)] : 0; };

  // Creases.
  std::unordered_map<std::uint64_t, std::array<int, 3>> faces; // first face, second, count
  faces.reserve(triangles.size() * 2);
  for (std::size_t f = 0; f < triangles.size(); ++f)
  {
    for (int k = 0; k < 3; ++k)
    {
      auto& e = faces[EdgeKey(triangles[f][k], triangles[f][(k + 1) % 3])];
      e[std::min(e[2], 1)] = static_cast<int>(f);
      ++e[2];
    }
  }
  const TipGrid tips(bones);
  for (const auto& entry : faces)
  {
    if (entry.second[2] != 2)
    {
      continue;
    }
    const vtkIdType a = static_cast<vtkIdType>(entry.first >> 32);
    const vtkIdType b = static_cast<vtkIdType>(entry.first & 0xffffffffull);
    const glm::dvec3 mid =
      0.5 * (points[static_cast<std::size_t>(a)] + points[static_cast<std::size_t>(b)]);
    const glm::dvec3& n1 = normals[static_cast<std::size_t>(entry.second[0])];
    const glm::dvec3& n2 = normals[static_cast<std::size_t>(entry.second[1])];
    if (tips.NearATip(mid) || glm::length(n1) == 0.0 || glm::length(n2) == 0.0)
    {
      continue;
    }
    const double degrees =
      std::acos(std::clamp(glm::dot(n1, n2), -1.0, 1.0)) * 180.0 / 3.14159265358979323846;
    ++q.Edges;
    const int branchLevel = levelArray
      ? std::min(4, std::max(0, static_cast<int>(levelArray->GetComponent(entry.second[0], 0))))
      : 0;
    ++q.EdgesByLevel[branchLevel];
    q.CreasesByLevel[branchLevel] += degrees > 40.0;
    const bool junction = severalBranches(source[static_cast<std::size_t>(entry.second[0])]) ||
      severalBranches(source[static_cast<std::size_t>(entry.second[1])]);
    q.EdgesJunction += junction;
    q.EdgesAbove20 += degrees > 20.0;
    q.EdgesAbove40 += degrees > 40.0;
    if (degrees > 40.0)
    {
      const vtkIdType f1 = source[static_cast<std::size_t>(entry.second[0])];
      const vtkIdType f2 = source[static_cast<std::size_t>(entry.second[1])];
      q.CreasesBorder += f1 != f2;
      if (trianglesOf(f1) == 1 || trianglesOf(f2) == 1)
      {
        ++q.CreasesLevel1;
      }
      else if (bonesOf(f1) > 1 || bonesOf(f2) > 1)
      {
        ++q.CreasesBlend;
        q.CreasesJunction += junction;
      }
      else
      {
        ++q.CreasesOneBone;
      }
    }
    q.EdgesAbove60 += degrees > 60.0;
  }
  // Roundness, mid-bone on levels 0-2, away from the branch's root and tip and from every
  // branch root (a child's opening) within two widths of the cut.
  std::vector<std::size_t> roots;
  for (std::size_t b = 0; b < bones.size(); ++b)
  {
    if (bones[b].ArcStart <= 0.0)
    {
      roots.push_back(b);
    }
  }
  std::vector<double> all;
  for (const Bone& bone : bones)
  {
    if (bone.Level > 2)
    {
      continue;
    }
    const double arc = 0.5 * (bone.ArcStart + bone.ArcEnd);
    const double width = bone.WidthAt(arc);
    const glm::dvec3 centre = 0.5 * (bone.Start + bone.End);
    const glm::dvec3 along = bone.End - bone.Start;
    if (width <= 0.0 || glm::length(along) <= 0.0 || arc < 2.0 * bone.RootWidth ||
      arc > bone.BranchLength - 2.0 * width)
    {
      continue;
    }
    // A child starts on or inside its parent: its opening spans about its root width along
    // the parent from there.
    const glm::dvec3 axis = glm::normalize(along);
    bool opening = false;
    for (const std::size_t r : roots)
    {
      const glm::dvec3 v = bones[r].Start - centre;
      const double axial = std::fabs(glm::dot(v, axis));
      const double radial = glm::length(v - glm::dot(v, axis) * axis);
      if (bones[r].Branch != bone.Branch && radial < 1.5 * width &&
        axial < bones[r].RootWidth + 0.5 * width)
      {
        opening = true;
        break;
      }
    }
    if (opening)
    {
      continue;
    }
    std::vector<std::size_t> loop;
    const double roundness = SectionRoundness(points, triangles, centre, axis, width, loop);
    if (roundness < 0.0)
    {
      continue;
    }
    ++q.SectionsCut;
    all.push_back(roundness);
    if (roundness > q.WorstRoundness)
    {
      q.WorstSectionFewestTriangles = 1 << 30;
      q.WorstSectionMostBones = 0;
      for (const std::size_t t : loop)
      {
        q.WorstSectionFewestTriangles =
          std::min(q.WorstSectionFewestTriangles, trianglesOf(source[t]));
        q.WorstSectionMostBones = std::max(q.WorstSectionMostBones, bonesOf(source[t]));
      }
      double lo = 1e300, hi = 0.0, sum = 0.0;
      int n = 0;
      for (const std::size_t t : loop)
      {
        if (source[t] < 0)
        {
          continue;
        }
        const vtkIdType* ids;
        vtkIdType count;
        base->GetCellPoints(source[t], count, ids);
        for (vtkIdType k = 0; k < count; ++k)
        {
          double x[3];
          base->GetPoint(ids[k], x);
          glm::dvec3 v = glm::dvec3(x[0], x[1], x[2]) - bone.Start;
          v -= glm::dot(v, axis) * axis;
          const double r = glm::length(v);
          lo = std::min(lo, r);
          hi = std::max(hi, r);
          sum += r;
          ++n;
        }
      }
      q.WorstSectionCornerSpread = n > 0 && sum > 0.0 ? (hi - lo) / (sum / n) : 0.0;
    }
    q.WorstRoundness = std::max(q.WorstRoundness, roundness);
    (bone.Level == 0 ? q.TrunkRoundness : q.LimbRoundness) =
      std::max(bone.Level == 0 ? q.TrunkRoundness : q.LimbRoundness, roundness);
  }
  if (!all.empty())
  {
    std::nth_element(all.begin(), all.begin() + all.size() / 2, all.end());
    q.MedianRoundness = all[all.size() / 2];
  }
  MeasureKnuckles(base, skeleton, bones, points, q);
  return true;
}

}
