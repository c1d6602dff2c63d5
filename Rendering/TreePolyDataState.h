// SPDX-License-Identifier: BSD-3-Clause
// What a mapper's cached work on a polydata depends on, as a comparable signature.
#ifndef TreePolyDataState_h
#define TreePolyDataState_h

#include <cstdint>
#include <vector>

class vtkPolyData;

namespace treeremodel
{
/// Whether an array, by its name (nullptr for an unnamed one), is left out of a state.
using StateArrayFilter = bool (*)(const char* name);

/// Appends to `state` the object and modification time of everything of `poly` that is
/// read: its points, each cell array with its offsets and connectivity (vtkCellArray's own
/// time does not follow theirs), the active texture coordinates and normals, and the
/// arrays of its point, cell and field data (with their counts), but not those `skipArray`
/// names (nullptr: none skipped), whose addition or removal leaves the state as it is. Two
/// states are equal when nothing of the rest was replaced or modified since.
void AppendPolyDataState(std::vector<std::uintptr_t>& state,
  vtkPolyData* poly,
  StateArrayFilter skipArray);

/// The filter of a tree whose poses are checked on their own: the BonePose array.
bool IsBonePoseArray(const char* name);
}

#endif
