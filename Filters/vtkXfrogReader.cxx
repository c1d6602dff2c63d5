// SPDX-License-Identifier: BSD-3-Clause
#include "vtkXfrogReader.h"

#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkDoubleArray.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkInformation.h"
#include "vtkInformationVector.h"
#include "vtkIntArray.h"
#include "vtkObjectFactory.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTypeInt32Array.h"
#include "vtkTypeInt64Array.h"

#include "LargeAllocation.h"
#include "ObjParser.h"
#include "ParallelFor.h"
#include "TreeArrayNames.h"
#include "TreeWorkControl.h"
#include "XfrogTree.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <limits>
#include <new>
#include <system_error>
#include <thread>
#include <type_traits>

vtkStandardNewMacro(vtkXfrogReader);

namespace
{
std::vector<std::string> SplitList(const char* text)
{
  std::vector<std::string> items;
  if (!text)
  {
    return items;
  }
  std::string current;
  auto flush = [&]()
  {
    const auto begin = current.find_first_not_of(" \t");
    if (begin != std::string::npos)
    {
      const auto end = current.find_last_not_of(" \t");
      items.push_back(current.substr(begin, end - begin + 1));
    }
    current.clear();
  };
  for (const char* c = text; *c; ++c)
  {
    if (*c == ',')
    {
      flush();
    }
    else
    {
      current.push_back(*c);
    }
  }
  flush();
  return items;
}

/// Gives `array` `count` uninitialised values (from malloc, which VTK releases
/// with free()) and returns them.
template<typename Array>
typename Array::ValueType* AllocateValues(Array* array, vtkIdType count)
{
  using T = typename Array::ValueType;
  void* p = treeremodel::AllocateLarge(static_cast<std::size_t>(count) * sizeof(T));
  if (!p)
  {
    throw std::bad_alloc();
  }
  array->SetArray(static_cast<T*>(p), count, 0, vtkAbstractArray::VTK_DATA_ARRAY_FREE);
  return static_cast<T*>(p);
}

/// Lets `array` own `values` (a block from the parser, freed with free()).
template<typename Array, typename T>
void AdoptValues(Array* array, T* values, vtkIdType count)
{
  static_assert(std::is_same<typename Array::ValueType, T>::value, "no conversion");
  array->SetArray(values, count, 0, vtkAbstractArray::VTK_DATA_ARRAY_FREE);
}

/// Copies the given faces into `output`, keeping only the points they use.
/// Offsets/connectivity use 32-bit storage when they fit (halves the memory).
/// With `mayTake`, the usual Xfrog layout (all faces in file order, each point
/// used once, in order) takes the mesh's buffers instead of copying them:
/// fresh memory is expensive to touch in a new process.
template<typename IdArray>
void FillFaces(treeremodel::ObjMesh& mesh,
  const std::vector<std::int32_t>& faces,
  bool mayTake,
  vtkPolyData* output)
{
  using Id = typename IdArray::ValueType;
  const std::size_t np = mesh.NumPoints();
  std::int64_t numCorners = 0;
  for (const auto f : faces)
  {
    numCorners += mesh.FaceOffsets[f + 1] - mesh.FaceOffsets[f];
  }
  bool identity = faces.size() == mesh.NumFaces() && numCorners == static_cast<std::int64_t>(np);
  for (std::size_t i = 0; identity && i < faces.size(); ++i)
  {
    identity = faces[i] == static_cast<std::int32_t>(i);
  }
  for (std::size_t c = 0; identity && c < np; ++c)
  {
    identity = mesh.FaceVertices[c] == static_cast<std::int32_t>(c);
  }

  vtkNew<IdArray> offsets;
  vtkNew<IdArray> connectivity;
  vtkNew<vtkFloatArray> coords;
  coords->SetNumberOfComponents(3);
  const auto numOffsets = static_cast<vtkIdType>(faces.size()) + 1;
  if (identity && mayTake && numCorners > 0)
  {
    // Offsets are then the mesh's own; narrowed in place when Id is 32-bit
    // (entry i moves to bytes [4i, 4i+4), never past unread entries).
    // memcpy: the two views of one buffer must not be reordered (aliasing).
    auto* bytes = reinterpret_cast<unsigned char*>(mesh.FaceOffsets.data());
    for (vtkIdType i = 0; i < numOffsets; ++i)
    {
      std::int64_t wide;
      std::memcpy(&wide, bytes + sizeof(wide) * i, sizeof(wide));
      const Id narrow = static_cast<Id>(wide);
      std::memcpy(bytes + sizeof(narrow) * i, &narrow, sizeof(narrow));
    }
    AdoptValues(offsets.Get(), reinterpret_cast<Id*>(mesh.FaceOffsets.release()), numOffsets);
    if constexpr (std::is_same<Id, std::int32_t>::value)
    {
      AdoptValues(connectivity.Get(),
        reinterpret_cast<Id*>(mesh.FaceVertices.release()),
        static_cast<vtkIdType>(numCorners));
    }
    else
    {
      std::copy(mesh.FaceVertices.begin(),
        mesh.FaceVertices.end(),
        AllocateValues(connectivity.Get(), numCorners));
    }
    AdoptValues(coords.Get(), mesh.Positions.release(), 3 * static_cast<vtkIdType>(np));
  }
  else
  {
    Id* off = AllocateValues(offsets.Get(), numOffsets);
    std::int64_t corner = 0;
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
      off[i] = static_cast<Id>(corner);
      const auto f = faces[i];
      corner += mesh.FaceOffsets[f + 1] - mesh.FaceOffsets[f];
    }
    off[faces.size()] = static_cast<Id>(corner);
    Id* conn = AllocateValues(connectivity.Get(), numCorners);
    if (identity)
    {
      std::copy(mesh.FaceVertices.begin(), mesh.FaceVertices.end(), conn);
      std::copy(mesh.Positions.begin(),
        mesh.Positions.end(),
        AllocateValues(coords.Get(), 3 * static_cast<vtkIdType>(np)));
    }
    else
    {
      std::vector<std::int32_t> newId(np, -1);
      std::int32_t numPoints = 0;
      Id* out = conn;
      for (const auto f : faces)
      {
        for (auto c = mesh.FaceOffsets[f]; c < mesh.FaceOffsets[f + 1]; ++c)
        {
          const auto old = mesh.FaceVertices[c];
          if (newId[old] < 0)
          {
            newId[old] = numPoints++;
          }
          *out++ = static_cast<Id>(newId[old]);
        }
      }
      float* xyz = AllocateValues(coords.Get(), 3 * static_cast<vtkIdType>(numPoints));
      for (std::size_t old = 0; old < np; ++old)
      {
        if (newId[old] >= 0)
        {
          std::copy_n(&mesh.Positions[3 * old], 3, xyz + 3 * static_cast<std::size_t>(newId[old]));
        }
      }
    }
  }
  vtkNew<vtkPoints> points;
  points->SetData(coords);
  vtkNew<vtkCellArray> polys;
  polys->SetData(offsets, connectivity);
  output->SetPoints(points);
  output->SetPolys(polys);
}

