// SPDX-License-Identifier: BSD-3-Clause
// The output type of the filters that take one tree or a forest (vtkTreeRemodeler,
// vtkWindAnimator). A private header of the module.
#ifndef TreeRemodel_TreeForestOutputs_h
#define TreeRemodel_TreeForestOutputs_h

#include "TreeRemodelFiltersModule.h" // for export macro

class vtkInformationVector;

namespace treeremodel
{
/// The body of REQUEST_DATA_OBJECT for a filter whose outputs follow its first input: a
/// vtkPartitionedDataSetCollection there (a forest) gives a vtkPartitionedDataSetCollection
/// on every output port, anything else a vtkPolyData. An output of the right type already
/// is kept. Returns 1.
TREEREMODELFILTERS_EXPORT int MatchOutputsToInput(vtkInformationVector** inputVector,
  vtkInformationVector* outputVector);
} // namespace treeremodel

#endif
