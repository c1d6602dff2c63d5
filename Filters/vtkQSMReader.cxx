// SPDX-License-Identifier: BSD-3-Clause
#include "vtkQSMReader.h"

#include "QSMMatFile.h"

#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkIdTypeArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkStringArray.h"

#include "QSMMatFile.h"
#include "QSMSkeleton.h"
#include "QSMTable.h"
#include "SkeletonArrays.h"
#include "TreeArrayNames.h"
#include "TreeWorkControl.h"

#include <chrono>

vtkStandardNewMacro(vtkQSMReader);

namespace
{
template<typename ArrayT, typename T>
vtkNew<ArrayT> NamedArray(const char* name, const std::vector<T>& values)
{
  vtkNew<ArrayT> array;
  array->SetName(name);
  array->SetNumberOfValues(static_cast<vtkIdType>(values.size()));
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    array->SetValue(static_cast<vtkIdType>(i), values[i]);
  }
  return array;
}
} // namespace

//------------------------------------------------------------------------------
vtkQSMReader::vtkQSMReader()
{
  this->SetNumberOfInputPorts(0);
}

//------------------------------------------------------------------------------
vtkQSMReader::~vtkQSMReader()
{
  this->SetFileName(nullptr);
  this->SetColumnNames(nullptr);
}

//------------------------------------------------------------------------------
vtkIdType vtkQSMReader::GetNumberOfBranchesInOrder(int order) const
{
  return order >= 0 && order < this->GetNumberOfOrders() ? this->BranchesPerOrder[order] : 0;
}

//------------------------------------------------------------------------------
void vtkQSMReader::ResetFindings()
{
  this->FormatName.clear();
  this->NumberOfCylinders = this->NumberOfAddedCylinders = 0;
  this->NumberOfBranches = this->NumberOfBones = 0;
  this->NumberOfTrees = 0;
  this->BranchesPerOrder.clear();
  this->TotalLength = this->CylinderVolume = this->ReadTime = 0.0;
  this->Origin[0] = this->Origin[1] = this->Origin[2] = 0.0;
  this->Warnings.clear();
}

