// SPDX-License-Identifier: BSD-3-Clause
#include "vtkLeafAttacher.h"
#include "TreeArrayNames.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include "LeafAttachment.h"

#include <cmath>
#include <string>

vtkStandardNewMacro(vtkLeafAttacher);

namespace
{
vtkDataArray* FieldArray(vtkPolyData* data, const char* name)
{
  return data ? data->GetFieldData()->GetArray(name) : nullptr;
}

/// Component 0 of every tuple of `array` as int (empty for no array).
std::vector<int> IntValues(vtkDataArray* array)
{
  std::vector<int> values;
  if (array)
  {
    values.resize(static_cast<std::size_t>(array->GetNumberOfTuples()));
    for (vtkIdType i = 0; i < array->GetNumberOfTuples(); ++i)
    {
      const double v = array->GetComponent(i, 0);
      values[static_cast<std::size_t>(i)] = std::isfinite(v) ? static_cast<int>(v) : -1;
    }
  }
  return values;
}

std::vector<glm::dvec3> Vec3Values(vtkDataArray* array)
{
  std::vector<glm::dvec3> values(static_cast<std::size_t>(array->GetNumberOfTuples()));
  for (vtkIdType i = 0; i < array->GetNumberOfTuples(); ++i)
  {
    double v[3];
    array->GetTuple(i, v);
    values[static_cast<std::size_t>(i)] = { v[0], v[1], v[2] };
  }
  return values;
}

template<typename Array>
vtkNew<Array> NamedArray(const char* name, int components, vtkIdType tuples)
{
  vtkNew<Array> array;
  array->SetName(name);
  array->SetNumberOfComponents(components);
  array->SetNumberOfTuples(tuples);
  return array;
}

/// The mesh's bone table (false if it has none) and, from the skeleton's BranchSourceId, each
/// source branch's branch.
bool ReadBoneTable(vtkPolyData* mesh, vtkPolyData* skeleton, treeremodel::LeafAttachmentInput& in)
{
  vtkDataArray* start = FieldArray(mesh, treeremodel::arrays::BoneStart);
  vtkDataArray* end = FieldArray(mesh, treeremodel::arrays::BoneEnd);
  vtkDataArray* branch = FieldArray(mesh, treeremodel::arrays::BoneBranch);
  vtkDataArray* parent = FieldArray(mesh, treeremodel::arrays::BoneParent);
  if (!start || !end || !branch || !parent || start->GetNumberOfComponents() != 3 ||
    end->GetNumberOfComponents() != 3)
  {
    return false;
  }
  in.BoneStart = Vec3Values(start);
  in.BoneEnd = Vec3Values(end);
  in.BoneBranch = IntValues(branch);
  in.BoneParent = IntValues(parent);
  in.BoneTree = IntValues(FieldArray(mesh, treeremodel::arrays::BoneTree));
  std::vector<int> sourceIds = IntValues(FieldArray(skeleton, treeremodel::arrays::BranchSourceId));
  for (std::size_t b = 0; b < sourceIds.size(); ++b)
  {
    const int source = sourceIds[b];
    if (source >= 0 && source < (1 << 30))
    {
      if (static_cast<std::size_t>(source) >= in.SourceBranchToBranch.size())
      {
        in.SourceBranchToBranch.resize(static_cast<std::size_t>(source) + 1, -1);
      }
      in.SourceBranchToBranch[static_cast<std::size_t>(source)] = static_cast<int>(b);
    }
  }
  return true;
}

/// The leaf polygons, their LeafId and (-1 where absent) their source BranchId.
void ReadLeafFaces(vtkPolyData* leaves,
  vtkDataArray* leafId,
  vtkDataArray* sourceBranch,
  treeremodel::LeafAttachmentInput& in)
{
  const vtkIdType numCells = leaves->GetNumberOfCells();
  in.Points = Vec3Values(leaves->GetPoints()->GetData());
  in.FaceLeaf = IntValues(leafId);
  in.FaceSourceBranch = sourceBranch ? IntValues(sourceBranch)
                                     : std::vector<int>(static_cast<std::size_t>(numCells), -1);
  in.FaceOffsets.reserve(static_cast<std::size_t>(numCells) + 1);
  in.FaceOffsets.push_back(0);
  vtkCellArray* polys = leaves->GetPolys();
  for (vtkIdType c = 0; c < numCells; ++c)
  {
    vtkIdType npts = 0;
    const vtkIdType* pts = nullptr;
    polys->GetCellAtId(c, npts, pts);
    for (vtkIdType k = 0; k < npts; ++k)
    {
      in.FaceConnectivity.push_back(pts[k]);
    }
    in.FaceOffsets.push_back(static_cast<std::int64_t>(in.FaceConnectivity.size()));
  }
}

/// Point data: the bone influences, texture coordinates and each point's leaf normal (the
/// last of its faces in cell order).
void AddLeafPointArrays(vtkPolyData* output,
  vtkIdType numPoints,
  const treeremodel::LeafAttachmentInput& in,
  const treeremodel::LeafAttachmentResult& r)
{
  auto boneIds = NamedArray<vtkIntArray>(treeremodel::arrays::BoneIds, 4, numPoints);
  auto boneWeights = NamedArray<vtkFloatArray>(treeremodel::arrays::BoneWeights, 4, numPoints);
  auto normals = NamedArray<vtkFloatArray>(treeremodel::arrays::Normals, 3, numPoints);
  std::copy(r.PointBoneIds.begin(), r.PointBoneIds.end(), boneIds->GetPointer(0));
  std::copy(r.PointBoneWeights.begin(), r.PointBoneWeights.end(), boneWeights->GetPointer(0));
  normals->Fill(0.0);
  output->GetPointData()->AddArray(boneIds);
  output->GetPointData()->AddArray(boneWeights);
  auto tcoords = NamedArray<vtkFloatArray>(treeremodel::arrays::TextureCoordinates, 2, numPoints);
  std::copy(r.PointTCoords.begin(), r.PointTCoords.end(), tcoords->GetPointer(0));
  output->GetPointData()->SetTCoords(tcoords);
  const std::size_t numCells = in.FaceLeaf.size();
  for (std::size_t c = 0; c < numCells; ++c)
  {
    const auto& leaf = r.Leaves[static_cast<std::size_t>(in.FaceLeaf[c])];
    for (std::int64_t k = in.FaceOffsets[c]; k < in.FaceOffsets[c + 1]; ++k)
    {
      const auto p = static_cast<vtkIdType>(in.FaceConnectivity[static_cast<std::size_t>(k)]);
      normals->SetTuple3(p, leaf.Normal.x, leaf.Normal.y, leaf.Normal.z);
    }
  }
  output->GetPointData()->SetNormals(normals);
}

/// Cell data: LeafId and each face's leaf: its branch, source branch, bone, tree, attachment
/// point, size and frame.
void AddLeafCellArrays(vtkPolyData* output,
  vtkDataArray* leafId,
  const treeremodel::LeafAttachmentInput& in,
  const treeremodel::LeafAttachmentResult& r)
{
  const auto numCells = static_cast<vtkIdType>(in.FaceLeaf.size());
  output->GetCellData()->AddArray(leafId);
  auto cellBranch = NamedArray<vtkIntArray>(treeremodel::arrays::BranchId, 1, numCells);
  auto cellSource = NamedArray<vtkIntArray>(treeremodel::arrays::SourceBranchId, 1, numCells);
  auto cellBone = NamedArray<vtkIntArray>(treeremodel::arrays::LeafBone, 1, numCells);
  auto cellTree = NamedArray<vtkIntArray>(treeremodel::arrays::TreeId, 1, numCells);
  auto cellAttach = NamedArray<vtkDoubleArray>(treeremodel::arrays::LeafAttachPoint, 3, numCells);
  auto cellSize = NamedArray<vtkDoubleArray>(treeremodel::arrays::LeafSize, 1, numCells);
  auto cellNormal = NamedArray<vtkDoubleArray>(treeremodel::arrays::LeafNormal, 3, numCells);
  auto cellAcross = NamedArray<vtkDoubleArray>(treeremodel::arrays::LeafAcross, 3, numCells);
  for (vtkIdType c = 0; c < numCells; ++c)
  {
    const auto& leaf = r.Leaves[static_cast<std::size_t>(in.FaceLeaf[static_cast<std::size_t>(c)])];
    cellBranch->SetValue(c, leaf.Branch);
    cellSource->SetValue(c, in.FaceSourceBranch[static_cast<std::size_t>(c)]);
    cellBone->SetValue(c, leaf.Bone);
    cellTree->SetValue(c, leaf.Tree);
    cellAttach->SetTuple3(c, leaf.AttachPoint.x, leaf.AttachPoint.y, leaf.AttachPoint.z);
    cellSize->SetValue(c, leaf.Size);
    cellNormal->SetTuple3(c, leaf.Normal.x, leaf.Normal.y, leaf.Normal.z);
    cellAcross->SetTuple3(c, leaf.Across.x, leaf.Across.y, leaf.Across.z);
  }
  for (vtkAbstractArray* array : { static_cast<vtkAbstractArray*>(cellBranch.Get()),
         static_cast<vtkAbstractArray*>(cellSource.Get()),
         static_cast<vtkAbstractArray*>(cellBone.Get()),
         static_cast<vtkAbstractArray*>(cellTree.Get()),
         static_cast<vtkAbstractArray*>(cellAttach.Get()),
         static_cast<vtkAbstractArray*>(cellSize.Get()),
         static_cast<vtkAbstractArray*>(cellNormal.Get()),
         static_cast<vtkAbstractArray*>(cellAcross.Get()) })
  {
    output->GetCellData()->AddArray(array);
  }
}

/// The bone and branch tables, so the wind poses the leaves as it poses the bark.
void CopyTreeTables(vtkPolyData* mesh, vtkPolyData* output)
{
  vtkFieldData* meshFd = mesh->GetFieldData();
  for (int a = 0; a < meshFd->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* array = meshFd->GetAbstractArray(a);
    const std::string name = array && array->GetName() ? array->GetName() : "";
    if (name.rfind("Bone", 0) == 0 || name.rfind("Branch", 0) == 0 ||
      name == treeremodel::arrays::LevelNames)
    {
      output->GetFieldData()->AddArray(array);
    }
  }
}
} // namespace

