// SPDX-License-Identifier: BSD-3-Clause
// Ties a core's WorkControl (Core/ParallelFor.h) to a VTK algorithm: the core's 0..1 goes to
// UpdateProgress as [begin, end] of the filter's, and the core stops when GetAbortExecute()
// is set (VTK 9.1 has no CheckAbort). Private to the filters' sources.
#ifndef TreeRemodel_TreeWorkControl_h
#define TreeRemodel_TreeWorkControl_h

#include "vtkAlgorithm.h"

#include "ParallelFor.h"

namespace treeremodel
{
inline WorkControl AlgorithmWorkControl(vtkAlgorithm* algorithm, double begin, double end)
{
  WorkControl control;
  control.Progress = [algorithm, begin, end](double f)
  { algorithm->UpdateProgress(begin + (end - begin) * f); };
  control.Abort = [algorithm] { return algorithm->GetAbortExecute() != 0; };
  return control;
}
} // namespace treeremodel

#endif
