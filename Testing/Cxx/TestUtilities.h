// SPDX-License-Identifier: BSD-3-Clause
// Shared helpers of the VTK-level tests.
#ifndef TreeRemodel_TestUtilities_h
#define TreeRemodel_TestUtilities_h

#include "vtkAlgorithm.h"
#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkFeatureEdges.h"
#include "vtkNew.h"
#include "vtkPolyData.h"
#include "vtkPolyDataConnectivityFilter.h"

#include "TreeGenerator.h"

#include <glm/glm.hpp>

#include <stdexcept>
#include <string>

#include <filesystem>
#include <unistd.h> // for getpid

namespace treeremodel
{
/// `name` in a folder of the test temporary folder that belongs to this process (made on
/// first use). ctest runs each test in its own process, several at once: two tests that write
/// the same name must not read each other's half-written file. The name itself is kept, so
/// messages that quote it read as the test expects.
inline std::string TemporaryPath(const std::string& name)
{
  const std::filesystem::path folder = std::filesystem::path(TREEREMODEL_TEST_TEMP) /
    ("process-" + std::to_string(static_cast<long>(getpid())));
  std::filesystem::create_directories(folder);
  return (folder / name).string();
}

/// Writes a generated tree to the test temporary folder and returns the path.
inline std::string WriteTemporaryTree(const GeneratedTree& tree,
  const TreeGeneratorOptions& options,
  const std::string& stem)
{
  // ctest runs each test in its own process, several at once: the process id keeps two tests
  // that use the same stem from writing one file while the other reads it.
  const std::string path = std::string(TREEREMODEL_TEST_TEMP) + "/" + stem + "-" +
    std::to_string(static_cast<long>(getpid())) + ".obj";
  std::string error;
  if (!WriteXfrogObjFile(tree, options, path, error))
  {
    throw std::runtime_error(error);
  }
  return path;
}

/// Collects error (and warning) messages instead of printing them.
class MessageCollector : public vtkCommand
{
public:
  static MessageCollector* New() { return new MessageCollector; }
  void Execute(vtkObject*, unsigned long event, void* data) override
  {
    if (data)
    {
      (event == vtkCommand::ErrorEvent ? this->Errors : this->Warnings) +=
        static_cast<const char*>(data);
    }
  }
  std::string Errors, Warnings;
};

/// Updates `algorithm` with its messages captured; returns the executive's result
/// (1 success, 0 failure). `errors`, if given, receives the error text.
inline int UpdateQuietly(vtkAlgorithm* algorithm,
  std::string* errors = nullptr,
  std::string* warnings = nullptr)
{
  vtkNew<MessageCollector> collector;
  const auto e = algorithm->AddObserver(vtkCommand::ErrorEvent, collector);
  const auto w = algorithm->AddObserver(vtkCommand::WarningEvent, collector);
  // The executive reports "returned failure for request" itself: keep it quiet too.
  vtkExecutive* executive = algorithm->GetExecutive();
  const auto x = executive->AddObserver(vtkCommand::ErrorEvent, collector);
  const int result = executive->Update();
  algorithm->RemoveObserver(e);
  algorithm->RemoveObserver(w);
  executive->RemoveObserver(x);
  if (errors)
  {
    *errors = collector->Errors;
  }
  if (warnings)
  {
    *warnings = collector->Warnings;
  }
  return result;
}

/// Boundary and/or non-manifold edges of `mesh`, counted by vtkFeatureEdges.
inline vtkIdType CountEdges(vtkPolyData* mesh, bool boundary, bool nonManifold)
{
  vtkNew<vtkFeatureEdges> edges;
  edges->SetInputData(mesh);
  edges->SetBoundaryEdges(boundary);
  edges->SetNonManifoldEdges(nonManifold);
  edges->SetFeatureEdges(false);
  edges->SetManifoldEdges(false);
  edges->Update();
  return edges->GetOutput()->GetNumberOfLines();
}

/// Connected regions of `mesh`, counted by vtkPolyDataConnectivityFilter.
inline int CountRegions(vtkPolyData* mesh)
{
  vtkNew<vtkPolyDataConnectivityFilter> connectivity;
  connectivity->SetInputData(mesh);
  connectivity->SetExtractionModeToAllRegions();
  connectivity->Update();
  return connectivity->GetNumberOfExtractedRegions();
}
} // namespace treeremodel
#endif
