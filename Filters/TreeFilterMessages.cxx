// SPDX-License-Identifier: BSD-3-Clause
#include "TreeFilterMessages.h"

#include "vtkAlgorithm.h"
#include "vtkExecutive.h"

namespace treeremodel
{
std::string MessageText(const void* data)
{
  std::string text = data ? static_cast<const char*>(data) : "";
  const auto line = text.find('\n');
  const auto banner = text.find("): ", line == std::string::npos ? 0 : line);
  if (banner != std::string::npos)
  {
    text.erase(0, banner + 3);
  }
  while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
  {
    text.pop_back();
  }
  return text;
}

void MessageRecorder::Execute(vtkObject* caller, unsigned long event, void* data)
{
  if (event == vtkCommand::ErrorEvent && !vtkExecutive::SafeDownCast(caller))
  {
    this->Errors.push_back(MessageText(data));
  }
  else if (event == vtkCommand::WarningEvent)
  {
    this->Warnings.push_back(MessageText(data));
  }
}

void MessageRecorder::Watch(vtkAlgorithm* algorithm)
{
  algorithm->AddObserver(vtkCommand::ErrorEvent, this);
  algorithm->AddObserver(vtkCommand::WarningEvent, this);
  algorithm->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, this);
}
} // namespace treeremodel
