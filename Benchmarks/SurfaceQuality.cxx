// SPDX-License-Identifier: BSD-3-Clause
#include "SurfaceQuality.h"

#include "TreeArrayNames.h"
#include "TreeFaceBones.h"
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
/// `axis` cuts the surface around `centre`; -1 where no closed loop lies there, -2 where the
/// loops there lie on another branch's surface: a loop counts only if at least half of its
/// triangles are `onBranch` (their base faces weigh the measured bone's branch), else a branch
/// that runs inside a neighbour is measured by the neighbour's tube.
template<typename OnBranch>
double SectionRoundness(const std::vector<glm::dvec3>& points,
  const std::vector<std::array<vtkIdType, 3>>& triangles,
  const glm::dvec3& centre,
  const glm::dvec3& axis,
  double width,
  const OnBranch& onBranch,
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
    std::size_t own = 0, all = 0;
    for (std::size_t k = 0; k < segments.size(); ++k)
    {
      if (component[static_cast<std::size_t>(segments[k][0])] == static_cast<int>(seed))
      {
        ++all;
        own += onBranch(segmentTriangle[k]) ? 1 : 0;
      }
    }
    if (2 * own < all)
    {
      roundness = roundness < 0.0 ? -2.0 : roundness;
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

/// The polynomial smooth minimum: min(a, b) where they differ by more than k, else up to
/// k / 4 below it (at a == b). As a distance, the union of two solids with a fillet in
/// their crotch that stands at most k / 4 outside the sharp union.
double SmoothMin(double a, double b, double k)
{
  if (k <= 0.0)
  {
    return std::min(a, b);
  }
  const double h = std::max(k - std::fabs(a - b), 0.0) / k;
  return std::min(a, b) - 0.25 * k * h * h;
}

/// One junction of a level 1-3 branch with its parent.
struct Junction
{
  glm::dvec3 Centre; // the closest point on the parent's bone to the child's root
  double Reach, ChildWidth;
  int ParentBone, ChildBone, ParentBranch, ChildBranch;
};

/// Where the worst point of one junction's collar stands (over the child's width).
struct CollarResult
{
  double Blended = 0.0, Sharp = 0.0;
  bool OnChild = false; // the blended worst on a face that weighs the child's branch
};

/// The knuckle measure's tables (SurfaceQuality::Junctions ... KnuckleLevel): per base face
/// its bones and their branches, per measured vertex its triangles, the vertices in a hash
/// grid; then one junction at a time.
class CollarMeasure
{
public:
  CollarMeasure(const std::vector<Bone>& bones,
    const WidthTubes& tubes,
    const std::vector<glm::dvec3>& points,
    const std::vector<std::array<vtkIdType, 3>>& triangles,
    const std::vector<vtkIdType>& faceOf,
    const KnuckleOptions& options)
    : Bones(bones)
    , Tubes(tubes)
    , Points(points)
    , Triangles(triangles)
    , FaceOf(faceOf)
    , Options(options)
    , Stamp(triangles.size(), -1)
  {
  }

  /// Per base face its bones, and the (at most two) branches they belong to (-2: a third).
  /// False without the face-bone tables.
  bool ReadFaceBones(vtkPolyData* base)
  {
    const treeremodel::FaceBoneArrays lists = treeremodel::FaceBonesOf(base);
    vtkDataArray* offsets = lists.Offset;
    vtkDataArray* counts = lists.Count;
    vtkDataArray* entries = lists.Bones;
    if (!offsets || !counts || !entries)
    {
      return false;
    }
    const auto faces = static_cast<std::size_t>(base->GetNumberOfCells());
    this->BoneOffset.assign(faces + 1, 0);
    this->FaceBranches.assign(faces, { -1, -1 });
    for (std::size_t f = 0; f < faces; ++f)
    {
      const auto face = static_cast<vtkIdType>(f);
      const auto first = static_cast<vtkIdType>(offsets->GetComponent(face, 0));
      const auto n = static_cast<vtkIdType>(counts->GetComponent(face, 0));
      auto& branches = this->FaceBranches[f];
      for (vtkIdType e = std::max<vtkIdType>(first, 0);
           e < first + n && e < entries->GetNumberOfTuples();
           ++e)
      {
        const double id = entries->GetComponent(e, 0);
        if (!(id >= 0.0) || id >= static_cast<double>(this->Bones.size()))
        {
          continue;
        }
        this->FaceBoneIds.push_back(static_cast<int>(id));
        const int branch = this->Bones[static_cast<std::size_t>(id)].Branch;
        if (branches[0] == -1 || branches[0] == branch)
        {
          branches[0] = branch;
        }
        else if (branches[1] == -1 || branches[1] == branch)
        {
          branches[1] = branch;
        }
        else
        {
          branches[0] = branches[1] = -2;
        }
      }
      this->BoneOffset[f + 1] = this->FaceBoneIds.size();
    }
    return true;
  }

  /// Each level 1-3 branch's first bone with its parent bone.
  std::vector<Junction> FindJunctions() const
  {
    std::vector<Junction> junctions;
    for (std::size_t b = 0; b < this->Bones.size(); ++b)
    {
      const Bone& child = this->Bones[b];
      if (child.ArcStart > 0.0 || child.Level < 1 || child.Level > 3 || child.Parent < 0 ||
        static_cast<std::size_t>(child.Parent) >= this->Bones.size())
      {
        continue;
      }
      const auto parent = static_cast<std::size_t>(child.Parent);
      double t = 0.0;
      this->Tubes.Distance(parent, child.Start, t);
      const Bone& p = this->Bones[parent];
      const double childRadius = this->Tubes.Radius(b, 0.0);
      if (childRadius <= 0.0 || p.Branch == child.Branch)
      {
        continue;
      }
      junctions.push_back({ p.Start + t * (p.End - p.Start),
        this->Tubes.Radius(parent, t) + 4.0 * childRadius,
        2.0 * childRadius,
        static_cast<int>(parent),
        static_cast<int>(b),
        p.Branch,
        child.Branch });
    }
    return junctions;
  }

  /// Per vertex its triangles, and the vertices in a hash grid of `cell`.
  void Index(double cell)
  {
    this->Cell = std::max(1e-9, cell);
    this->VertexOffset.assign(this->Points.size() + 1, 0);
    for (const auto& t : this->Triangles)
    {
      for (const vtkIdType v : t)
      {
        ++this->VertexOffset[static_cast<std::size_t>(v) + 1];
      }
    }
    for (std::size_t v = 0; v < this->Points.size(); ++v)
    {
      this->VertexOffset[v + 1] += this->VertexOffset[v];
    }
    this->VertexTriangles.resize(this->VertexOffset.back());
    std::vector<std::size_t> fill(this->VertexOffset.begin(), this->VertexOffset.end() - 1);
    for (std::size_t t = 0; t < this->Triangles.size(); ++t)
    {
      for (const vtkIdType v : this->Triangles[t])
      {
        this->VertexTriangles[fill[static_cast<std::size_t>(v)]++] = t;
      }
    }
    for (std::size_t p = 0; p < this->Points.size(); ++p)
    {
      const auto c = this->CellOf(this->Points[p]);
      this->Grid[Key(c[0], c[1], c[2])].push_back(p);
    }
  }

  /// The worst point of junction `index`'s collar: each collar triangle with a corner within
  /// reach, at its points within reach on the options' barycentric grid.
  CollarResult Measure(const Junction& j, int index)
  {
    this->NearTubes(j);
    CollarResult worst;
    const int n = std::min(std::max(1, this->Options.Samples), 1 << 10); // u + v stays within int
    const auto lo = this->CellOf(j.Centre - j.Reach), hi = this->CellOf(j.Centre + j.Reach);
    for (long long x = lo[0]; x <= hi[0]; ++x)
      for (long long y = lo[1]; y <= hi[1]; ++y)
        for (long long z = lo[2]; z <= hi[2]; ++z)
        {
          const auto it = this->Grid.find(Key(x, y, z));
          for (std::size_t i = 0; it != this->Grid.end() && i < it->second.size(); ++i)
          {
            const std::size_t p = it->second[i];
            if (glm::distance(this->Points[p], j.Centre) > j.Reach)
            {
              continue;
            }
            for (std::size_t e = this->VertexOffset[p]; e < this->VertexOffset[p + 1]; ++e)
            {
              const std::size_t t = this->VertexTriangles[e];
              if (this->Stamp[t] == index || !this->CollarFace(this->FaceOf[t], j))
              {
                continue;
              }
              this->Stamp[t] = index;
              const glm::dvec3& a = this->Points[static_cast<std::size_t>(this->Triangles[t][0])];
              const glm::dvec3 ab =
                this->Points[static_cast<std::size_t>(this->Triangles[t][1])] - a;
              const glm::dvec3 ac =
                this->Points[static_cast<std::size_t>(this->Triangles[t][2])] - a;
              for (int u = 0; u <= n; ++u)
              {
                for (int v = 0; v <= n - u; ++v)
                {
                  this->MeasurePoint(
                    a + (double(u) / n) * ab + (double(v) / n) * ac, this->FaceOf[t], j, worst);
                }
              }
            }
          }
        }
    worst.Blended /= j.ChildWidth;
    worst.Sharp /= j.ChildWidth;
    return worst;
  }

private:
  /// The parent branch's and the child branch's tubes within reach (with CollarOnly off,
  /// every tube within reach, as one sharp union).
  void NearTubes(const Junction& j)
  {
    this->NearParent.clear();
    this->NearChild.clear();
    for (std::size_t b = 0; b < this->Bones.size(); ++b)
    {
      const int branch = this->Bones[b].Branch;
      if ((!this->Options.CollarOnly || branch == j.ParentBranch || branch == j.ChildBranch) &&
        this->Tubes.Outside(b, j.Centre) < j.Reach)
      {
        (this->Options.CollarOnly && branch == j.ChildBranch ? this->NearChild : this->NearParent)
          .push_back(b);
      }
    }
  }

  void MeasurePoint(const glm::dvec3& x, vtkIdType face, const Junction& j, CollarResult& worst)
  {
    if (glm::distance(x, j.Centre) > j.Reach)
    {
      return;
    }
    double toParent = 1e300, toChild = 1e300;
    for (const std::size_t b : this->NearParent)
    {
      toParent = std::min(toParent, this->Tubes.Outside(b, x));
    }
    for (const std::size_t b : this->NearChild)
    {
      toChild = std::min(toChild, this->Tubes.Outside(b, x));
    }
    worst.Sharp = std::max(worst.Sharp, std::min(toParent, toChild));
    const double outside = SmoothMin(toParent, toChild, this->Options.Blend * j.ChildWidth);
    if (outside > worst.Blended)
    {
      worst.Blended = outside;
      worst.OnChild = this->WeighsBranch(face, j.ChildBranch);
    }
  }

  /// A face belongs to the junction's collar when it weighs the junction's parent or child
  /// bone and no bone outside the parent's and the child's branches: the knuckle, the
  /// child's first rings and the parent's faces beside them, not a sibling's or a
  /// grandchild's opening nearby (those are junctions of their own).
  bool CollarFace(vtkIdType f, const Junction& j) const
  {
    if (!this->Options.CollarOnly)
    {
      return true;
    }
    if (f < 0 || static_cast<std::size_t>(f) >= this->FaceBranches.size())
    {
      return false;
    }
    for (const int branch : this->FaceBranches[static_cast<std::size_t>(f)])
    {
      if (branch != -1 && branch != j.ParentBranch && branch != j.ChildBranch)
      {
        return false;
      }
    }
    for (std::size_t e = this->BoneOffset[static_cast<std::size_t>(f)];
         e < this->BoneOffset[static_cast<std::size_t>(f) + 1];
         ++e)
    {
      if (this->FaceBoneIds[e] == j.ParentBone || this->FaceBoneIds[e] == j.ChildBone)
      {
        return true;
      }
    }
    return false;
  }

  bool WeighsBranch(vtkIdType f, int branch) const
  {
    if (f < 0 || static_cast<std::size_t>(f) >= this->FaceBranches.size())
    {
      return false;
    }
    for (std::size_t e = this->BoneOffset[static_cast<std::size_t>(f)];
         e < this->BoneOffset[static_cast<std::size_t>(f) + 1];
         ++e)
    {
      if (this->Bones[static_cast<std::size_t>(this->FaceBoneIds[e])].Branch == branch)
      {
        return true;
      }
    }
    return false;
  }

  std::array<long long, 3> CellOf(const glm::dvec3& p) const
  {
    return { static_cast<long long>(std::floor(p.x / this->Cell)),
      static_cast<long long>(std::floor(p.y / this->Cell)),
      static_cast<long long>(std::floor(p.z / this->Cell)) };
  }
  static std::uint64_t Key(long long x, long long y, long long z)
  {
    return (static_cast<std::uint64_t>(x) * 0x9E3779B97F4A7C15ull) ^
      (static_cast<std::uint64_t>(y) * 0xC2B2AE3D27D4EB4Full) ^
      (static_cast<std::uint64_t>(z) * 0x165667B19E3779F9ull);
  }

  const std::vector<Bone>& Bones;
  const WidthTubes& Tubes;
  const std::vector<glm::dvec3>& Points;
  const std::vector<std::array<vtkIdType, 3>>& Triangles;
  const std::vector<vtkIdType>& FaceOf;
  const KnuckleOptions& Options;
  std::vector<std::size_t> BoneOffset;
  std::vector<int> FaceBoneIds;
  std::vector<std::array<int, 2>> FaceBranches;
  std::vector<std::size_t> VertexOffset, VertexTriangles;
  double Cell = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> Grid;
  std::vector<int> Stamp; // the last junction that measured the triangle
  std::vector<std::size_t> NearParent, NearChild;
};

/// Knuckle protrusion (SurfaceQuality::Junctions ... KnuckleLevel). `faceOf` gives each of
/// `triangles` its base face (-1: none).
void MeasureKnuckles(vtkPolyData* base,
  vtkPolyData* skeleton,
  const std::vector<Bone>& bones,
  const std::vector<glm::dvec3>& points,
  const std::vector<std::array<vtkIdType, 3>>& triangles,
  const std::vector<vtkIdType>& faceOf,
  const KnuckleOptions& options,
  SurfaceQuality& q)
{
  WidthTubes tubes;
  if (!tubes.Build(base, skeleton, bones))
  {
    return;
  }
  CollarMeasure collars(bones, tubes, points, triangles, faceOf, options);
  if (!collars.ReadFaceBones(base))
  {
    return;
  }
  q.TubeScale = tubes.Scale;
  const std::vector<Junction> junctions = collars.FindJunctions();
  if (junctions.empty())
  {
    return;
  }
  std::vector<double> reaches;
  for (const Junction& j : junctions)
  {
    reaches.push_back(j.Reach);
  }
  std::nth_element(reaches.begin(), reaches.begin() + reaches.size() / 2, reaches.end());
  collars.Index(reaches[reaches.size() / 2]);
  std::vector<double> sharps;
  for (std::size_t i = 0; i < junctions.size(); ++i)
  {
    const CollarResult r = collars.Measure(junctions[i], static_cast<int>(i));
    q.KnuckleByJunction.push_back(r.Blended);
    q.KnuckleLevel.push_back(bones[static_cast<std::size_t>(junctions[i].ChildBone)].Level);
    sharps.push_back(r.Sharp);
    q.WorstKnuckle = std::max(q.WorstKnuckle, r.Blended);
    q.SharpWorstKnuckle = std::max(q.SharpWorstKnuckle, r.Sharp);
    q.KnucklesAboveGoal += r.Blended > 0.1;
    q.KnucklesWorstOnChild += r.Blended > 0.1 && r.OnChild;
  }
  q.Junctions = static_cast<int>(junctions.size());
  std::vector<double> blended = q.KnuckleByJunction;
  std::nth_element(blended.begin(), blended.begin() + blended.size() / 2, blended.end());
  q.MedianKnuckle = blended[blended.size() / 2];
  std::nth_element(sharps.begin(), sharps.begin() + sharps.size() / 2, sharps.end());
  q.SharpMedianKnuckle = sharps[sharps.size() / 2];
}
}

bool MeasureSurface(vtkPolyData* base,
  vtkPolyData* refined,
  SurfaceQuality& q,
  std::string& error,
  vtkPolyData* skeleton,
  const KnuckleOptions& knuckles)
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
  std::vector<vtkIdType> cellOfTriangle;
  std::vector<glm::dvec3> normals;
  {
    vtkCellArray* polys = refined->GetPolys();
    vtkNew<vtkIdList> ids;
    vtkIdType cell = 0;
    for (polys->InitTraversal(); polys->GetNextCell(ids); ++cell)
    {
      if (ids->GetNumberOfIds() != 3)
      {
        continue;
      }
      cellOfTriangle.push_back(cell);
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
  const treeremodel::FaceBoneArrays lists = treeremodel::FaceBonesOf(base);
  vtkDataArray* faceBoneCount = lists.Count;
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
  vtkDataArray* faceBoneOffset = lists.Offset;
  vtkDataArray* faceBones = lists.Bones;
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
  // whether base face f weighs a bone of `branch` (a face of unknown origin counts as one)
  auto weighsBranch = [&](vtkIdType f, int branch)
  {
    if (!faceBoneOffset || !faceBones || !faceBoneCount || f < 0)
    {
      return true;
    }
    const auto first = static_cast<vtkIdType>(faceBoneOffset->GetComponent(f, 0));
    const auto n = static_cast<vtkIdType>(faceBoneCount->GetComponent(f, 0));
    for (vtkIdType e = first; e < first + n && e < faceBones->GetNumberOfTuples(); ++e)
    {
      const auto b = static_cast<std::size_t>(faceBones->GetComponent(e, 0));
      if (b < bones.size() && bones[b].Branch == branch)
      {
        return true;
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
    const auto onBranch = [&](std::size_t t) { return weighsBranch(source[t], bone.Branch); };
    const double roundness =
      SectionRoundness(points, triangles, centre, axis, width, onBranch, loop);
    q.SectionsOnAnotherBranch += roundness == -2.0 ? 1 : 0;
    if (roundness < 0.0)
    {
      continue;
    }
    ++q.SectionsCut;
    q.TrunkSectionsCut += bone.Level == 0;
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
  // The trunk cut at eighths of each bone, not only its middle: a simplified trunk has a
  // child at every joint, so most bone middles lie at an opening and are left out.
  for (const Bone& bone : bones)
  {
    if (bone.Level != 0)
    {
      continue;
    }
    const glm::dvec3 along = bone.End - bone.Start;
    if (glm::length(along) <= 0.0)
    {
      continue;
    }
    const glm::dvec3 axis = glm::normalize(along);
    for (int eighth = 1; eighth < 8; ++eighth)
    {
      const double f = eighth / 8.0;
      const double arc = bone.ArcStart + f * (bone.ArcEnd - bone.ArcStart);
      const double width = bone.WidthAt(arc);
      const glm::dvec3 centre = bone.Start + f * along;
      if (width <= 0.0 || arc < 2.0 * bone.RootWidth || arc > bone.BranchLength - 2.0 * width)
      {
        continue;
      }
      bool opening = false;
      for (const std::size_t r : roots)
      {
        const glm::dvec3 v = bones[r].Start - centre;
        const double axial = std::fabs(glm::dot(v, axis));
        const double radial = glm::length(v - glm::dot(v, axis) * axis);
        opening = opening ||
          (bones[r].Branch != bone.Branch && radial < 1.5 * width &&
            axial < bones[r].RootWidth + 0.5 * width);
      }
      std::vector<std::size_t> loop;
      const auto onBranch = [&](std::size_t t) { return weighsBranch(source[t], bone.Branch); };
      const double roundness =
        opening ? -1.0 : SectionRoundness(points, triangles, centre, axis, width, onBranch, loop);
      if (roundness >= 0.0)
      {
        ++q.TrunkEighthsCut;
        q.TrunkEighthsRoundness = std::max(q.TrunkEighthsRoundness, roundness);
      }
    }
  }
  // The knuckles need every triangle's base face: SourceFaceId on a refined mesh, the
  // triangle itself where the base mesh (or a copy of it) is measured as it stands.
  std::vector<vtkIdType> faceOf(triangles.size(), -1);
  const bool itself = !sourceFace && refined->GetNumberOfCells() == base->GetNumberOfCells() &&
    refined->GetNumberOfPolys() == refined->GetNumberOfCells();
  for (std::size_t t = 0; t < triangles.size(); ++t)
  {
    const vtkIdType cell = cellOfTriangle[t];
    const vtkIdType f = itself ? cell
      : sourceFace && cell < sourceFace->GetNumberOfTuples()
      ? static_cast<vtkIdType>(sourceFace->GetComponent(cell, 0))
      : -1;
    faceOf[t] = f >= 0 && f < base->GetNumberOfCells() ? f : -1;
  }
  MeasureKnuckles(base, skeleton, bones, points, triangles, faceOf, knuckles, q);
  return true;
}

}