//------------------------------------------------------------------------------
vtkLeafAttacher::vtkLeafAttacher()
{
  this->SetNumberOfInputPorts(3);
}

//------------------------------------------------------------------------------
int vtkLeafAttacher::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  if (port == 2)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1);
  }
  return 1;
}

//------------------------------------------------------------------------------
int vtkLeafAttacher::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* leaves = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* mesh = vtkPolyData::GetData(inputVector[1], 0);
  vtkPolyData* skeleton = vtkPolyData::GetData(inputVector[2], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  this->NumberOfUnknownBranchLeaves = 0;
  this->NumberOfLeaves = 0;
  if (!leaves || !mesh)
  {
    vtkErrorMacro(<< "Needs the leaves (port 0) and the skinned mesh (port 1).");
    return 0;
  }
  if (leaves->GetNumberOfCells() == 0)
  {
    return 1;
  }

  treeremodel::LeafAttachmentInput in;
  if (!ReadBoneTable(mesh, skeleton, in))
  {
    vtkErrorMacro(<< "The tree has no bone table (field BoneStart, BoneEnd, BoneBranch, "
                     "BoneParent: vtkSkinWeighter's output): the leaves cannot be attached.");
    return 0;
  }
  vtkDataArray* leafId = leaves->GetCellData()->GetArray(treeremodel::arrays::LeafId);
  vtkDataArray* sourceBranch = leaves->GetCellData()->GetArray(treeremodel::arrays::BranchId);
  const vtkIdType numCells = leaves->GetNumberOfCells();
  if (!leafId || leafId->GetNumberOfTuples() != numCells || !leaves->GetPoints() ||
    leaves->GetPolys()->GetNumberOfCells() != numCells)
  {
    vtkErrorMacro(<< "The leaves must be polygons with cell LeafId (vtkXfrogReader's port 1).");
    return 0;
  }
  ReadLeafFaces(leaves, leafId, sourceBranch, in);

  const treeremodel::LeafAttachmentResult r = treeremodel::AttachLeaves(in);
  if (!r.Ok)
  {
    vtkErrorMacro(<< "Cannot attach the leaves: " << r.Error << ".");
    return 0;
  }
  for (const std::string& warning : r.Warnings)
  {
    vtkWarningMacro(<< warning << (skeleton ? "." : " (no skeleton given to map branch ids)."));
  }
  this->NumberOfUnknownBranchLeaves = r.UnknownBranchLeaves;
  for (const auto& leaf : r.Leaves)
  {
    this->NumberOfLeaves += leaf.Bone >= 0 ? 1 : 0;
  }

  output->SetPoints(leaves->GetPoints());
  output->SetPolys(leaves->GetPolys());
  AddLeafPointArrays(output, leaves->GetNumberOfPoints(), in, r);
  AddLeafCellArrays(output, leafId, in, r);
  CopyTreeTables(mesh, output);
  return 1;
}

//------------------------------------------------------------------------------
void vtkLeafAttacher::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "NumberOfLeaves: " << this->NumberOfLeaves << "\n";
  os << indent << "NumberOfUnknownBranchLeaves: " << this->NumberOfUnknownBranchLeaves << "\n";
}
