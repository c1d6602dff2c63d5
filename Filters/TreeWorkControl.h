// SPDX-License-Identifier: BSD-3-Clause
// Ties a core's WorkControl (Core/ParallelFor.h) to a VTK algorithm: the core's 0..1 goes to
// UpdateProgress as [begin, end] of the filter's, and the core stops when GetAbortExecute()
// is set (VTK 9.1 has no CheckAbort); ReportAborted is the one rule for what the filter then
// does. Private to the filters' sources.
#ifndef TreeRemodel_TreeWorkControl_h
#define TreeRemodel_TreeWorkControl_h

#include "vtkAlgorithm.h"
#include "vtkDataObject.h"
#include "vtkSetGet.h"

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

/// Where `algorithm`'s GetAbortExecute() is set: reports "`what`: aborted" as its error,
/// empties `output` (where given) and returns true, so that RequestData returns 0 (an aborted
/// filter fails with an empty output). False, doing nothing, where no abort is asked for.
inline bool ReportAborted(vtkAlgorithm* algorithm, const char* what, vtkDataObject* output)
{
  if (!algorithm->GetAbortExecute())
  {
    return false;
  }
  vtkErrorWithObjectMacro(algorithm, << what << ": " << WorkAbortedMessage);
  if (output)
  {
    output->Initialize();
  }
  return true;
}
} // namespace treeremodel

#endif
