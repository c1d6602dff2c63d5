// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeRemodeler.h"

#include "vtkCommand.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkLeafAttacher.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkSkinWeighter.h"

vtkStandardNewMacro(vtkTreeRemodeler);

namespace
{
/// VTK messages read "<KIND>: In <file>, line <n>\n<class> (<address>): <text>\n\n": the text.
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

/// Watches one stage while it runs: keeps its errors for the remodeler's own error,
/// repeats its warnings as the remodeler's, maps its progress into the remodeler's range
/// and passes an abort on.
class StageObserver : public vtkCommand
{
public:
  static StageObserver* New() { return new StageObserver; }
  void Execute(vtkObject* caller, unsigned long event, void* data) override
  {
    if (event == vtkCommand::ErrorEvent)
    {
      // The stage's executive only adds "returned failure for request": the stage's own
      // message is the one to repeat.
      if (!vtkExecutive::SafeDownCast(caller))
      {
        this->Errors.push_back(MessageText(data));
      }
    }
    else if (event == vtkCommand::WarningEvent)
    {
      vtkWarningWithObjectMacro(this->Owner, << MessageText(data));
    }
    else if (event == vtkCommand::ProgressEvent && data)
    {
      const double progress = *static_cast<double*>(data);
      this->Owner->UpdateProgress(this->Start + (this->End - this->Start) * progress);
      if (this->Owner->GetAbortExecute())
      {
        static_cast<vtkAlgorithm*>(caller)->AbortExecuteOn();
      }
    }
  }

  vtkAlgorithm* Owner = nullptr;
  double Start = 0.0;
  double End = 1.0;
  std::vector<std::string> Errors;
};
/// The skeleton contract (bones and the branch hierarchy), not the reader's section tables.
bool IsSkeleton(vtkPolyData* input)
{
  vtkFieldData* fd = input->GetFieldData();
  return fd->GetAbstractArray("BranchFirstBone") && fd->GetAbstractArray("BranchParent") &&
    !fd->GetAbstractArray("BranchSectionOffset");
}
} // namespace

//------------------------------------------------------------------------------
vtkTreeRemodeler::vtkTreeRemodeler()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(3);
}

//------------------------------------------------------------------------------
int vtkTreeRemodeler::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  if (port == 1)
  {
    info->Set(vtkAlgorithm::INPUT_IS_OPTIONAL(), 1); // the leaves
  }
  return 1;
}

//------------------------------------------------------------------------------
vtkPolyData* vtkTreeRemodeler::GetLeavesOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(2));
}

//------------------------------------------------------------------------------
vtkPolyData* vtkTreeRemodeler::GetSkeletonOutput()
{
  return vtkPolyData::SafeDownCast(this->GetOutputDataObject(1));
}

