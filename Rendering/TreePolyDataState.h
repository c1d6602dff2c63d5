// SPDX-License-Identifier: BSD-3-Clause
// What a mapper's cached work on a polydata depends on, as a comparable signature.
#ifndef TreePolyDataState_h
#define TreePolyDataState_h

#include <cstdint>
#include <vector>

class vtkObject;
class vtkPolyData;

namespace treeremodel
{
/// Appends the object `o` and its modification time (two zeros for nullptr).
void AppendObjectState(std::vector<std::uintptr_t>& state, vtkObject* o);

/// Appends the points of `poly` and each of its cell arrays with their offsets and
/// connectivity (vtkCellArray's own time does not follow theirs): what its geometry is.
void AppendPointsAndCellsState(std::vector<std::uintptr_t>& state, vtkPolyData* poly);

/// Whether an array, by its name (nullptr for an unnamed one), is left out of a state.
using StateArrayFilter = bool (*)(const char* name);

/// Appends to `state` the object and modification time of everything of `poly` that is
/// read: its points and cells (AppendPointsAndCellsState), the active texture coordinates and
/// normals, and the arrays of its point, cell and field data (with their counts), but not those
/// `skipArray` names (nullptr: none skipped), whose addition or removal leaves the state as it is.
/// Two states are equal when nothing of the rest was replaced or modified since.
void AppendPolyDataState(std::vector<std::uintptr_t>& state,
  vtkPolyData* poly,
  StateArrayFilter skipArray);

/// The filter of a tree whose poses are checked on their own: the BonePose array.
bool IsBonePoseArray(const char* name);
}

#endif
