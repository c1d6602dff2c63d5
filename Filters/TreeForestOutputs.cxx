// SPDX-License-Identifier: BSD-3-Clause
#include "TreeForestOutputs.h"

#include "vtkDataObject.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"

namespace treeremodel
{
int MatchOutputsToInput(vtkInformationVector** inputVector, vtkInformationVector* outputVector)
{
  const bool forest =
    vtkPartitionedDataSetCollection::SafeDownCast(vtkDataObject::GetData(inputVector[0], 0));
  for (int port = 0; port < outputVector->GetNumberOfInformationObjects(); ++port)
  {
    vtkInformation* info = outputVector->GetInformationObject(port);
    vtkDataObject* output = info->Get(vtkDataObject::DATA_OBJECT());
    const bool fits = forest ? vtkPartitionedDataSetCollection::SafeDownCast(output) != nullptr
                             : vtkPolyData::SafeDownCast(output) != nullptr;
    if (!fits)
    {
      vtkSmartPointer<vtkDataObject> created;
      if (forest)
      {
        created = vtkSmartPointer<vtkPartitionedDataSetCollection>::New();
      }
      else
      {
        created = vtkSmartPointer<vtkPolyData>::New();
      }
      info->Set(vtkDataObject::DATA_OBJECT(), created);
    }
  }
  return 1;
}
} // namespace treeremodel