/// `mayTake`: the mesh is not needed afterwards (see FillFaces).
void CopyFaces(treeremodel::ObjMesh& mesh,
  const std::vector<std::int32_t>& faces,
  bool mayTake,
  vtkPolyData* output)
{
  if (mesh.FaceVertices.size() < static_cast<std::size_t>(std::numeric_limits<std::int32_t>::max()))
  {
    FillFaces<vtkTypeInt32Array>(mesh, faces, mayTake, output);
  }
  else
  {
    FillFaces<vtkTypeInt64Array>(mesh, faces, mayTake, output);
  }
}

vtkNew<vtkIntArray> MakeIntArray(const char* name, vtkIdType size)
{
  vtkNew<vtkIntArray> array;
  array->SetName(name);
  AllocateValues(array.Get(), size);
  return array;
}

/// The biggest output arrays (per face: BranchId, Level, CrossSection; per
/// section: SectionCenter, SectionNormal, SectionWidth), allocated and first
/// touched on a second thread while the tree is built. First touches of
/// fresh memory are what a cold read spends most of its system time on, and
/// most of the tree build runs on one core. Sized for every face being a
/// branch face and a section (sections never outnumber faces); the reader
/// falls back to exact fresh arrays when they do not fit (or would waste
/// much). Unused blocks are freed here; adopted ones by VTK.
class PreparedArrays
{
public:
  enum Block
  {
    BranchIdBlock,
    LevelBlock,
    SectionBlock,
    CenterBlock,
    NormalBlock,
    WidthBlock,
    NumBlocks
  };

