// SPDX-License-Identifier: BSD-3-Clause
// Catching the messages of an algorithm a filter runs inside itself (the forest reader's
// tree readers, the remodeler's stages and per-tree remodelers), so the filter reports them
// in its own words. A private header of the module; exported for the command-line program.
#ifndef TreeRemodel_TreeFilterMessages_h
#define TreeRemodel_TreeFilterMessages_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkCommand.h"

#include <string>
#include <vector>

class vtkAlgorithm;

namespace treeremodel
{
/// The text of a VTK error or warning event's message (`data` of the event), without its
/// banner: VTK writes "<KIND>: In <file>, line <n>\n<class> (<address>): <text>\n\n".
/// Trailing new lines and spaces go too; a null `data` gives "".
TREEREMODELFILTERS_EXPORT std::string MessageText(const void* data);

/// Keeps the errors and warnings of the algorithms it watches, off the console (an
/// algorithm with an observer for an event does not print it). The executive's own error
/// ("returned failure for request") only repeats the algorithm's and is dropped.
class TREEREMODELFILTERS_EXPORT MessageRecorder : public vtkCommand
{
public:
  static MessageRecorder* New() { return new MessageRecorder; }
  void Execute(vtkObject* caller, unsigned long event, void* data) override;
  /// Observes `algorithm`'s ErrorEvent and WarningEvent, and its executive's ErrorEvent.
  void Watch(vtkAlgorithm* algorithm);

  /// MessageText of each error and warning, in order.
  std::vector<std::string> Errors;
  std::vector<std::string> Warnings;

protected:
  MessageRecorder() = default;
};
} // namespace treeremodel

#endif
