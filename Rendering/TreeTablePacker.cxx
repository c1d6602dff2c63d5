// SPDX-License-Identifier: BSD-3-Clause
#include "TreeTablePacker.h"

#include "TreeFaceBones.h"
#include "TreeRefinement.h"
#include "TreeRefinementMath.h"
#include "TreeTableLayout.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationIntegerVectorKey.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkWindAnimator.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>

namespace treeremodel
{
namespace
{
namespace layout = tables;

vtkDataArray* CellArray(vtkPolyData* poly, const char* name)
{
  return poly->GetCellData()->GetArray(name);
}

vtkDataArray* FieldArray(vtkPolyData* poly, const char* name)
{
  return poly->GetFieldData() ? poly->GetFieldData()->GetArray(name) : nullptr;
}

// One packing run: the input's arrays, checked, and the tables being written.
class TablePacker
{
public:
  TablePacker(vtkPolyData* poly, TreeTableSummary& summary, TreeTableTexels& texels)
    : Poly(poly)
    , Summary(summary)
    , Texels(texels)
  {
  }

  bool GatherInput(std::string& why);
  void ChooseModelScale();
  bool PackFaces(std::string& why);
  void PackNeighboursAndCorners();
  void BuildRuns(std::size_t maxRunLength);
  bool PackFaceBones(std::string& why);
  void PackBones();

private:
  glm::vec3 Scaled(const double p[3]) const
  {
    return glm::vec3(static_cast<float>(p[0]), static_cast<float>(p[1]), static_cast<float>(p[2])) *
      this->Scale;
  }
  float* FaceRecord(std::size_t f) { return &this->Texels.Faces[layout::face::Floats * f]; }

