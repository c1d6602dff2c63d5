// SPDX-License-Identifier: BSD-3-Clause
#include "vtkLeafFlutter.h"
#include "TreeArrayNames.h"
#include "TreeDataValidation.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"

#include "LeafAttachment.h"

#include <glm/geometric.hpp>

#include <cmath>

#include <vector>

vtkStandardNewMacro(vtkLeafFlutter);

//------------------------------------------------------------------------------
int vtkLeafFlutter::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkInformation* outInfo = outputVector->GetInformationObject(0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  if (!input)
  {
    return 0;
  }
  const double time = outInfo->Has(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP())
    ? outInfo->Get(vtkStreamingDemandDrivenPipeline::UPDATE_TIME_STEP())
    : this->Time;
  if (input->GetNumberOfCells() == 0)
  {
    output->ShallowCopy(input);
    return 1;
  }
  vtkDataArray* leafId = input->GetCellData()->GetArray(treeremodel::arrays::LeafId);
  vtkDataArray* attach = input->GetCellData()->GetArray(treeremodel::arrays::LeafAttachPoint);
  vtkDataArray* across = input->GetCellData()->GetArray(treeremodel::arrays::LeafAcross);
  const vtkIdType numCells = input->GetNumberOfCells();
  if (!leafId || !attach || !across || attach->GetNumberOfComponents() != 3 ||
    across->GetNumberOfComponents() != 3 || leafId->GetNumberOfTuples() != numCells ||
    attach->GetNumberOfTuples() != numCells || across->GetNumberOfTuples() != numCells ||
    !input->GetPoints() || input->GetPolys()->GetNumberOfCells() != numCells)
  {
    vtkErrorMacro(<< "The leaves need polygons with cell LeafId, LeafAttachPoint and "
                     "LeafAcross (vtkLeafAttacher's output).");
    return 0;
  }
  // A saved leaf set is hostile input: the cells are walked and LeafId becomes an int.
  std::string invalid;
  if (!treeremodel::ValidateRemodelledTree(
        input, treeremodel::TreeCells | treeremodel::TreeLeaves, invalid))
  {
    vtkErrorMacro(<< "Invalid leaves: " << invalid << ".");
    return 0;
  }
  treeremodel::LeafFlutterOptions options;
  options.Amplitude = this->Amplitude;
  options.Frequency = this->Frequency;
  options.Seed = this->Seed;

  vtkPoints* rest = input->GetPoints();
  vtkDataArray* restNormals = input->GetPointData()->GetNormals();
  vtkNew<vtkPoints> points;
  points->DeepCopy(rest);
  vtkSmartPointer<vtkDataArray> normals;
  if (restNormals && restNormals->GetNumberOfComponents() == 3 &&
    restNormals->GetNumberOfTuples() == rest->GetNumberOfPoints())
  {
    normals = vtk::TakeSmartPointer(restNormals->NewInstance());
    normals->DeepCopy(restNormals);
  }
  std::vector<char> done(static_cast<std::size_t>(rest->GetNumberOfPoints()), 0);
  vtkCellArray* polys = input->GetPolys();
  for (vtkIdType c = 0; c < numCells; ++c)
  {
    double a[3], k[3], x[3];
    attach->GetTuple(c, a);
    across->GetTuple(c, k);
    const int leaf = static_cast<int>(leafId->GetComponent(c, 0)); // TreeLeaves: an int
    const glm::dvec3 pivot(a[0], a[1], a[2]), axis(k[0], k[1], k[2]);
    const double length = glm::length(axis);
    const glm::dvec3 unit = length > 0.0 && std::isfinite(length) ? axis / length : glm::dvec3(0.0);
    vtkIdType n = 0;
    const vtkIdType* pts = nullptr;
    polys->GetCellAtId(c, n, pts);
    for (vtkIdType i = 0; i < n; ++i)
    {
      const vtkIdType p = pts[i];
      if (p < 0 || p >= rest->GetNumberOfPoints() || done[static_cast<std::size_t>(p)])
      {
        continue;
      }
      done[static_cast<std::size_t>(p)] = 1;
      rest->GetPoint(p, x);
      const glm::dvec3 moved = treeremodel::FlutterPoint(
        { x[0], x[1], x[2] }, leaf, pivot, unit, time, this->WindStrength, options);
      points->SetPoint(p, moved.x, moved.y, moved.z);
      if (normals)
      {
        normals->GetTuple(p, x);
        const glm::dvec3 turned = treeremodel::FlutterDirection(
          { x[0], x[1], x[2] }, leaf, unit, time, this->WindStrength, options);
        normals->SetTuple3(p, turned.x, turned.y, turned.z);
      }
    }
  }
  output->ShallowCopy(input);
  output->SetPoints(points);
  if (normals)
  {
    output->GetPointData()->SetNormals(normals);
  }
  output->GetInformation()->Set(vtkDataObject::DATA_TIME_STEP(), time);
  return 1;
}

//------------------------------------------------------------------------------
void vtkLeafFlutter::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "WindStrength: " << this->WindStrength << "\n";
  os << indent << "Amplitude: " << this->Amplitude << "\n";
  os << indent << "Frequency: " << this->Frequency << "\n";
  os << indent << "Seed: " << this->Seed << "\n";
  os << indent << "Time: " << this->Time << "\n";
}
