// SPDX-License-Identifier: BSD-3-Clause
#include "vtkBranchWrapper.h"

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
#include "vtkStringArray.h"
#include "vtkTypeInt32Array.h"

#include "BranchWrapper.h"
#include "SkeletonArrays.h"

#include <algorithm>

vtkStandardNewMacro(vtkBranchWrapper);

namespace
{
constexpr int MaxInfluences = 8; // per vertex in the output arrays
}

//------------------------------------------------------------------------------
int vtkBranchWrapper::RequestData(
  vtkInformation*, vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  this->Warnings.clear();
  this->TrianglesPerBone = 0.0;
  if (!input || input->GetNumberOfCells() == 0)
  {
    vtkWarningMacro(<< "Empty skeleton: nothing to wrap.");
    return 1;
  }

  treeremodel::Skeleton skeleton;
  std::string error;
  if (!treeremodel::SkeletonFromPolyData(input, skeleton, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  this->UpdateProgress(0.1);

  treeremodel::BranchWrapperOptions options;
  options.Widths = this->WidthModel == FILE_WIDTHS ? treeremodel::WidthModel::FileWidths
                                                   : treeremodel::WidthModel::Expression1;
  options.MinimumWidthFraction = this->MinimumWidthFraction;
  treeremodel::WrappedMesh mesh;
  if (!treeremodel::WrapSkeleton(skeleton, options, mesh, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  this->Warnings = mesh.Warnings;
  for (const auto& warning : this->Warnings)
  {
    vtkWarningMacro(<< warning);
  }
  this->UpdateProgress(0.7);
  if (this->GetAbortExecute())
  {
    return 1;
  }

  const auto np = static_cast<vtkIdType>(mesh.Points.size());
  const auto nt = static_cast<vtkIdType>(mesh.Triangles.size());
  vtkNew<vtkPoints> points;
  points->SetDataTypeToFloat();
  points->SetNumberOfPoints(np);
  for (vtkIdType i = 0; i < np; ++i)
  {
    const auto& p = mesh.Points[static_cast<std::size_t>(i)];
    points->SetPoint(i, p.x, p.y, p.z);
  }
  vtkNew<vtkTypeInt32Array> offsets;
  offsets->SetNumberOfValues(nt + 1);
  vtkNew<vtkTypeInt32Array> connectivity;
  connectivity->SetNumberOfValues(3 * nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    offsets->SetValue(t, static_cast<int>(3 * t));
    for (int k = 0; k < 3; ++k)
    {
      connectivity->SetValue(3 * t + k, mesh.Triangles[static_cast<std::size_t>(t)][k]);
    }
  }
  offsets->SetValue(nt, static_cast<int>(3 * nt));
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  output->SetPoints(points);
  output->SetPolys(polys);

  // Cell data.
  vtkNew<vtkIntArray> cellBranch;
  cellBranch->SetName("BranchId");
  cellBranch->SetNumberOfValues(nt);
  vtkNew<vtkIntArray> cellLevel;
  cellLevel->SetName("Level");
  cellLevel->SetNumberOfValues(nt);
  vtkNew<vtkDoubleArray> area;
  area->SetName("FaceArea");
  area->SetNumberOfValues(nt);
  for (vtkIdType t = 0; t < nt; ++t)
  {
    cellBranch->SetValue(t, mesh.TriangleBranch[static_cast<std::size_t>(t)]);
    cellLevel->SetValue(t, mesh.TriangleLevel[static_cast<std::size_t>(t)]);
    area->SetValue(t, mesh.TriangleArea[static_cast<std::size_t>(t)]);
  }
  output->GetCellData()->AddArray(cellBranch);
  output->GetCellData()->AddArray(cellLevel);
  output->GetCellData()->AddArray(area);
  output->GetCellData()->SetActiveScalars("Level");

  // Point data.
  vtkNew<vtkFloatArray> tcoords;
  tcoords->SetName("TextureCoordinates");
  tcoords->SetNumberOfComponents(2);
  tcoords->SetNumberOfTuples(np);
  vtkNew<vtkIntArray> pointBranch;
  pointBranch->SetName("BranchId");
  pointBranch->SetNumberOfValues(np);
  vtkNew<vtkIntArray> pointJoint;
  pointJoint->SetName("JointId");
  pointJoint->SetNumberOfValues(np);
  vtkNew<vtkIntArray> influenceBones;
  influenceBones->SetName("InfluenceBones");
  influenceBones->SetNumberOfComponents(MaxInfluences);
  influenceBones->SetNumberOfTuples(np);
  vtkNew<vtkDoubleArray> influenceWeights;
  influenceWeights->SetName("InfluenceWeights");
  influenceWeights->SetNumberOfComponents(MaxInfluences);
  influenceWeights->SetNumberOfTuples(np);
  std::size_t overfull = 0;
  for (vtkIdType i = 0; i < np; ++i)
  {
    const auto k = static_cast<std::size_t>(i);
    tcoords->SetTuple2(i, mesh.TextureCoords[k].x, mesh.TextureCoords[k].y);
    pointBranch->SetValue(i, mesh.PointBranch[k]);
    pointJoint->SetValue(i, mesh.PointJoint[k]);
    auto influences = mesh.PointInfluences[k];
    if (influences.size() > MaxInfluences)
    {
      // Keep the strongest; vtkSkinWeighter keeps four of these anyway.
      std::sort(influences.begin(), influences.end(),
        [](const auto& a, const auto& b) { return a.Weight > b.Weight; });
      influences.resize(MaxInfluences);
      ++overfull;
    }
    for (int c = 0; c < MaxInfluences; ++c)
    {
      const bool used = c < static_cast<int>(influences.size());
      influenceBones->SetTypedComponent(i, c, used ? influences[c].Bone : -1);
      influenceWeights->SetTypedComponent(i, c, used ? influences[c].Weight : 0.0);
    }
  }
  if (overfull)
  {
    vtkWarningMacro(<< overfull << " vertices had more than " << MaxInfluences
                    << " construction influences; the strongest were kept.");
  }
  vtkPointData* pd = output->GetPointData();
  pd->SetTCoords(tcoords);
  pd->AddArray(pointBranch);
  pd->AddArray(pointJoint);
  pd->AddArray(influenceBones);
  pd->AddArray(influenceWeights);

  // Field data: the bone table (for the mapper) and the branch table.
  vtkFieldData* fd = output->GetFieldData();
  treeremodel::AddBoneTable(skeleton, fd, &mesh.BranchRootWidth);
  for (const char* name : { "BranchName", "BranchLevel", "BranchParent", "LevelNames" })
  {
    if (vtkAbstractArray* array = input->GetFieldData()->GetAbstractArray(name))
    {
      fd->AddArray(array);
    }
  }
  vtkNew<vtkIntArray> baseRing;
  baseRing->SetName("BaseRing");
  for (const auto id : mesh.BaseRing)
  {
    baseRing->InsertNextValue(id);
  }
  fd->AddArray(baseRing);

  this->TrianglesPerBone =
    skeleton.Bones.empty() ? 0.0 : static_cast<double>(nt) / static_cast<double>(skeleton.Bones.size());
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkBranchWrapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "WidthModel: " << (this->WidthModel == FILE_WIDTHS ? "FileWidths" : "Expression1")
     << "\n";
  os << indent << "MinimumWidthFraction: " << this->MinimumWidthFraction << "\n";
  os << indent << "TrianglesPerBone: " << this->TrianglesPerBone << "\n";
}