  vtkPolyData* Poly;
  TreeTableSummary& Summary;
  TreeTableTexels& Texels;
  vtkCellArray* Polys = nullptr;
  vtkIdType NumberOfFaces = 0;
  vtkIdType NumberOfBones = 0;
  vtkIdType NumberOfEntries = 0;
  vtkDataArray* Area = nullptr;
  vtkDataArray* Level = nullptr;
  FaceBoneArrays FaceLists; // stored or derived: held for the run
  vtkDataArray* Offset = nullptr;
  vtkDataArray* Count = nullptr;
  vtkDataArray* FaceBones = nullptr;
  vtkDataArray* FaceWeights = nullptr;
  vtkDataArray* Start = nullptr;
  vtkDataArray* End = nullptr;
  vtkDataArray* Arc = nullptr;
  vtkDataArray* BoneLevel = nullptr;
  vtkDataArray* BranchLength = nullptr;
  vtkDataArray* RootWidth = nullptr;
  float Scale = 1.0f;
  std::vector<std::array<std::int64_t, 3>> Triangles;
  // per bone: sum of (summed corner weight x face area), and of the weights
  std::vector<double> BoneAreaSum, BoneWeightSum;
};

// The input's shape: triangles only, every array there, the tables' sizes consistent.
bool TablePacker::GatherInput(std::string& why)
{
  vtkPolyData* poly = this->Poly;
  this->Polys = poly->GetPolys();
  const vtkIdType numFaces = this->Polys ? this->Polys->GetNumberOfCells() : 0;
  this->NumberOfFaces = numFaces;
  if (numFaces == 0 || numFaces != poly->GetNumberOfCells())
  {
    why = "it must consist of triangles only";
    return false;
  }
  if (numFaces > (vtkIdType(1) << 24))
  {
    why = "it has more than 2^24 faces (face indices travel as exact floats)";
    return false;
  }
  if (this->Polys->GetMaxCellSize() != 3 ||
    this->Polys->GetNumberOfConnectivityIds() != 3 * numFaces)
  {
    why = "a polygon is not a triangle";
    return false;
  }
  for (const char* name : TreeTableCellArrays)
  {
    if (!CellArray(poly, name))
    {
      why = std::string("no array ") + name + "; run vtkSkinWeighter first";
      return false;
    }
  }
  for (const char* name : TreeTableFieldArrays)
  {
    if (!FieldArray(poly, name))
    {
      why = std::string("no array ") + name + "; run vtkSkinWeighter first";
      return false;
    }
  }
  this->Area = CellArray(poly, arrays::FaceArea);
  this->Level = CellArray(poly, arrays::Level);
  this->FaceLists = FaceBonesOf(poly);
  if (!this->FaceLists)
  {
    why = "no per-face bone lists (FaceBoneOffset, FaceBoneCount, FaceBones, FaceBoneWeights) "
          "and no point BoneIds / BoneWeights to derive them from; run vtkSkinWeighter first";
    return false;
  }
  this->Offset = this->FaceLists.Offset;
  this->Count = this->FaceLists.Count;
  this->FaceBones = this->FaceLists.Bones;
  this->FaceWeights = this->FaceLists.Weights;
  this->Start = FieldArray(poly, arrays::BoneStart);
  this->End = FieldArray(poly, arrays::BoneEnd);
  this->Arc = FieldArray(poly, arrays::BoneArcLength);
  this->BoneLevel = FieldArray(poly, arrays::BoneLevel);
  this->BranchLength = FieldArray(poly, arrays::BoneBranchLength);
  this->RootWidth = FieldArray(poly, arrays::BoneBranchRootWidth);
  const vtkIdType numBones = this->Start->GetNumberOfTuples();
  const vtkIdType numEntries = this->FaceBones->GetNumberOfTuples();
  this->NumberOfBones = numBones;
  this->NumberOfEntries = numEntries;
  if (this->Start->GetNumberOfComponents() != 3 || this->End->GetNumberOfComponents() != 3 ||
    this->Arc->GetNumberOfComponents() != 2 || this->FaceWeights->GetNumberOfComponents() != 3 ||
    this->End->GetNumberOfTuples() != numBones || this->Arc->GetNumberOfTuples() != numBones ||
    this->BoneLevel->GetNumberOfTuples() != numBones ||
    this->BranchLength->GetNumberOfTuples() != numBones ||
    this->RootWidth->GetNumberOfTuples() != numBones ||
    this->FaceWeights->GetNumberOfTuples() != numEntries)
  {
    why = "the bone or face-bone tables have inconsistent sizes";
    return false;
  }
  return true;
}

// The tables and the shaders work in model coordinates times ModelScale, a power of
// two that brings the tree to about unit size: float lengths, their squares and
// cross products then neither overflow nor underflow, whether the tree measures
// 1e-30 units or 1e30, and the scaling is exact (models that fit in float).
void TablePacker::ChooseModelScale()
{
  double bounds[6];
  this->Poly->GetBounds(bounds);
  const double dx = bounds[1] - bounds[0], dy = bounds[3] - bounds[2], dz = bounds[5] - bounds[4];
  const double diagonal = std::sqrt(dx * dx + dy * dy + dz * dz);
  this->Summary.InputDiagonal = diagonal > 0.0 ? diagonal : 1.0;
  this->Summary.ModelScale =
    std::ldexp(1.0, std::max(-120, std::min(120, -std::ilogb(this->Summary.InputDiagonal))));
  this->Scale = static_cast<float>(this->Summary.ModelScale);
}

// Per face: centroid and area, level and bone range; the triangles for the neighbours.
bool TablePacker::PackFaces(std::string& why)
{
  namespace face = layout::face;
  const double modelScale = this->Summary.ModelScale;
  vtkPoints* points = this->Poly->GetPoints();
  this->Texels.Faces.assign(static_cast<std::size_t>(face::Floats * this->NumberOfFaces), -1.0f);
  this->Triangles.reserve(static_cast<std::size_t>(this->NumberOfFaces));
  this->Summary.MaxFaceArea = 0.0;
  int maxLevel = 0;
  vtkIdType f = 0;
  vtkIdType npts;
  const vtkIdType* pts;
  for (this->Polys->InitTraversal(); this->Polys->GetNextCell(npts, pts); ++f)
  {
    const vtkIdType o = static_cast<vtkIdType>(this->NumberOfEntries);
    const double first = this->Offset->GetComponent(f, 0);
    const double n = this->Count->GetComponent(f, 0);
    if (first < 0 || n < 0 || first + n > static_cast<double>(o))
    {
      why = "a face's bone range lies outside FaceBones";
      return false;
    }
    double c[3] = { 0.0, 0.0, 0.0 };
    for (int k = 0; k < 3; ++k)
    {
      double p[3];
      points->GetPoint(pts[k], p);
      for (int j = 0; j < 3; ++j)
      {
        c[j] += p[j] / 3.0;
      }
    }
    const double a = this->Area->GetComponent(f, 0);
    // the mapper's check (TreeFaceBones) keeps Level an integer in 0 .. MaxTreeLevel
    const int lv = std::max(0, static_cast<int>(this->Level->GetComponent(f, 0)));
    this->Summary.MaxFaceArea = std::max(this->Summary.MaxFaceArea, a);
    maxLevel = std::max(maxLevel, lv);
    float* t = this->FaceRecord(static_cast<std::size_t>(f));
    const glm::vec3 centroid = this->Scaled(c);
    t[face::Centroid] = centroid.x;
    t[face::Centroid + 1] = centroid.y;
    t[face::Centroid + 2] = centroid.z;
    t[face::Area] = static_cast<float>(a * modelScale * modelScale);
    t[face::Level] = static_cast<float>(lv);
    // the input's bone range for now; PackFaceBones turns it into the table's
    t[face::EntryOffsetLow] = static_cast<float>(first);
    t[face::BoneCount] = static_cast<float>(n);
    t[face::EntryOffsetHigh] = 0.0f;
    this->Triangles.push_back({ { pts[0], pts[1], pts[2] } });
  }
  this->Summary.NumberOfLevels = maxLevel + 1;
  return true;
}

// Neighbours (edge k is opposite vertex k, matching gl_TessLevelOuter[k]) and the
// corners where the displacement map may show: as vtkTreeRefinement computes them.
void TablePacker::PackNeighboursAndCorners()
{
  namespace face = layout::face;
  const auto neighbours = FaceNeighbours(this->Triangles);
  std::vector<glm::vec2> uv;
  vtkDataArray* tcoords = this->Poly->GetPointData()->GetTCoords();
  if (tcoords && tcoords->GetNumberOfComponents() >= 2)
  {
    uv.resize(static_cast<std::size_t>(this->Poly->GetNumberOfPoints()));
    for (vtkIdType i = 0; i < this->Poly->GetNumberOfPoints(); ++i)
    {
      uv[static_cast<std::size_t>(i)] = glm::vec2(static_cast<float>(tcoords->GetComponent(i, 0)),
        static_cast<float>(tcoords->GetComponent(i, 1)));
    }
  }
  const std::vector<std::uint8_t> corners = DisplacementCorners(this->Triangles, uv, neighbours);
  for (std::size_t i = 0; i < this->Triangles.size(); ++i)
  {
    float* t = this->FaceRecord(i);
    t[face::DisplacementCorners] = static_cast<float>(corners[i]);
    for (int k = 0; k < 3; ++k)
    {
      t[face::Neighbours + k] = static_cast<float>(neighbours[i][k]);
    }
  }
}

// Runs of consecutive faces of one level (a branch's faces are consecutive), at most
// maxRunLength long, each with a sphere around its face centroids.
void TablePacker::BuildRuns(std::size_t maxRunLength)
{
  namespace face = layout::face;
  const double modelScale = this->Summary.ModelScale;
  std::vector<PatchRun>& runs = this->Summary.Runs;
  runs.clear();
  const std::size_t numFaces = this->Triangles.size();
  for (std::size_t first = 0; first < numFaces;)
  {
    const float lv = this->FaceRecord(first)[face::Level];
    std::size_t last = first + 1;
    while (
      last < numFaces && last - first < maxRunLength && this->FaceRecord(last)[face::Level] == lv)
    {
      ++last;
    }
    PatchRun run;
    run.First = first;
    run.Count = last - first;
    run.Level = static_cast<int>(lv);
    double lo[3] = { VTK_DOUBLE_MAX, VTK_DOUBLE_MAX, VTK_DOUBLE_MAX };
    double hi[3] = { -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX, -VTK_DOUBLE_MAX };
    for (std::size_t i = first; i < last; ++i)
    {
      const float* centroid = this->FaceRecord(i) + face::Centroid;
      for (int j = 0; j < 3; ++j)
      {
        // in model coordinates, for the CPU-side cull test
        lo[j] = std::min(lo[j], centroid[j] / modelScale);
        hi[j] = std::max(hi[j], centroid[j] / modelScale);
      }
    }
    for (int j = 0; j < 3; ++j)
    {
      run.Centre[j] = 0.5 * (lo[j] + hi[j]);
      run.Radius += 0.25 * (hi[j] - lo[j]) * (hi[j] - lo[j]);
    }
    run.Radius = std::sqrt(run.Radius);
    runs.push_back(run);
    first = last;
  }
}

// Face-bone entries, rewritten per face in face order (so no two faces share one):
// bone, weights at the corners, and the rest distance of each corner from the bone.
// Those distances are constant per face and bone, so the evaluation stage reads them
// instead of computing 3 closest points per bone for each of its 3 surface evaluations.
bool TablePacker::PackFaceBones(std::string& why)
{
  namespace face = layout::face;
  namespace faceBone = layout::faceBone;
  vtkPoints* points = this->Poly->GetPoints();
  std::vector<float>& entries = this->Texels.FaceBones;
  entries.clear();
  this->BoneAreaSum.assign(static_cast<std::size_t>(this->NumberOfBones), 0.0);
  this->BoneWeightSum.assign(static_cast<std::size_t>(this->NumberOfBones), 0.0);
  entries.reserve(static_cast<std::size_t>(faceBone::Floats * this->NumberOfEntries));
  for (vtkIdType f = 0; f < this->NumberOfFaces; ++f)
  {
    float* t = this->FaceRecord(static_cast<std::size_t>(f));
    const vtkIdType first = static_cast<vtkIdType>(t[face::EntryOffsetLow]);
    const vtkIdType n = static_cast<vtkIdType>(t[face::BoneCount]);
    // the offset in two exact float parts: low 24 bits and the rest
    const std::size_t entryOffset = entries.size() / faceBone::Floats;
    t[face::EntryOffsetLow] = static_cast<float>(entryOffset & 0xFFFFFF);
    t[face::EntryOffsetHigh] = static_cast<float>(entryOffset >> 24);
    glm::vec3 corner[3];
    for (int k = 0; k < 3; ++k)
    {
      double p[3];
      points->GetPoint(this->Triangles[static_cast<std::size_t>(f)][k], p);
      corner[k] = this->Scaled(p);
    }
    for (vtkIdType e = first; e < first + n; ++e)
    {
      const double bone = this->FaceBones->GetComponent(e, 0);
      if (!(bone >= 0 && bone < static_cast<double>(this->NumberOfBones)))
      {
        why = "FaceBones names a bone that is not in the bone table";
        return false;
      }
      const vtkIdType b = static_cast<vtkIdType>(bone);
      double s[3], q[3];
      this->Start->GetTuple(b, s);
      this->End->GetTuple(b, q);
      // in float, from the same floats the shaders see
      const glm::vec3 r = refine::CornerDistances(corner, this->Scaled(s), this->Scaled(q));
      const std::size_t record = entries.size();
      entries.resize(record + faceBone::Floats, 0.0f);
      float* entry = &entries[record];
      entry[faceBone::Bone] = static_cast<float>(b);
      double weight = 0.0;
      for (int k = 0; k < 3; ++k)
      {
        entry[faceBone::Weights + k] = static_cast<float>(this->FaceWeights->GetComponent(e, k));
        entry[faceBone::CornerDistances + k] = r[k];
        weight += static_cast<double>(entry[faceBone::Weights + k]);
      }
      // as vtkTreeRefinement, from the float weights (the area in double: a huge tree's
      // area overflows float before ModelScale brings it to unit size)
      this->BoneAreaSum[static_cast<std::size_t>(b)] += weight * this->Area->GetComponent(f, 0);
      this->BoneWeightSum[static_cast<std::size_t>(b)] += weight;
    }
  }
  return true;
}

void TablePacker::PackBones()
{
  namespace bone = layout::bone;
  const float scale = this->Scale;
  this->Texels.Bones.assign(static_cast<std::size_t>(bone::Floats * this->NumberOfBones), 0.0f);
  for (vtkIdType b = 0; b < this->NumberOfBones; ++b)
  {
    float* t = &this->Texels.Bones[static_cast<std::size_t>(bone::Floats * b)];
    for (int k = 0; k < 3; ++k)
    {
      t[bone::Start + k] = static_cast<float>(this->Start->GetComponent(b, k)) * scale;
      t[bone::End + k] = static_cast<float>(this->End->GetComponent(b, k)) * scale;
    }
    t[bone::StartArcLength] = static_cast<float>(this->Arc->GetComponent(b, 0)) * scale;
    t[bone::EndArcLength] = static_cast<float>(this->Arc->GetComponent(b, 1)) * scale;
    t[bone::BranchLength] = static_cast<float>(this->BranchLength->GetComponent(b, 0)) * scale;
    t[bone::BranchRootWidth] = static_cast<float>(this->RootWidth->GetComponent(b, 0)) * scale;
    t[bone::Level] = static_cast<float>(this->BoneLevel->GetComponent(b, 0));
    const std::size_t i = static_cast<std::size_t>(b);
    const double area =
      this->BoneWeightSum[i] > 0.0 ? this->BoneAreaSum[i] / this->BoneWeightSum[i] : 0.0;
    t[bone::FaceArea] =
      static_cast<float>(area * this->Summary.ModelScale * this->Summary.ModelScale);
  }
  this->Summary.NumberOfBones = static_cast<int>(this->NumberOfBones);
}
} // namespace

bool HasTreeTableArrays(vtkPolyData* poly)
{
  for (const char* name : TreeTableCellArrays)
  {
    if (!CellArray(poly, name))
    {
      return false;
    }
  }
  for (const char* name : TreeTableFieldArrays)
  {
    if (!FieldArray(poly, name))
    {
      return false;
    }
  }
  return HasStoredFaceBones(poly) ||
    (poly->GetPointData()->GetArray(arrays::BoneIds) &&
      poly->GetPointData()->GetArray(arrays::BoneWeights));
}

bool PackTreeTables(vtkPolyData* poly,
  std::size_t maxRunLength,
  TreeTableSummary& summary,
  TreeTableTexels& texels,
  std::string& why)
{
  TablePacker packer(poly, summary, texels);
  if (!packer.GatherInput(why))
  {
    return false;
  }
  packer.ChooseModelScale();
  if (!packer.PackFaces(why))
  {
    return false;
  }
  packer.PackNeighboursAndCorners();
  packer.BuildRuns(maxRunLength);
  if (summary.MaxFaceArea <= 0.0)
  {
    why = "FaceArea is zero everywhere";
    return false;
  }
  if (!packer.PackFaceBones(why))
  {
    return false;
  }
  packer.PackBones();
  return true;
}

std::vector<float> PackLevelTable(const std::vector<double>& cullDistances,
  const std::vector<double>& weights,
  double modelScale)
{
  namespace level = tables::level;
  std::vector<float> levels(level::Floats * cullDistances.size(), 0.0f);
  for (std::size_t l = 0; l < cullDistances.size(); ++l)
  {
    float* t = &levels[level::Floats * l];
    t[level::CullDistance] = static_cast<float>(cullDistances[l] * modelScale);
    t[level::Weight] = static_cast<float>(weights[l]);
  }
  return levels;
}

std::vector<float> PackPoseTable(vtkDataArray* poses, int numberOfBones, double modelScale)
{
  std::vector<float> texels;
  PackPoseTable(poses, numberOfBones, modelScale, texels); // validated by the caller
  return texels;
}

namespace
{
// Packs the rows of the bones that `bones` lists (any iterable of ids) into `texels`, which
// holds every bone's; false if a value is not finite.
template<typename Bones>
bool PackPoseRowsOf(vtkDataArray* poses,
  const Bones& bones,
  double modelScale,
  std::vector<float>& texels)
{
  namespace pose = tables::pose;
  // m holds the rows of [R | t] first (12 components, or a row-major 4 x 4); the
  // translations (column 3) go in the tables' scaled coordinates
  bool finite = true;
  auto pack = [&](vtkIdType b, auto&& component)
  {
    float* t = &texels[static_cast<std::size_t>(pose::Floats * b)];
    for (int i = 0; i < 12; ++i)
    {
      const double value = component(i);
      finite = finite && std::isfinite(value);
      t[pose::Rows + i] = static_cast<float>((i % 4 == 3) ? value * modelScale : value);
    }
  };
  // the animator's float array every frame: read directly, not through a virtual per tuple
  if (auto* floats = vtkFloatArray::FastDownCast(poses))
  {
    const int stride = floats->GetNumberOfComponents();
    const float* values = floats->GetPointer(0);
    for (const auto b : bones)
    {
      const float* m = values + stride * static_cast<vtkIdType>(b);
      pack(static_cast<vtkIdType>(b), [m](int i) { return static_cast<double>(m[i]); });
    }
    return finite;
  }
  double m[16];
  for (const auto b : bones)
  {
    poses->GetTuple(static_cast<vtkIdType>(b), m);
    pack(static_cast<vtkIdType>(b), [&m](int i) { return m[i]; });
  }
  return finite;
}

}

bool PackPoseTable(vtkDataArray* poses,
  int numberOfBones,
  double modelScale,
  std::vector<float>& texels)
{
  texels.resize(static_cast<std::size_t>(tables::pose::Floats * numberOfBones));
  return PackPoseRowsOf(poses, AllBones{ numberOfBones }, modelScale, texels);
}

bool PackPoseRows(vtkDataArray* poses,
  const std::vector<int>& bones,
  double modelScale,
  std::vector<float>& texels)
{
  return PackPoseRowsOf(poses, bones, modelScale, texels);
}

const int* PosedBonesOf(vtkDataArray* poses, vtkIdType bones, int& count)
{
  count = 0;
  vtkInformation* info = poses && poses->HasInformation() ? poses->GetInformation() : nullptr;
  if (!info || !info->Has(vtkWindAnimator::POSED_BONES()))
  {
    return nullptr;
  }
  const int n = info->Length(vtkWindAnimator::POSED_BONES());
  const int* ids = info->Get(vtkWindAnimator::POSED_BONES());
  for (int i = 0; i < n; ++i)
  {
    if (ids[i] < 0 || ids[i] >= bones || (i > 0 && ids[i] <= ids[i - 1]))
    {
      return nullptr;
    }
  }
  count = n;
  return n > 0 ? ids : nullptr;
}

bool SameBones(const std::vector<int>& kept, const int* ids, int count)
{
  return ids && kept.size() == static_cast<std::size_t>(count) &&
    std::equal(kept.begin(), kept.end(), ids);
}

std::vector<std::pair<std::size_t, std::size_t>> PoseRowRanges(const int* ids,
  int count,
  vtkIdType& bonesCovered)
{
  constexpr int gap = 16;
  constexpr std::size_t floats = tables::pose::Floats;
  std::vector<std::pair<std::size_t, std::size_t>> ranges;
  bonesCovered = 0;
  for (int i = 0; i < count;)
  {
    int j = i;
    while (j + 1 < count && ids[j + 1] - ids[j] <= gap + 1)
    {
      ++j;
    }
    const int run = ids[j] - ids[i] + 1;
    ranges.emplace_back(floats * static_cast<std::size_t>(ids[i]), floats * run);
    bonesCovered += run;
    i = j + 1;
  }
  return ranges;
}

std::string InstanceLayoutGLSLDefines()
{
  constexpr int perTexel = tables::FloatsPerTexel;
  static_assert(instance::Floats % perTexel == 0 && instance::Rows % perTexel == 0,
    "instance records and their rows are whole texels");
  return "#define TREE_INSTANCE_TEXELS " + std::to_string(instance::Floats / perTexel) +
    "\n#define TREE_INSTANCE_ROWS " + std::to_string(instance::Rows) +
    "\n#define TREE_INSTANCE_POSE_BASE " + std::to_string(instance::PoseBase) + "\n";
}

std::string LeafInstanceLayoutGLSLDefines()
{
  constexpr int perTexel = tables::FloatsPerTexel;
  static_assert(leafinstance::Floats % perTexel == 0 && leafinstance::Rows % perTexel == 0 &&
      leafinstance::Eye % perTexel == 0,
    "leaf instance records, their rows and the eye are whole texels");
  static_assert(leafinstance::Rows + 12 <= leafinstance::Eye &&
      leafinstance::Eye + 3 <= leafinstance::ToWorld &&
      leafinstance::FlutterPhase < leafinstance::Floats,
    "the leaf instance fields do not overlap and fit the record");
  auto scalar = [](const char* name, int field)
  {
    return std::string("#define TREE_LEAF_INSTANCE_") + name + "_TEXEL " +
      std::to_string(field / perTexel) + "\n#define TREE_LEAF_INSTANCE_" + name + "_COMPONENT " +
      std::to_string(field % perTexel) + "\n";
  };
  return "#define TREE_LEAF_INSTANCE_TEXELS " + std::to_string(leafinstance::Floats / perTexel) +
    "\n#define TREE_LEAF_INSTANCE_ROWS " + std::to_string(leafinstance::Rows / perTexel) +
    "\n#define TREE_LEAF_INSTANCE_EYE " + std::to_string(leafinstance::Eye / perTexel) + "\n" +
    scalar("TO_WORLD", leafinstance::ToWorld) + scalar("POSE_BASE", leafinstance::PoseBase) +
    scalar("FLUTTER_PHASE", leafinstance::FlutterPhase);
}
} // namespace treeremodel
