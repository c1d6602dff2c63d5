// SPDX-License-Identifier: BSD-3-Clause
#include "vtkBranchWrapper.h"

#include "TreeArrayNames.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTypeInt32Array.h"

#include "BranchWrapper.h"
#include "LargeAllocation.h"
#include "SkeletonArrays.h"
#include "TreeWorkControl.h"

#include <algorithm>
#include <cstring>

vtkStandardNewMacro(vtkBranchWrapper);

namespace
{
// per vertex in the output arrays: what vtkSkinWeighter keeps
constexpr int MaxInfluences = treeremodel::MaxPointInfluences;

/// A named VTK array of `tuples` x `components` that takes over `from`'s buffer (both hold the
/// values in the same layout): no copy, no fresh pages, and `from` is left empty.
template<typename ArrayT, typename T>
vtkSmartPointer<ArrayT> NamedAdopted(const char* name,
  int components,
  vtkIdType tuples,
  treeremodel::LargeVector<T>& from)
{
  using Value = typename ArrayT::ValueType;
  static_assert(sizeof(T) % sizeof(Value) == 0, "layouts match");
  auto array = vtkSmartPointer<ArrayT>::New();
  array->SetName(name);
  array->SetNumberOfComponents(components);
  const vtkIdType values = tuples * components;
  if (values > 0 && static_cast<std::size_t>(values) * sizeof(Value) == from.size() * sizeof(T))
  {
    // LargeVector allocates with malloc: VTK frees it with free().
    array->SetArray(
      reinterpret_cast<Value*>(from.release()), values, 0, ArrayT::VTK_DATA_ARRAY_FREE);
  }
  else
  {
    array->SetNumberOfTuples(tuples);
    if (!from.empty())
    {
      std::memcpy(array->GetPointer(0),
        from.data(),
        std::min(from.size() * sizeof(T), static_cast<std::size_t>(values) * sizeof(Value)));
    }
    from = treeremodel::LargeVector<T>();
  }
  return array;
}

/// A skeleton whose field data `MeasuredWidths` is 1 (vtkQSMReader's) holds measured diameters.
bool HasMeasuredWidths(vtkPolyData* skeleton)
{
  vtkDataArray* measured = skeleton->GetFieldData()->GetArray(treeremodel::arrays::MeasuredWidths);
  return measured && measured->GetNumberOfTuples() > 0 && measured->GetComponent(0, 0) != 0.0;
}

/// AUTOMATIC means the file's widths where they were measured.
bool UsesFileWidths(int model, vtkPolyData* skeleton)
{
  return model == vtkBranchWrapper::AUTOMATIC ? HasMeasuredWidths(skeleton)
                                              : model == vtkBranchWrapper::FILE_WIDTHS;
}

/// `TreeId` of each point or triangle, from the branch that made it.
vtkSmartPointer<vtkIntArray> TreeIds(const treeremodel::LargeVector<std::int32_t>& branches,
  const treeremodel::Skeleton& skeleton)
{
  auto ids = vtkSmartPointer<vtkIntArray>::New();
  ids->SetName(treeremodel::arrays::TreeId);
  ids->SetNumberOfValues(static_cast<vtkIdType>(branches.size()));
  int* out = ids->GetPointer(0);
  for (std::size_t i = 0; i < branches.size(); ++i)
  {
    out[i] = skeleton.Branches[static_cast<std::size_t>(branches[i])].Tree;
  }
  return ids;
}

/// The mesh's points, triangles and per-point / per-triangle arrays into `output`. The core's
/// arrays already have the VTK layouts: the VTK arrays take their buffers over, and `mesh` is
/// left without them (only the points, double there and float here, are converted, and
/// their double copy is freed at once).
void MoveMesh(treeremodel::WrappedMesh& mesh,
  const treeremodel::Skeleton& skeleton,
  vtkPolyData* output)
{
  // Raw-pointer fills: these arrays hold millions of values on large trees.
  const auto np = static_cast<vtkIdType>(mesh.Points.size());
  const auto nt = static_cast<vtkIdType>(mesh.Triangles.size());
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  coords->SetNumberOfTuples(np);
  float* xyz = coords->GetPointer(0);
  for (std::size_t i = 0; i < mesh.Points.size(); ++i)
  {
    xyz[3 * i] = static_cast<float>(mesh.Points[i].x);
    xyz[3 * i + 1] = static_cast<float>(mesh.Points[i].y);
    xyz[3 * i + 2] = static_cast<float>(mesh.Points[i].z);
  }
  std::vector<glm::dvec3>().swap(mesh.Points);
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  vtkNew<vtkTypeInt32Array> offsets;
  offsets->SetNumberOfValues(nt + 1);
  std::int32_t* off = offsets->GetPointer(0);
  for (vtkIdType t = 0; t <= nt; ++t)
  {
    off[t] = static_cast<std::int32_t>(3 * t);
  }
  auto connectivity = NamedAdopted<vtkTypeInt32Array>(nullptr, 1, 3 * nt, mesh.Triangles);
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  output->SetPoints(points);
  output->SetPolys(polys);

  // Cell data.
  vtkCellData* cd = output->GetCellData();
  auto triangleTrees = TreeIds(mesh.TriangleBranch, skeleton); // before BranchId moves
  cd->AddArray(
    NamedAdopted<vtkIntArray>(treeremodel::arrays::BranchId, 1, nt, mesh.TriangleBranch));
  cd->AddArray(NamedAdopted<vtkIntArray>(treeremodel::arrays::Level, 1, nt, mesh.TriangleLevel));
  cd->AddArray(
    NamedAdopted<vtkDoubleArray>(treeremodel::arrays::FaceArea, 1, nt, mesh.TriangleArea));
  cd->AddArray(triangleTrees);
  cd->SetActiveScalars(treeremodel::arrays::Level);

  // Point data.
  vtkPointData* pd = output->GetPointData();
  pd->SetTCoords(NamedAdopted<vtkFloatArray>(
    treeremodel::arrays::TextureCoordinates, 2, np, mesh.TextureCoords));
  auto pointTrees = TreeIds(mesh.PointBranch, skeleton);
  pd->AddArray(NamedAdopted<vtkIntArray>(treeremodel::arrays::BranchId, 1, np, mesh.PointBranch));
  pd->AddArray(NamedAdopted<vtkIntArray>(treeremodel::arrays::JointId, 1, np, mesh.PointJoint));
  pd->AddArray(pointTrees);
  pd->AddArray(NamedAdopted<vtkIntArray>(
    treeremodel::arrays::InfluenceBones, MaxInfluences, np, mesh.PointInfluenceBones));
  pd->AddArray(NamedAdopted<vtkFloatArray>(
    treeremodel::arrays::InfluenceWeights, MaxInfluences, np, mesh.PointInfluenceWeights));
}
}

