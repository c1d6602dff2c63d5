// SPDX-License-Identifier: BSD-3-Clause
#include "TreePolyDataState.h"

#include "vtkAbstractArray.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"

#include "TreeArrayNames.h"

#include <cstring>

namespace treeremodel
{
void AppendObjectState(std::vector<std::uintptr_t>& state, vtkObject* o)
{
  state.push_back(reinterpret_cast<std::uintptr_t>(o));
  state.push_back(o ? static_cast<std::uintptr_t>(o->GetMTime()) : 0);
}

void AppendPointsAndCellsState(std::vector<std::uintptr_t>& state, vtkPolyData* poly)
{
  AppendObjectState(state, poly->GetPoints());
  for (vtkCellArray* cells :
    { poly->GetVerts(), poly->GetLines(), poly->GetPolys(), poly->GetStrips() })
  {
    AppendObjectState(state, cells);
    AppendObjectState(state, cells ? cells->GetOffsetsArray() : nullptr);
    AppendObjectState(state, cells ? cells->GetConnectivityArray() : nullptr);
  }
}

void AppendPolyDataState(std::vector<std::uintptr_t>& state,
  vtkPolyData* poly,
  StateArrayFilter skipArray)
{
  auto see = [&state](vtkObject* o) { AppendObjectState(state, o); };
  AppendPointsAndCellsState(state, poly);
  vtkPointData* pd = poly->GetPointData();
  see(pd ? pd->GetTCoords() : nullptr);
  see(pd ? pd->GetNormals() : nullptr);
  for (vtkFieldData* data : { static_cast<vtkFieldData*>(pd),
         static_cast<vtkFieldData*>(poly->GetCellData()),
         poly->GetFieldData() })
  {
    // how many are seen, so that an array moved to other attributes changes the state
    const std::size_t counted = state.size();
    state.push_back(0);
    for (int i = 0; data && i < data->GetNumberOfArrays(); ++i)
    {
      vtkAbstractArray* array = data->GetAbstractArray(i);
      if (!skipArray || !skipArray(array->GetName()))
      {
        see(array);
        ++state[counted];
      }
    }
  }
}

bool IsBonePoseArray(const char* name)
{
  return name && std::strcmp(name, arrays::BonePose) == 0;
}
}
