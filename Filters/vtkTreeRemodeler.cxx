// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeRemodeler.h"

#include "vtkCommand.h"
#include "vtkCompositeDataSet.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkLeafAttacher.h"
#include "vtkNew.h"
#include "vtkObjectFactory.h"
#include "vtkPartitionedDataSet.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPolyData.h"
#include "vtkSMPTools.h"
#include "vtkSkinWeighter.h"
#include "vtkSmartPointer.h"
#include "vtkStreamingDemandDrivenPipeline.h"
#include "vtkStringArray.h"

#include "ThreadCount.h"
#include "TreeArrayNames.h"
#include "TreeFilterMessages.h"
#include "TreeForestOutputs.h"
#include "TreeWorkControl.h"

#include <atomic>
#include <map>
#include <thread>

vtkStandardNewMacro(vtkTreeRemodeler);

namespace
{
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
        this->Errors.push_back(treeremodel::MessageText(data));
      }
    }
    else if (event == vtkCommand::WarningEvent)
    {
      vtkWarningWithObjectMacro(this->Owner, << treeremodel::MessageText(data));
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
  return fd->GetAbstractArray(treeremodel::arrays::BranchFirstBone) &&
    fd->GetAbstractArray(treeremodel::arrays::BranchParent) &&
    !fd->GetAbstractArray(treeremodel::arrays::BranchSectionOffset);
}
} // namespace

//------------------------------------------------------------------------------
vtkTreeRemodeler::vtkTreeRemodeler()
{
  this->SetNumberOfInputPorts(2);
  this->SetNumberOfOutputPorts(3);
}

//------------------------------------------------------------------------------
vtkTypeBool vtkTreeRemodeler::ProcessRequest(vtkInformation* request,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  if (request->Has(vtkDemandDrivenPipeline::REQUEST_DATA_OBJECT()))
  {
    return this->RequestDataObject(request, inputVector, outputVector);
  }
  return this->Superclass::ProcessRequest(request, inputVector, outputVector);
}

//------------------------------------------------------------------------------
int vtkTreeRemodeler::FillOutputPortInformation(int, vtkInformation* info)
{
  // vtkPolyData or, for a forest, vtkPartitionedDataSetCollection (RequestDataObject).
  info->Set(vtkDataObject::DATA_TYPE_NAME(), "vtkDataObject");
  return 1;
}

//------------------------------------------------------------------------------
int vtkTreeRemodeler::RequestDataObject(vtkInformation*,
  vtkInformationVector** inputVector,
  vtkInformationVector* outputVector)
{
  return treeremodel::MatchOutputsToInput(inputVector, outputVector);
}

//------------------------------------------------------------------------------
vtkPartitionedDataSetCollection* vtkTreeRemodeler::GetForestOutput(int port)
{
  return vtkPartitionedDataSetCollection::SafeDownCast(this->GetOutputDataObject(port));
}