  explicit PreparedArrays(std::size_t numFaces)
    : Capacity(numFaces)
  {
    try
    {
      // Not a pool: one background job that overlaps the parse, taken (joined) on first use.
      this->Worker = std::thread([this] { this->Prepare(); });
    }
    catch (const std::system_error&)
    {
      // no thread: the reader allocates as usual
    }
  }
  ~PreparedArrays()
  {
    this->Wait();
    for (void*& p : this->Blocks)
    {
      std::free(p);
    }
  }
  PreparedArrays(const PreparedArrays&) = delete;
  PreparedArrays& operator=(const PreparedArrays&) = delete;

  /// Gives block `b` if it holds `count` values and is not much larger; else null.
  void* Take(Block b, std::size_t count)
  {
    this->Wait();
    if (count > this->Capacity || 2 * count < this->Capacity)
    {
      return nullptr;
    }
    void* p = this->Blocks[b];
    this->Blocks[b] = nullptr;
    return p;
  }

private:
  void Wait()
  {
    if (this->Worker.joinable())
    {
      this->Worker.join();
    }
  }

  void Prepare()
  {
    static const std::size_t valueSize[NumBlocks] = {
      sizeof(int), sizeof(int), sizeof(int), 3 * sizeof(double), 3 * sizeof(double), sizeof(double)
    };
    for (int b = 0; b < NumBlocks; ++b)
    {
      const std::size_t bytes = this->Capacity * valueSize[b];
      auto* p = static_cast<unsigned char*>(treeremodel::AllocateLarge(bytes));
      // One write per 4 KiB page faults it in, here rather than on the critical path.
      for (std::size_t i = 0; p && i < bytes; i += 4096)
      {
        p[i] = 0;
      }
      this->Blocks[b] = p;
    }
  }

  std::size_t Capacity;
  void* Blocks[NumBlocks] = {};
  std::thread Worker;
};

/// Lets `array` own `count` values from `prepared` (or fresh ones) and returns them.
template<typename Array>
typename Array::ValueType* PreparedValues(Array* array,
  PreparedArrays& prepared,
  PreparedArrays::Block block,
  vtkIdType count)
{
  using T = typename Array::ValueType;
  const vtkIdType values = count * array->GetNumberOfComponents();
  if (void* p = prepared.Take(block, static_cast<std::size_t>(count)))
  {
    array->SetArray(static_cast<T*>(p), values, 0, vtkAbstractArray::VTK_DATA_ARRAY_FREE);
    return static_cast<T*>(p);
  }
  return AllocateValues(array, values);
}

/// Port 0's arrays: per face BranchId, Level, CrossSection; per branch BranchName,
/// BranchLevel, BranchPieceParent, BranchSectionOffset (one more: the end); per section
/// SectionCenter, SectionNormal, SectionWidth.
struct BranchArrays
{
  vtkNew<vtkIntArray> BranchId, Level, CrossSection;
  vtkNew<vtkStringArray> BranchName;
  vtkSmartPointer<vtkIntArray> BranchLevel, PieceParent, SectionOffset;
  vtkNew<vtkDoubleArray> SectionCenter, SectionNormal, SectionWidth;
};