//------------------------------------------------------------------------------
int vtkBranchWrapper::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  this->Warnings.clear();
  this->TrianglesPerBone = 0.0;
  this->NumberOfDisplacedBranches = 0;
  if (!input || input->GetNumberOfCells() == 0)
  {
    vtkWarningMacro(<< "Empty skeleton: nothing to wrap.");
    return 1;
  }
  const int ok = this->Wrap(input, output);
  // The wrapper's own skeleton and its per-branch work just freed (about 300 bytes a joint)
  // stay resident otherwise, beside the weights and the writer that come next.
  treeremodel::ReleaseFreedHeap(300 * static_cast<std::size_t>(input->GetNumberOfPoints()));
  return ok;
}

//------------------------------------------------------------------------------
int vtkBranchWrapper::Wrap(vtkPolyData* input, vtkPolyData* output)
{
  treeremodel::Skeleton skeleton;
  std::string error;
  if (!treeremodel::SkeletonFromPolyData(input, skeleton, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  this->UpdateProgress(0.1);

  treeremodel::BranchWrapperOptions options;
  options.Widths = UsesFileWidths(this->WidthModel, input) ? treeremodel::WidthModel::FileWidths
                                                           : treeremodel::WidthModel::Expression1;
  options.MinimumWidthFraction = this->MinimumWidthFraction;
  options.RoundSections = HasMeasuredWidths(input);
  treeremodel::WorkControl control = treeremodel::AlgorithmWorkControl(this, 0.1, 0.7);
  options.Control = &control;
  treeremodel::WrappedMesh mesh;
  // The bone table below is read from the input, so the wrapper may free the core skeleton's
  // bones before its peak.
  if (!treeremodel::WrapSkeletonFreeingBones(skeleton, options, mesh, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  // After the checker is gone (its halfedge mesh is freed): the VTK arrays take the mesh's
  // buffers, so the mesh is never held twice.
  const auto numberOfTriangles = static_cast<double>(mesh.Triangles.size());
  MoveMesh(mesh, skeleton, output);
  // These findings (narrowed children on crowded limbs, displaced children) are
  // normal on dense trees: report them as debug output and through GetWarnings()
  // rather than as warnings that pop up for every tree in ParaView.
  this->Warnings = mesh.Warnings;
  for (const auto& warning : this->Warnings)
  {
    vtkDebugMacro(<< warning);
  }
  if (treeremodel::ReportAborted(this, "wrapper", output))
  {
    return 0;
  }

  if (mesh.OverfullVertices)
  {
    // knuckle vertices shared by several openings: as vtkSkinWeighter would keep them
    this->Warnings.push_back(std::to_string(mesh.OverfullVertices) +
      " vertices were offered more than " + std::to_string(MaxInfluences) +
      " bones; the strongest were kept");
    vtkDebugMacro(<< this->Warnings.back());
  }
  this->NumberOfDisplacedBranches = static_cast<vtkIdType>(mesh.DisplacedBranches);

  // Field data: the bone table (for the mapper) and the branch table.
  vtkFieldData* fd = output->GetFieldData();
  if (!treeremodel::AddBoneTable(input, skeleton, fd, &mesh.BranchRootWidth, error))
  {
    vtkErrorMacro(<< error);
    output->Initialize();
    return 0;
  }
  for (const char* name : { treeremodel::arrays::BranchName,
         treeremodel::arrays::BranchLevel,
         treeremodel::arrays::BranchParent,
         treeremodel::arrays::BranchTreeId,
         treeremodel::arrays::LevelNames })
  {
    if (vtkAbstractArray* array = input->GetFieldData()->GetAbstractArray(name))
    {
      fd->AddArray(array);
    }
  }
  vtkNew<vtkIntArray> baseRing;
  baseRing->SetName(treeremodel::arrays::BaseRing);
  for (const auto id : mesh.BaseRing)
  {
    baseRing->InsertNextValue(id);
  }
  fd->AddArray(baseRing);

  const vtkIdType numberOfBones = input->GetNumberOfCells();
  this->TrianglesPerBone =
    numberOfBones == 0 ? 0.0 : numberOfTriangles / static_cast<double>(numberOfBones);
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkBranchWrapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  const char* models[] = { "Expression1", "FileWidths", "Automatic" };
  os << indent << "WidthModel: " << models[this->WidthModel] << "\n";
  os << indent << "MinimumWidthFraction: " << this->MinimumWidthFraction << "\n";
  os << indent << "TrianglesPerBone: " << this->TrianglesPerBone << "\n";
}