//------------------------------------------------------------------------------
int vtkTreeRemodeler::RequestData(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  vtkPolyData* input = vtkPolyData::GetData(inputVector[0], 0);
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  vtkPolyData* skeletonOutput = vtkPolyData::GetData(outputVector, 1);
  vtkPolyData* leavesInput = vtkPolyData::GetData(inputVector[1], 0);
  vtkPolyData* leavesOutput = vtkPolyData::GetData(outputVector, 2);
  output->Initialize();
  skeletonOutput->Initialize();
  leavesOutput->Initialize();
  this->TrianglesPerBone = 0.0;
  this->WrapperWarnings.clear();
  if (!input)
  {
    vtkErrorMacro(<< "No input.");
    return 0;
  }

  // A copy, so the stages' pipeline stays private: it never reaches back into the
  // caller's, and runs whenever, and only when, this filter executes.
  vtkNew<vtkPolyData> tree;
  tree->ShallowCopy(input);
  // A skeleton already (vtkQSMReader's output, a saved skeleton) skips the first stage.
  const bool isSkeleton = IsSkeleton(input);
  vtkNew<vtkSkeletonExtractor> skeleton;
  skeleton->SetInputData(tree);
  skeleton->SetSimplify(this->Simplify);
  skeleton->SetOrphanPolicy(this->OrphanPolicy);
  vtkNew<vtkBranchWrapper> wrapper;
  if (isSkeleton)
  {
    wrapper->SetInputData(tree);
  }
  else
  {
    wrapper->SetInputConnection(skeleton->GetOutputPort());
  }
  wrapper->SetWidthModel(this->WidthModel);
  vtkNew<vtkSkinWeighter> weighter;
  weighter->SetInputConnection(wrapper->GetOutputPort());

  struct Stage
  {
    vtkAlgorithm* Filter;
    const char* Name;
    double Start, End;
  };
  const double wrapStart = isSkeleton ? 0.0 : 0.3;
  const Stage stages[] = { { skeleton, "skeleton stage (vtkSkeletonExtractor)", 0.0, 0.3 },
    { wrapper, "wrap stage (vtkBranchWrapper)", wrapStart, 0.8 },
    { weighter, "weights stage (vtkSkinWeighter)", 0.8, 1.0 } };
  // One stage at a time, so a failure is known by its stage.
  for (const Stage& stage : stages)
  {
    if (isSkeleton && stage.Filter == skeleton.GetPointer())
    {
      continue;
    }
    vtkNew<StageObserver> observer;
    observer->Owner = this;
    observer->Start = stage.Start;
    observer->End = stage.End;
    stage.Filter->SetDebug(this->Debug);
    for (const unsigned long event :
      { vtkCommand::ErrorEvent, vtkCommand::WarningEvent, vtkCommand::ProgressEvent })
    {
      stage.Filter->AddObserver(event, observer);
    }
    stage.Filter->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, observer);
    const int ok = stage.Filter->GetExecutive()->Update();
    if (!ok || !observer->Errors.empty())
    {
      std::string message;
      for (const auto& error : observer->Errors)
      {
        message += (message.empty() ? "" : "; ") + error;
      }
      vtkErrorMacro(<< "The " << stage.Name
                    << " failed: " << (message.empty() ? std::string("no message") : message));
      return 0;
    }
    if (this->GetAbortExecute())
    {
      return 1;
    }
  }

  // The leaves last (after the weights: they take the mesh's bone table).
  vtkNew<vtkPolyData> mesh;
  mesh->ShallowCopy(weighter->GetOutput());
  vtkNew<vtkPolyData> bones;
  bones->ShallowCopy(isSkeleton ? tree.GetPointer() : skeleton->GetOutput());
  vtkNew<vtkLeafAttacher> attacher;
  if (leavesInput && leavesInput->GetNumberOfCells() > 0)
  {
    vtkNew<vtkPolyData> leaves;
    leaves->ShallowCopy(leavesInput);
    attacher->SetInputData(leaves);
    attacher->SetMeshData(mesh);
    attacher->SetSkeletonData(bones);
    vtkNew<StageObserver> observer;
    observer->Owner = this;
    attacher->AddObserver(vtkCommand::ErrorEvent, observer);
    attacher->AddObserver(vtkCommand::WarningEvent, observer);
    attacher->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, observer);
    if (!attacher->GetExecutive()->Update() || !observer->Errors.empty())
    {
      vtkErrorMacro(<< "The leaf stage (vtkLeafAttacher) failed: "
                    << (observer->Errors.empty() ? std::string("no message")
                                                 : observer->Errors.front()));
      return 0;
    }
    leavesOutput->ShallowCopy(attacher->GetOutput());
  }

  output->ShallowCopy(mesh);
  skeletonOutput->ShallowCopy(bones);
  this->TrianglesPerBone = wrapper->GetTrianglesPerBone();
  this->WrapperWarnings = wrapper->GetWarnings();
  return 1;
}

//------------------------------------------------------------------------------
void vtkTreeRemodeler::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Simplify: " << this->Simplify << "\n";
  os << indent << "OrphanPolicy: " << this->OrphanPolicy << "\n";
  os << indent << "WidthModel: " << this->WidthModel << "\n";
}