/// Names and sizes the arrays, the largest from `prepared`.
void AllocateBranchArrays(BranchArrays& a,
  PreparedArrays& prepared,
  vtkIdType numFaces,
  vtkIdType numBranches,
  vtkIdType numSections)
{
  a.BranchId->SetName(treeremodel::arrays::BranchId);
  a.Level->SetName(treeremodel::arrays::Level);
  a.CrossSection->SetName(treeremodel::arrays::CrossSection);
  PreparedValues(a.BranchId.Get(), prepared, PreparedArrays::BranchIdBlock, numFaces);
  PreparedValues(a.Level.Get(), prepared, PreparedArrays::LevelBlock, numFaces);
  PreparedValues(a.CrossSection.Get(), prepared, PreparedArrays::SectionBlock, numFaces);
  a.BranchName->SetName(treeremodel::arrays::BranchName);
  a.BranchName->SetNumberOfValues(numBranches);
  a.BranchLevel = MakeIntArray(treeremodel::arrays::BranchLevel, numBranches);
  a.PieceParent = MakeIntArray(treeremodel::arrays::BranchPieceParent, numBranches);
  a.SectionOffset = MakeIntArray(treeremodel::arrays::BranchSectionOffset, numBranches + 1);
  a.SectionCenter->SetName(treeremodel::arrays::SectionCenter);
  a.SectionCenter->SetNumberOfComponents(3);
  PreparedValues(a.SectionCenter.Get(), prepared, PreparedArrays::CenterBlock, numSections);
  a.SectionNormal->SetName(treeremodel::arrays::SectionNormal);
  a.SectionNormal->SetNumberOfComponents(3);
  PreparedValues(a.SectionNormal.Get(), prepared, PreparedArrays::NormalBlock, numSections);
  a.SectionWidth->SetName(treeremodel::arrays::SectionWidth);
  PreparedValues(a.SectionWidth.Get(), prepared, PreparedArrays::WidthBlock, numSections);
}

/// Writes every branch's sections and faces into the arrays.
void FillBranchArrays(const treeremodel::XfrogTree& tree, BranchArrays& a)
{
  const auto numBranches = static_cast<vtkIdType>(tree.Branches.size());
  // Raw pointers: the per-value setters cost more than the work here.
  int* branchIdOut = a.BranchId->GetPointer(0);
  int* levelOut = a.Level->GetPointer(0);
  int* sectionOut = a.CrossSection->GetPointer(0);
  double* centerOut = a.SectionCenter->GetPointer(0);
  double* normalOut = a.SectionNormal->GetPointer(0);
  double* widthOut = a.SectionWidth->GetPointer(0);
  int* offsetOut = a.SectionOffset->GetPointer(0);
  int section = 0;
  for (vtkIdType b = 0; b < numBranches; ++b)
  {
    offsetOut[b] = section;
    section += static_cast<int>(tree.Branches[b].Sections.size());
  }
  offsetOut[numBranches] = section;
  auto fill = [&](vtkIdType first, vtkIdType last)
  {
    for (vtkIdType b = first; b < last; ++b)
    {
      const auto& branch = tree.Branches[b];
      for (std::size_t s = 0; s < branch.Sections.size(); ++s)
      {
        const auto& cs = branch.Sections[s];
        const std::size_t t = static_cast<std::size_t>(offsetOut[b]) + s;
        centerOut[3 * t] = cs.Center.x;
        centerOut[3 * t + 1] = cs.Center.y;
        centerOut[3 * t + 2] = cs.Center.z;
        normalOut[3 * t] = cs.Normal.x;
        normalOut[3 * t + 1] = cs.Normal.y;
        normalOut[3 * t + 2] = cs.Normal.z;
        widthOut[t] = cs.Width;
        std::fill_n(branchIdOut + cs.FaceBegin, cs.FaceCount, static_cast<int>(b));
        std::fill_n(levelOut + cs.FaceBegin, cs.FaceCount, branch.Level);
        std::fill_n(sectionOut + cs.FaceBegin, cs.FaceCount, static_cast<int>(s));
      }
    }
  };
  // The second half of the branches (by sections) on a second thread: this
  // is memory-bound work (and first touches, where the arrays could not be
  // prepared). Small trees are not worth a thread.
  const vtkIdType half = section < (1 << 16)
    ? numBranches
    : static_cast<vtkIdType>(
        std::upper_bound(offsetOut, offsetOut + numBranches, section / 2) - offsetOut);
  treeremodel::RunBoth(
    half < numBranches, [&] { fill(0, half); }, [&] { fill(half, numBranches); });
  for (vtkIdType b = 0; b < numBranches; ++b)
  {
    a.BranchName->SetValue(b, tree.Branches[b].Name);
    a.BranchLevel->SetValue(b, tree.Branches[b].Level);
    a.PieceParent->SetValue(b, tree.Branches[b].Parent);
  }
}