//------------------------------------------------------------------------------
int vtkQSMReader::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkPolyData* output = vtkPolyData::GetData(outputVector, 0);
  output->Initialize();
  this->ResetFindings();
  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "No FileName: name the QSM table to read.");
    return 0;
  }
  const auto started = std::chrono::steady_clock::now();

  treeremodel::QSMReadOptions readOptions;
  const treeremodel::QSMFormat formats[] = { treeremodel::QSMFormat::Automatic,
    treeremodel::QSMFormat::SimpleForest,
    treeremodel::QSMFormat::ARchi,
    treeremodel::QSMFormat::TreeQSMText,
    treeremodel::QSMFormat::TreeQSMMat };
  readOptions.Format = formats[this->Format];
  readOptions.Columns = this->ColumnNames ? this->ColumnNames : "";
  const bool mat = this->Format == TREEQSM_MAT ||
    (this->Format == AUTOMATIC && treeremodel::IsQSMMatFileName(this->FileName));
  treeremodel::QSMTable table;
  std::string error;
  if (!(mat ? treeremodel::ReadQSMMatFile(this->FileName, table, error)
            : treeremodel::ReadQSMFile(this->FileName, readOptions, table, error)))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  this->UpdateProgress(0.4);

  treeremodel::QSMSkeletonOptions options;
  treeremodel::WorkControl control = treeremodel::AlgorithmWorkControl(this, 0.4, 0.7);
  options.Control = &control;
  options.Simplify = this->Simplify;
  options.Tolerance = this->SimplifyTolerance;
  options.SeparateTrees = this->SeparateTrees;
  const treeremodel::QSMRecenter recenter[] = { treeremodel::QSMRecenter::Never,
    treeremodel::QSMRecenter::Automatic,
    treeremodel::QSMRecenter::Always };
  options.Recenter = recenter[this->Recenter];
  treeremodel::QSMSkeleton qsm;
  if (!treeremodel::BuildQSMSkeleton(table, options, qsm, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }

  treeremodel::SkeletonToPolyData(qsm.Skeleton, output);
  vtkCellData* cd = output->GetCellData();
  cd->AddArray(
    NamedArray<vtkIdTypeArray>(treeremodel::arrays::QSMCylinderId, qsm.BoneFirstCylinderId));
  cd->AddArray(
    NamedArray<vtkIntArray>(treeremodel::arrays::QSMCylinderCount, qsm.BoneCylinderCount));
  vtkFieldData* fd = output->GetFieldData();
  fd->AddArray(NamedArray<vtkStringArray>(treeremodel::arrays::LevelNames, qsm.LevelNames));
  fd->AddArray(NamedArray<vtkIntArray>(treeremodel::arrays::MeasuredWidths, std::vector<int>{ 1 }));
  fd->AddArray(NamedArray<vtkIdTypeArray>(treeremodel::arrays::QSMBranchId, qsm.BranchFileId));
  fd->AddArray(NamedArray<vtkIntArray>(treeremodel::arrays::QSMBranchOrder, qsm.BranchFileOrder));
  fd->AddArray(NamedArray<vtkIdTypeArray>(
    treeremodel::arrays::QSMBranchFirstCylinderId, qsm.BranchFirstCylinderId));
  std::vector<long long> cylinderIds;
  cylinderIds.reserve(table.Cylinders.size());
  for (const auto& c : table.Cylinders)
  {
    cylinderIds.push_back(c.Id);
  }
  fd->AddArray(NamedArray<vtkIdTypeArray>(treeremodel::arrays::QSMCylinderIds, cylinderIds));
  fd->AddArray(NamedArray<vtkIntArray>(treeremodel::arrays::QSMCylinderBone, qsm.CylinderBone));
  vtkNew<vtkDoubleArray> origin;
  origin->SetName(treeremodel::arrays::QSMOrigin);
  origin->SetNumberOfComponents(3);
  origin->InsertNextTuple3(qsm.Origin.x, qsm.Origin.y, qsm.Origin.z);
  fd->AddArray(origin);

  this->FormatName = treeremodel::QSMFormatName(table.Format);
  this->NumberOfCylinders = static_cast<vtkIdType>(qsm.NumberOfCylinders);
  this->NumberOfAddedCylinders = static_cast<vtkIdType>(qsm.NumberOfAddedCylinders);
  this->NumberOfBranches = static_cast<vtkIdType>(qsm.Skeleton.Branches.size());
  this->NumberOfBones = static_cast<vtkIdType>(qsm.Skeleton.Bones.size());
  this->NumberOfTrees = qsm.Skeleton.NumTrees;
  this->BranchesPerOrder.assign(qsm.BranchesPerOrder.begin(), qsm.BranchesPerOrder.end());
  this->TotalLength = qsm.TotalLength;
  this->CylinderVolume = qsm.CylinderVolume;
  this->Origin[0] = qsm.Origin.x;
  this->Origin[1] = qsm.Origin.y;
  this->Origin[2] = qsm.Origin.z;
  this->Warnings = qsm.Warnings;
  for (const auto& warning : this->Warnings)
  {
    vtkWarningMacro(<< warning);
  }
  this->ReadTime =
    std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkQSMReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "Format: " << this->Format << "\n";
  os << indent << "ColumnNames: " << (this->ColumnNames ? this->ColumnNames : "") << "\n";
  os << indent << "Simplify: " << this->Simplify << "\n";
  os << indent << "SimplifyTolerance: " << this->SimplifyTolerance << "\n";
  os << indent << "Recenter: " << this->Recenter << "\n";
  os << indent << "SeparateTrees: " << this->SeparateTrees << "\n";
}