//------------------------------------------------------------------------------
int vtkTreeRemodeler::FillInputPortInformation(int port, vtkInformation* info)
{
  info->Set(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPolyData");
  info->Append(vtkAlgorithm::INPUT_REQUIRED_DATA_TYPE(), "vtkPartitionedDataSetCollection");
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
  if (auto* forest = vtkPartitionedDataSetCollection::GetData(inputVector[0], 0))
  {
    vtkPartitionedDataSetCollection* outputs[3];
    for (int port = 0; port < 3; ++port)
    {
      outputs[port] = vtkPartitionedDataSetCollection::GetData(outputVector, port);
      outputs[port]->Initialize();
    }
    this->TrianglesPerBone = 0.0;
    this->WrapperWarnings.clear();
    const int ok = this->RequestForest(
      forest, vtkPartitionedDataSetCollection::GetData(inputVector[1], 0), outputs);
    if (!ok)
    {
      for (auto* output : outputs)
      {
        output->Initialize();
      }
    }
    return ok;
  }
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
  if (!this->RunStages(isSkeleton ? nullptr : skeleton.GetPointer(), wrapper, weighter))
  {
    return 0;
  }

  // The leaves last (after the weights: they take the mesh's bone table).
  vtkNew<vtkPolyData> mesh;
  mesh->ShallowCopy(weighter->GetOutput());
  vtkNew<vtkPolyData> bones;
  bones->ShallowCopy(isSkeleton ? tree.GetPointer() : skeleton->GetOutput());
  if (leavesInput && leavesInput->GetNumberOfCells() > 0 &&
    !this->AttachLeaves(leavesInput, mesh, bones, leavesOutput))
  {
    return 0;
  }

  output->ShallowCopy(mesh);
  skeletonOutput->ShallowCopy(bones);
  this->TrianglesPerBone = wrapper->GetTrianglesPerBone();
  this->WrapperWarnings = wrapper->GetWarnings();
  return 1;
}

//------------------------------------------------------------------------------
bool vtkTreeRemodeler::RunStages(vtkAlgorithm* skeleton,
  vtkAlgorithm* wrapper,
  vtkAlgorithm* weighter)
{
  struct Stage
  {
    vtkAlgorithm* Filter;
    const char* Name;
    double Start, End;
  };
  const double wrapStart = skeleton ? 0.3 : 0.0;
  const Stage stages[] = { { skeleton, "skeleton stage (vtkSkeletonExtractor)", 0.0, 0.3 },
    { wrapper, "wrap stage (vtkBranchWrapper)", wrapStart, 0.8 },
    { weighter, "weights stage (vtkSkinWeighter)", 0.8, 1.0 } };
  // One stage at a time, so a failure is known by its stage.
  for (const Stage& stage : stages)
  {
    if (!stage.Filter)
    {
      continue; // a skeleton input skips the extractor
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
    // As the stages do (the outputs are emptied before the stages run).
    if (treeremodel::ReportAborted(this, "vtkTreeRemodeler", nullptr))
    {
      return false;
    }
    if (!ok || !observer->Errors.empty())
    {
      std::string message;
      for (const auto& error : observer->Errors)
      {
        message += (message.empty() ? "" : "; ") + error;
      }
      vtkErrorMacro(<< "The " << stage.Name
                    << " failed: " << (message.empty() ? std::string("no message") : message));
      return false;
    }
  }
  return true;
}

//------------------------------------------------------------------------------
bool vtkTreeRemodeler::AttachLeaves(vtkPolyData* leavesInput,
  vtkPolyData* mesh,
  vtkPolyData* bones,
  vtkPolyData* leavesOutput)
{
  vtkNew<vtkLeafAttacher> attacher;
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
    return false;
  }
  leavesOutput->ShallowCopy(attacher->GetOutput());
  return true;
}

//------------------------------------------------------------------------------
namespace
{
/// One distinct source tree of a forest and its instances' blocks.
struct ForestJob
{
  vtkSmartPointer<vtkPolyData> Tree;
  vtkSmartPointer<vtkPolyData> Leaves;
  std::vector<unsigned int> Blocks;
  std::string Label; // TreeSource, or the block's name
  vtkSmartPointer<vtkPolyData> Results[3];
  std::string Error;
  std::vector<std::string> Warnings;
};

vtkPolyData* BlockTree(vtkPartitionedDataSetCollection* forest, unsigned int block)
{
  if (!forest || block >= forest->GetNumberOfPartitionedDataSets())
  {
    return nullptr;
  }
  vtkPartitionedDataSet* partitions = forest->GetPartitionedDataSet(block);
  return partitions && partitions->GetNumberOfPartitions() > 0
    ? vtkPolyData::SafeDownCast(partitions->GetPartition(0))
    : nullptr;
}
// One job per distinct source; a block without TreeSourceId is its own source.
std::vector<ForestJob> GatherForestJobs(vtkPartitionedDataSetCollection* input,
  vtkPartitionedDataSetCollection* leaves)
{
  namespace names = treeremodel::arrays;
  const unsigned int blocks = input->GetNumberOfPartitionedDataSets();
  std::vector<ForestJob> jobs;
  std::map<vtkIdType, std::size_t> jobOfSource;
  for (unsigned int b = 0; b < blocks; ++b)
  {
    vtkPolyData* tree = BlockTree(input, b);
    if (!tree)
    {
      continue;
    }
    auto* sourceIds =
      vtkIdTypeArray::SafeDownCast(tree->GetFieldData()->GetAbstractArray(names::TreeSourceId));
    const bool shared = sourceIds && sourceIds->GetNumberOfValues() == 1;
    if (shared && jobOfSource.count(sourceIds->GetValue(0)))
    {
      jobs[jobOfSource[sourceIds->GetValue(0)]].Blocks.push_back(b);
      continue;
    }
    if (shared)
    {
      jobOfSource[sourceIds->GetValue(0)] = jobs.size();
    }
    ForestJob job;
    job.Tree = vtkSmartPointer<vtkPolyData>::New();
    job.Tree->ShallowCopy(tree);
    if (vtkPolyData* treeLeaves = BlockTree(leaves, b))
    {
      job.Leaves = vtkSmartPointer<vtkPolyData>::New();
      job.Leaves->ShallowCopy(treeLeaves);
    }
    auto* source =
      vtkStringArray::SafeDownCast(tree->GetFieldData()->GetAbstractArray(names::TreeSource));
    const char* name =
      input->HasMetaData(b) && input->GetMetaData(b)->Has(vtkCompositeDataSet::NAME())
      ? input->GetMetaData(b)->Get(vtkCompositeDataSet::NAME())
      : nullptr;
    job.Label = source && source->GetNumberOfValues() > 0 ? source->GetValue(0)
      : name                                              ? std::string(name)
                                                          : "block " + std::to_string(b);
    job.Blocks.push_back(b);
    jobs.push_back(std::move(job));
  }

  return jobs;
}

// Each source in its own private chain: pipelines are not shared between threads. Progress
// goes to `owner` from the calling thread.
void RemodelForestJobs(std::vector<ForestJob>& jobs,
  vtkTreeRemodeler* settings,
  vtkAlgorithm* owner)
{
  const std::thread::id mainThread = std::this_thread::get_id();
  std::atomic<std::size_t> done(0);
  const bool simplify = settings->GetSimplify();
  const int orphans = settings->GetOrphanPolicy();
  const int widths = settings->GetWidthModel();
  // Trees in parallel: each tree's stages then take one thread, not every core each.
  const int treeThreads = jobs.size() > 1 && vtkSMPTools::GetEstimatedNumberOfThreads() > 1 ? 1 : 0;
  vtkSMPTools::For(0,
    static_cast<vtkIdType>(jobs.size()),
    1,
    [&](vtkIdType begin, vtkIdType end)
    {
      for (vtkIdType j = begin; j < end; ++j)
      {
        ForestJob& job = jobs[static_cast<std::size_t>(j)];
        const treeremodel::ScopedThreadCount threads(treeThreads);
        vtkNew<vtkTreeRemodeler> remodeler;
        vtkNew<treeremodel::MessageRecorder> collector; // reported below, with job.Label
        collector->Watch(remodeler);
        remodeler->SetSimplify(simplify);
        remodeler->SetOrphanPolicy(orphans);
        remodeler->SetWidthModel(widths);
        remodeler->SetInputData(job.Tree);
        if (job.Leaves)
        {
          remodeler->SetLeavesData(job.Leaves);
        }
        const int ok = remodeler->GetExecutive()->Update();
        job.Warnings = collector->Warnings;
        auto* mesh = vtkPolyData::SafeDownCast(remodeler->GetOutputDataObject(0));
        if (!ok || !collector->Errors.empty() || !mesh || mesh->GetNumberOfCells() == 0)
        {
          job.Error = !collector->Errors.empty() ? collector->Errors.front()
            : ok                                 ? "the remodel gave no mesh (no branches?)"
                                                 : "the remodel failed";
        }
        else
        {
          for (int port = 0; port < 3; ++port)
          {
            job.Results[port] = vtkSmartPointer<vtkPolyData>::New();
            job.Results[port]->ShallowCopy(remodeler->GetOutputDataObject(port));
          }
        }
        const std::size_t finished = ++done;
        if (std::this_thread::get_id() == mainThread)
        {
          owner->UpdateProgress(static_cast<double>(finished) / jobs.size());
        }
      }
    });
}

bool IsEmpty(vtkPolyData* data)
{
  return !data || (data->GetNumberOfPoints() == 0 && data->GetNumberOfCells() == 0);
}

// The empty leaf block the instances of a source without leaves share: one object per
// source, not one per instance (a 10,000-tree stand of a few sources), its field data the
// source's `TreeSourceId` and `TreeSource` (from `own`, its first instance's); an
// instance's own arrays (`ForestTreeId`, `TreePlacement`) stay on its bark and skeleton.
vtkSmartPointer<vtkPolyData> SharedNoLeaves(vtkFieldData* own)
{
  namespace names = treeremodel::arrays;
  auto leaves = vtkSmartPointer<vtkPolyData>::New();
  for (const char* name : { names::TreeSourceId, names::TreeSource })
  {
    if (vtkAbstractArray* array = own->GetAbstractArray(name))
    {
      leaves->GetFieldData()->AddArray(array);
    }
  }
  return leaves;
}

// The shared remodels into each instance's block, with the instance's own field data (but
// for a source without leaves: one shared empty leaf block); the failed jobs' "label: error".
std::vector<std::string> PlaceForestResults(vtkAlgorithm* owner,
  vtkPartitionedDataSetCollection* input,
  const std::vector<ForestJob>& jobs,
  vtkPartitionedDataSetCollection* outputs[3])
{
  namespace names = treeremodel::arrays;
  std::vector<std::string> failures;
  for (const ForestJob& job : jobs)
  {
    for (const auto& warning : job.Warnings)
    {
      vtkWarningWithObjectMacro(owner, << job.Label << ": " << warning);
    }
    if (!job.Error.empty())
    {
      failures.push_back(job.Label + ": " + job.Error);
      continue;
    }
    // A source without leaves: its instances share one empty leaf block.
    vtkSmartPointer<vtkPolyData> noLeaves = IsEmpty(job.Results[2])
      ? SharedNoLeaves(BlockTree(input, job.Blocks.front())->GetFieldData())
      : vtkSmartPointer<vtkPolyData>();
    for (unsigned int b : job.Blocks)
    {
      vtkFieldData* own = BlockTree(input, b)->GetFieldData();
      if (noLeaves)
      {
        outputs[2]->SetPartition(b, 0, noLeaves);
      }
      for (int port = 0; port < (noLeaves ? 2 : 3); ++port)
      {
        // The shared remodel, with the instance's own field data.
        vtkNew<vtkPolyData> instance;
        instance->ShallowCopy(job.Results[port]);
        vtkNew<vtkFieldData> fields;
        fields->ShallowCopy(job.Results[port]->GetFieldData());
        for (const char* name :
          { names::ForestTreeId, names::TreeSourceId, names::TreeSource, names::TreePlacement })
        {
          if (vtkAbstractArray* array = own->GetAbstractArray(name))
          {
            fields->AddArray(array);
          }
        }
        instance->SetFieldData(fields);
        outputs[port]->SetPartition(b, 0, instance);
      }
    }
  }
  return failures;
}
} // namespace

int vtkTreeRemodeler::RequestForest(vtkPartitionedDataSetCollection* input,
  vtkPartitionedDataSetCollection* leaves,
  vtkPartitionedDataSetCollection* outputs[3])
{
  namespace names = treeremodel::arrays;
  this->Failures.clear();
  const unsigned int blocks = input->GetNumberOfPartitionedDataSets();
  for (int port = 0; port < 3; ++port)
  {
    outputs[port]->SetNumberOfPartitionedDataSets(blocks);
    for (unsigned int b = 0; b < blocks; ++b)
    {
      outputs[port]->SetPartitionedDataSet(b, vtkNew<vtkPartitionedDataSet>());
      if (input->HasMetaData(b))
      {
        outputs[port]->GetMetaData(b)->Copy(input->GetMetaData(b));
      }
    }
  }

  std::vector<ForestJob> jobs = GatherForestJobs(input, leaves);
  RemodelForestJobs(jobs, this, this);
  const std::vector<std::string> failures = PlaceForestResults(this, input, jobs, outputs);
  for (const auto& failure : failures)
  {
    if (this->Strict)
    {
      vtkErrorMacro(<< "Tree failed (Strict): " << failure);
    }
    else
    {
      vtkWarningMacro(<< "Tree failed: " << failure);
    }
  }
  if (this->Strict && !failures.empty())
  {
    return 0;
  }
  if (!jobs.empty() && failures.size() == jobs.size())
  {
    // Nothing to hand on: an empty forest downstream would only hide the failures.
    vtkErrorMacro(<< "No tree of the forest could be remodelled (" << failures.size()
                  << " failed; the first: " << failures.front() << ").");
    return 0;
  }
  // The collection's field data: the input's, FailedTrees extended.
  auto failed = vtkSmartPointer<vtkStringArray>::New();
  failed->SetName(names::FailedTrees);
  if (auto* before =
        vtkStringArray::SafeDownCast(input->GetFieldData()->GetAbstractArray(names::FailedTrees)))
  {
    failed->DeepCopy(before);
  }
  for (const auto& failure : failures)
  {
    failed->InsertNextValue(failure);
  }
  for (int port = 0; port < 3; ++port)
  {
    outputs[port]->GetFieldData()->ShallowCopy(input->GetFieldData());
    outputs[port]->GetFieldData()->AddArray(failed);
  }
  this->Failures = failures;
  return 1;
}

//------------------------------------------------------------------------------
void vtkTreeRemodeler::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Simplify: " << this->Simplify << "\n";
  os << indent << "OrphanPolicy: " << this->OrphanPolicy << "\n";
  os << indent << "WidthModel: " << this->WidthModel << "\n";
  os << indent << "Strict: " << (this->Strict ? "on" : "off") << "\n";
}