/// Hands the arrays to port 0: the per-face ones as cell data (Level active), the
/// tables and LevelNames as field data.
void AddBranchArrays(BranchArrays& a,
  const std::vector<std::string>& levelNames,
  vtkPolyData* branches)
{
  branches->GetCellData()->AddArray(a.BranchId);
  branches->GetCellData()->AddArray(a.Level);
  branches->GetCellData()->AddArray(a.CrossSection);
  branches->GetCellData()->SetActiveScalars(treeremodel::arrays::Level);

  vtkNew<vtkStringArray> names;
  names->SetName(treeremodel::arrays::LevelNames);
  for (const auto& name : levelNames)
  {
    names->InsertNextValue(name);
  }
  vtkFieldData* fd = branches->GetFieldData();
  fd->AddArray(a.BranchName);
  fd->AddArray(a.BranchLevel);
  fd->AddArray(a.PieceParent);
  fd->AddArray(names);
  fd->AddArray(a.SectionOffset);
  fd->AddArray(a.SectionCenter);
  fd->AddArray(a.SectionWidth);
  fd->AddArray(a.SectionNormal);
}

/// Port 1: the leaves and other non-branch faces with their LeafId and BranchId;
/// returns the number of leaves.
vtkIdType WriteLeaves(treeremodel::ObjMesh& mesh,
  const treeremodel::XfrogTree& tree,
  vtkPolyData* leaves)
{
  if (tree.LeafFaces.empty())
  {
    return 0;
  }
  CopyFaces(mesh, tree.LeafFaces, true, leaves);
  const auto numLeafFaces = static_cast<vtkIdType>(tree.LeafFaces.size());
  auto leafId = MakeIntArray(treeremodel::arrays::LeafId, numLeafFaces);
  auto leafBranch = MakeIntArray(treeremodel::arrays::BranchId, numLeafFaces);
  std::copy(tree.LeafId.begin(), tree.LeafId.end(), leafId->GetPointer(0));
  std::copy(tree.LeafBranch.begin(), tree.LeafBranch.end(), leafBranch->GetPointer(0));
  const std::int32_t maxLeaf = *std::max_element(tree.LeafId.begin(), tree.LeafId.end());
  leaves->GetCellData()->AddArray(leafId);
  leaves->GetCellData()->AddArray(leafBranch);
  return maxLeaf + 1;
}
} // namespace

//------------------------------------------------------------------------------
vtkXfrogReader::vtkXfrogReader()
{
  this->SetNumberOfInputPorts(0);
  this->SetNumberOfOutputPorts(2);
  this->SetLeafPatterns("leaf,leaves,needle,flower,blossom,frond,foliage");
}

//------------------------------------------------------------------------------
vtkXfrogReader::~vtkXfrogReader()
{
  this->SetFileName(nullptr);
  this->SetLevelNames(nullptr);
  this->SetLeafPatterns(nullptr);
}

//------------------------------------------------------------------------------
int vtkXfrogReader::GetNumberOfLevels() const
{
  return static_cast<int>(this->FoundLevelNames.size());
}

//------------------------------------------------------------------------------
const char* vtkXfrogReader::GetLevelName(int level) const
{
  if (level < 0 || level >= this->GetNumberOfLevels())
  {
    return nullptr;
  }
  return this->FoundLevelNames[level].c_str();
}

//------------------------------------------------------------------------------
int vtkXfrogReader::RequestData(vtkInformation*,
  vtkInformationVector**,
  vtkInformationVector* outputVector)
{
  vtkPolyData* branches = vtkPolyData::GetData(outputVector, 0);
  vtkPolyData* leaves = vtkPolyData::GetData(outputVector, 1);
  branches->Initialize();
  leaves->Initialize();
  this->FoundLevelNames.clear();
  this->Warnings.clear();
  this->NumberOfBranches = this->NumberOfCrossSections = this->NumberOfLeaves = 0;

  if (!this->FileName || !*this->FileName)
  {
    vtkErrorMacro(<< "No FileName was set.");
    return 0;
  }
  const auto start = std::chrono::steady_clock::now();

  treeremodel::ObjMesh mesh;
  std::string error;
  treeremodel::ObjParseOptions parseOptions;
  parseOptions.NumThreads = this->NumberOfThreads;
  treeremodel::WorkControl parseControl = treeremodel::AlgorithmWorkControl(this, 0.0, 0.5);
  parseOptions.Control = &parseControl;
  if (!treeremodel::ParseObjFile(this->FileName, mesh, error, parseOptions))
  {
    vtkErrorMacro(<< error);
    return 0;
  }

  PreparedArrays prepared(mesh.NumFaces());
  treeremodel::XfrogTreeOptions treeOptions;
  treeOptions.LevelNames = SplitList(this->LevelNames);
  treeOptions.LeafPatterns = SplitList(this->LeafPatterns);
  treeremodel::WorkControl treeControl = treeremodel::AlgorithmWorkControl(this, 0.5, 0.7);
  treeOptions.Control = &treeControl;
  treeremodel::XfrogTree tree;
  if (!treeremodel::BuildXfrogTree(mesh, this->FileName, treeOptions, tree, error))
  {
    vtkErrorMacro(<< error);
    return 0;
  }
  // Not needed for the output: free them before it is built (lower peak).
  treeremodel::LargeVector<std::int64_t>().swap(mesh.FaceLine);
  treeremodel::LargeVector<std::int32_t>().swap(mesh.FaceGroup);
  treeremodel::LargeVector<std::int32_t>().swap(mesh.FaceSmoothing);

  // Port 0: branch faces in branch order, then cross-section order (the
  // order of tree.SectionFaces).
  vtkIdType numSections = 0;
  for (const auto& branch : tree.Branches)
  {
    numSections += static_cast<vtkIdType>(branch.Sections.size());
  }
  CopyFaces(mesh, tree.SectionFaces, tree.LeafFaces.empty(), branches);
  const auto numBranches = static_cast<vtkIdType>(tree.Branches.size());
  BranchArrays arrays;
  AllocateBranchArrays(
    arrays, prepared, static_cast<vtkIdType>(tree.SectionFaces.size()), numBranches, numSections);
  FillBranchArrays(tree, arrays);
  AddBranchArrays(arrays, tree.LevelNames, branches);
  this->UpdateProgress(0.9);
  if (treeremodel::ReportAborted(this, this->FileName, branches))
  {
    return 0;
  }

  // Port 1: leaves and other non-branch geometry.
  this->NumberOfLeaves = WriteLeaves(mesh, tree, leaves);

  this->FoundLevelNames = tree.LevelNames;
  this->Warnings = tree.Warnings;
  for (const auto& warning : this->Warnings)
  {
    vtkWarningMacro(<< warning);
  }
  this->LevelsWereInferred = tree.LevelsInferred;
  this->NumberOfBranches = numBranches;
  this->NumberOfCrossSections = numSections;
  this->ReadTime = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  this->UpdateProgress(1.0);
  return 1;
}

//------------------------------------------------------------------------------
void vtkXfrogReader::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "FileName: " << (this->FileName ? this->FileName : "(none)") << "\n";
  os << indent << "LevelNames: " << (this->LevelNames ? this->LevelNames : "(inferred)") << "\n";
  os << indent << "LeafPatterns: " << (this->LeafPatterns ? this->LeafPatterns : "") << "\n";
  os << indent << "NumberOfThreads: " << this->NumberOfThreads << "\n";
  os << indent << "NumberOfBranches: " << this->NumberOfBranches << "\n";
  os << indent << "NumberOfCrossSections: " << this->NumberOfCrossSections << "\n";
  os << indent << "NumberOfLeaves: " << this->NumberOfLeaves << "\n";
}
