// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file FuzzTreeVtp.h
 * @brief The `.vtp` fuzzers' bodies (issue 14), shared by the libFuzzer targets (fuzz_vtp.cxx,
 * fuzz_vtp_xml.cxx) and the main suite's replay (Testing/Cxx/TestFuzzVtpRegressions.cxx).
 * Unlike FuzzTargets.h these need VTK and the filters.
 *
 * FuzzTreeVtp: the bytes are a program that corrupts a real remodelled tree (one of a few
 * small generated trees remodelled once, at the first input): byte 0 picks the tree and
 * the consumers' options, then each op sets, fills, shifts or copies values of any array
 * (points, cell offsets and connectivity, every point, cell and field array), resizes,
 * reshapes, retypes, renames, removes or adds arrays, makes another array the active
 * texture coordinates or normals, adds cells, swaps the cell storage between 32 and 64
 * bits, or links two bones (parent cycles). Values come from the sizes that matter (points,
 * cells, bones, face-bone entries, each -1..+2), NaN, infinities, huge and raw numbers.
 *
 * FuzzTreeVtpXml: the bytes are a .vtp file, read from memory by vtkXMLPolyDataReader
 * after CheckVtpStructure, as the CLI reads one (inputs it refuses go no further).
 *
 * Both then run what `render`, `animate` and vtkTreeRefinement run, without GL: the input
 * check (ValidateRemodelledTree, every part alone and each consumer's set), vtkTreeRefinement,
 * vtkWindAnimator (three frames) and vtkSkinDeformer on its output, vtkSkinDeformer on the
 * input, and (where linked, TREEREMODEL_FUZZ_MAPPER) vtkTreeTessellationMapper's bounds, which
 * check the input before reading its cells. The mapper's table packing needs a GL context and
 * is not reached. Aborts on a broken invariant: a refusal without a message, a failed filter
 * without an error, a check that refuses a part of what it accepts whole, an output whose
 * cells or bone poses do not match.
 */
#ifndef treeremodel_FuzzTreeVtp_h
#define treeremodel_FuzzTreeVtp_h

#include "TreeDataValidation.h"
#include "TreeFaceBones.h"
#include "TreeGenerator.h"

#include "vtkAlgorithm.h"
#include "vtkBitArray.h"
#include "vtkCellArray.h"
#include "vtkCellData.h"
#include "vtkCharArray.h"
#include "vtkCommand.h"
#include "vtkDataArray.h"
#include "vtkDoubleArray.h"
#include "vtkExecutive.h"
#include "vtkFieldData.h"
#include "vtkFloatArray.h"
#include "vtkIdTypeArray.h"
#include "vtkImageData.h"
#include "vtkIntArray.h"
#include "vtkLogger.h"
#include "vtkLongLongArray.h"
#include "vtkNew.h"
#include "vtkOutputWindow.h"
#include "vtkPointData.h"
#include "vtkPoints.h"
#include "vtkPolyData.h"
#include "vtkShortArray.h"
#include "vtkSkinDeformer.h"
#include "vtkSmartPointer.h"
#include "vtkStringArray.h"
#include "vtkTreeRefinement.h"
#include "vtkTreeRemodeler.h"
#include "vtkUnsignedCharArray.h"
#include "vtkUnsignedIntArray.h"
#include "vtkUnsignedLongLongArray.h"
#include "vtkWindAnimator.h"
#include "vtkXMLPolyDataReader.h"
#include "vtkXMLPolyDataWriter.h"
#include "vtkXfrogReader.h"
#ifdef TREEREMODEL_FUZZ_MAPPER
#include "vtkTreeTessellationMapper.h"
#endif

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iterator>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <unistd.h>

namespace treeremodel
{
namespace fuzz
{
[[noreturn]] inline void VtpFail(const std::string& what)
{
  std::fprintf(stderr, "fuzz_vtp: %s\n", what.c_str());
  std::abort();
}

// Messages of objects without an observer (the XML parser's) would flood the log.
class SilentOutputWindow : public vtkOutputWindow
{
public:
  static SilentOutputWindow* New() { return new SilentOutputWindow; }
  void DisplayText(const char*) override {}
  void DisplayErrorText(const char*) override {}
  void DisplayWarningText(const char*) override {}
  void DisplayGenericWarningText(const char*) override {}
  void DisplayDebugText(const char*) override {}
};

inline void SilenceVTK()
{
  static const bool done = []
  {
    if (!std::getenv("FUZZ_VTP_VERBOSE"))
    {
      vtkNew<SilentOutputWindow> silent;
      vtkOutputWindow::SetInstance(silent);
      vtkLogger::SetStderrVerbosity(vtkLogger::VERBOSITY_OFF);
    }
    return true;
  }();
  (void)done;
}

class ErrorCounter : public vtkCommand
{
public:
  static ErrorCounter* New() { return new ErrorCounter; }
  void Execute(vtkObject*, unsigned long, void* data) override
  {
    ++this->Errors;
    if (data && this->Text.empty())
    {
      this->Text = static_cast<const char*>(data);
    }
  }
  int Errors = 0;
  std::string Text;
};

/// Updates `algorithm` (an observer takes its errors and its executive's); returns whether
/// it succeeded. A failure must say why.
inline bool UpdateChecked(vtkAlgorithm* algorithm, const char* name, std::string* errors = nullptr)
{
  vtkNew<ErrorCounter> counter;
  const auto e = algorithm->AddObserver(vtkCommand::ErrorEvent, counter);
  const auto w = algorithm->AddObserver(vtkCommand::WarningEvent, counter);
  vtkExecutive* executive = algorithm->GetExecutive();
  const auto x = executive->AddObserver(vtkCommand::ErrorEvent, counter);
  const int ok = executive->Update();
  algorithm->RemoveObserver(e);
  algorithm->RemoveObserver(w);
  executive->RemoveObserver(x);
  if (!ok && counter->Errors == 0)
  {
    VtpFail(std::string(name) + " failed without an error");
  }
  if (errors)
  {
    *errors = counter->Text;
  }
  return ok != 0;
}

//------------------------------------------------------------------------------
// The trees the programs corrupt, remodelled once.
inline vtkSmartPointer<vtkPolyData> RemodelGenerated(const TreeGeneratorOptions& options, int port)
{
  const GeneratedTree tree = GenerateTree(options);
  const std::filesystem::path path = std::filesystem::temp_directory_path() /
    ("treeremodel-fuzz-vtp-" + std::to_string(::getpid()) + ".obj");
  std::string error;
  if (!WriteXfrogObjFile(tree, options, path.string(), error))
  {
    VtpFail("cannot write the base tree: " + error);
  }
  vtkNew<vtkXfrogReader> reader;
  reader->SetFileName(path.string().c_str());
  reader->SetNumberOfThreads(1);
  vtkNew<vtkTreeRemodeler> remodeler;
  remodeler->SetInputConnection(reader->GetOutputPort());
  const bool ok = UpdateChecked(remodeler, "the base tree's remodel", &error);
  std::filesystem::remove(path);
  if (!ok)
  {
    VtpFail("the base tree does not remodel: " + error);
  }
  auto out = vtkSmartPointer<vtkPolyData>::New();
  out->DeepCopy(remodeler->GetOutput(port));
  return out;
}

/// 0: a two-level tree of quads; 1: a three-level tree of 6-vertex tubes, with its per-face
/// bone lists stored; 2: tree 0 posed
/// by the wind (with BonePose); 3: tree 0's skeleton (lines: not a mesh at all).
inline const std::vector<vtkSmartPointer<vtkPolyData>>& BaseTrees()
{
  static const std::vector<vtkSmartPointer<vtkPolyData>> trees = []
  {
    SilenceVTK();
    TreeGeneratorOptions small;
    small.Levels = 2;
    small.ChildrenPerBranch = { 2, 1 };
    small.SectionsPerBranch = 3;
    small.Seed = 1;
    TreeGeneratorOptions tubes;
    tubes.Levels = 3;
    tubes.ChildrenPerBranch = { 2, 1, 1 };
    tubes.SectionsPerBranch = 3;
    tubes.Layout = SectionLayout::Tube;
    tubes.RingVertices = 6;
    tubes.Seed = 2;
    std::vector<vtkSmartPointer<vtkPolyData>> t;
    t.push_back(RemodelGenerated(small, 0));
    t.push_back(RemodelGenerated(tubes, 0));
    // This one stores its per-face bone lists, as files written before they were derived do:
    // both ways the readers get them are fuzzed.
    treeremodel::AddFaceBones(t[1], treeremodel::DeriveFaceBones(t[1]));
    vtkNew<vtkWindAnimator> wind;
    wind->SetInputData(t[0]);
    wind->SetWindStrength(2.0);
    wind->SetTime(0.7);
    if (!UpdateChecked(wind, "the base tree's wind"))
    {
      VtpFail("the base tree does not pose");
    }
    auto posed = vtkSmartPointer<vtkPolyData>::New();
    posed->DeepCopy(wind->GetOutput());
    t.push_back(posed);
    t.push_back(RemodelGenerated(small, 1));
    return t;
  }();
  return trees;
}

//------------------------------------------------------------------------------
class FuzzBytes
{
public:
  FuzzBytes(const std::uint8_t* data, std::size_t size)
    : Data(data)
    , Size(size)
  {
  }
  bool Done() const { return this->At >= this->Size; }
  std::uint8_t U8() { return this->At < this->Size ? this->Data[this->At++] : 0; }
  std::uint16_t U16() { return static_cast<std::uint16_t>(this->U8() | (this->U8() << 8)); }
  std::uint32_t U32() { return this->U16() | (static_cast<std::uint32_t>(this->U16()) << 16); }
  std::uint64_t U64() { return this->U32() | (static_cast<std::uint64_t>(this->U32()) << 32); }

private:
  const std::uint8_t* Data;
  std::size_t Size;
  std::size_t At = 0;
};

// The arrays a program can reach: the points, each cell array's offsets and connectivity,
// then every point, cell and field array.
struct ArraySlot
{
  vtkDataArray* Array = nullptr;
  vtkFieldData* Owner = nullptr; // nullptr: the points or a cell array
  int Index = -1;                // in Owner
  vtkCellArray* Cells = nullptr;
};

inline std::vector<ArraySlot> ArraySlots(vtkPolyData* mesh)
{
  std::vector<ArraySlot> slots;
  if (vtkPoints* points = mesh->GetPoints())
  {
    slots.push_back({ points->GetData(), nullptr, -1, nullptr });
  }
  for (vtkCellArray* cells :
    { mesh->GetVerts(), mesh->GetLines(), mesh->GetPolys(), mesh->GetStrips() })
  {
    if (cells)
    {
      slots.push_back({ cells->GetOffsetsArray(), nullptr, -1, cells });
      slots.push_back({ cells->GetConnectivityArray(), nullptr, -1, cells });
    }
  }
  for (vtkFieldData* data : { static_cast<vtkFieldData*>(mesh->GetPointData()),
         static_cast<vtkFieldData*>(mesh->GetCellData()),
         mesh->GetFieldData() })
  {
    for (int i = 0; data && i < data->GetNumberOfArrays(); ++i)
    {
      if (vtkDataArray* a = data->GetArray(i))
      {
        slots.push_back({ a, data, i, nullptr });
      }
    }
  }
  return slots;
}

// Every array name of the contract, and a few of the arrays' neighbours.
inline const std::vector<const char*>& TreeArrayNames()
{
  static const std::vector<const char*> names = { "FaceArea",
    "Level",
    "FaceBoneOffset",
    "FaceBoneCount",
    "FaceBones",
    "FaceBoneWeights",
    "BoneIds",
    "BoneWeights",
    "BoneStart",
    "BoneEnd",
    "BoneArcLength",
    "BoneLevel",
    "BoneBranchLength",
    "BoneBranchRootWidth",
    "BoneParent",
    "BoneBranch",
    "BonePose",
    "TextureCoordinates",
    "Normals",
    "BranchId" };
  return names;
}

inline vtkIdType FieldTuples(vtkPolyData* mesh, const char* name)
{
  vtkDataArray* a = mesh->GetFieldData() ? mesh->GetFieldData()->GetArray(name) : nullptr;
  return a ? a->GetNumberOfTuples() : 0;
}

// A value that matters here: a size of the mesh (-1..+2), a special number or raw bytes.
inline double FuzzValue(FuzzBytes& in, vtkPolyData* mesh)
{
  const std::uint8_t m = in.U8();
  const double delta = static_cast<double>((m >> 4) & 3) - 1.0;
  switch (m & 15)
  {
    case 0:
      return 0.0;
    case 1:
      return -1.0;
    case 2:
      return 1.0 + delta;
    case 3:
      return std::numeric_limits<double>::quiet_NaN();
    case 4:
      return (m & 16) ? -std::numeric_limits<double>::infinity()
                      : std::numeric_limits<double>::infinity();
    case 5:
      return static_cast<double>(mesh->GetNumberOfPoints()) + delta;
    case 6:
      return static_cast<double>(mesh->GetNumberOfCells()) + delta;
    case 7:
      return static_cast<double>(FieldTuples(mesh, "BoneStart")) + delta;
    case 8:
      return static_cast<double>(FieldTuples(mesh, "FaceBones")) + delta;
    case 9:
      return static_cast<double>(static_cast<std::int16_t>(in.U16()));
    case 10:
    {
      const std::uint32_t bits = in.U32();
      float f;
      std::memcpy(&f, &bits, sizeof f);
      return f;
    }
    case 11:
    {
      const std::uint64_t bits = in.U64();
      double d;
      std::memcpy(&d, &bits, sizeof d);
      return d;
    }
    case 12:
    {
      static const double huge[] = {
        1e6, 1e30, 3.5e38, 1e300, -1e300, 2147483648.0, -2147483649.0, 9.3e18
      };
      return huge[(m >> 4) & 7];
    }
    case 13:
      return 0.5 * ((m & 16) ? -1.0 : 1.0);
    case 14:
      return static_cast<double>(in.U8()) * 0.25;
    default:
      return static_cast<double>(in.U16() % 64);
  }
}

// A tuple count: the array's own, a size of the mesh (-1..+2), or small.
inline vtkIdType FuzzCount(FuzzBytes& in, vtkPolyData* mesh, vtkIdType own)
{
  const std::uint8_t m = in.U8();
  const vtkIdType delta = static_cast<vtkIdType>((m >> 4) & 3) - 1;
  vtkIdType n = 0;
  switch (m & 7)
  {
    case 0:
      n = own + delta;
      break;
    case 1:
      n = mesh->GetNumberOfPoints() + delta;
      break;
    case 2:
      n = mesh->GetNumberOfCells() + delta;
      break;
    case 3:
      n = FieldTuples(mesh, "BoneStart") + delta;
      break;
    case 4:
      n = FieldTuples(mesh, "FaceBones") + delta;
      break;
    case 5:
      n = 0;
      break;
    case 6:
      n = 2 * own;
      break;
    default:
      n = in.U8();
      break;
  }
  return std::max<vtkIdType>(0, std::min<vtkIdType>(n, 1 << 16)); // room for the pose too
}

inline vtkSmartPointer<vtkDataArray> NewArrayOfType(std::uint8_t type)
{
  switch (type % 11)
  {
    case 9:
      return vtkSmartPointer<vtkBitArray>::New();
    case 10:
      return vtkSmartPointer<vtkUnsignedLongLongArray>::New();
    case 0:
      return vtkSmartPointer<vtkFloatArray>::New();
    case 1:
      return vtkSmartPointer<vtkDoubleArray>::New();
    case 2:
      return vtkSmartPointer<vtkIntArray>::New();
    case 3:
      return vtkSmartPointer<vtkIdTypeArray>::New();
    case 4:
      return vtkSmartPointer<vtkCharArray>::New();
    case 5:
      return vtkSmartPointer<vtkUnsignedCharArray>::New();
    case 6:
      return vtkSmartPointer<vtkShortArray>::New();
    case 7:
      return vtkSmartPointer<vtkLongLongArray>::New();
    default:
      return vtkSmartPointer<vtkUnsignedIntArray>::New();
  }
}

// Puts `array` where `slot`'s array was (same name, same active role).
inline void ReplaceArray(vtkPolyData* mesh, const ArraySlot& slot, vtkDataArray* array)
{
  if (!slot.Owner)
  {
    if (!slot.Cells && mesh->GetPoints() && array->GetNumberOfComponents() == 3)
    {
      mesh->GetPoints()->SetData(array);
    }
    return; // cell arrays keep their own type
  }
  array->SetName(slot.Array->GetName());
  vtkPointData* pd = mesh->GetPointData();
  const bool tcoords = slot.Owner == pd && pd->GetTCoords() == slot.Array;
  const bool normals = slot.Owner == pd && pd->GetNormals() == slot.Array;
  vtkSmartPointer<vtkDataArray> keep = slot.Array; // the slot's pointer stays valid
  slot.Owner->RemoveArray(slot.Index);
  slot.Owner->AddArray(array);
  if (tcoords)
  {
    pd->SetTCoords(array);
  }
  if (normals)
  {
    pd->SetNormals(array);
  }
}

// A copy of `from` as `to` (any type), with `components` per tuple, the values in order.
inline void CopyValues(vtkDataArray* from, vtkDataArray* to, int components)
{
  const vtkIdType values = from->GetNumberOfValues();
  to->SetNumberOfComponents(components);
  to->SetNumberOfTuples(values / components);
  const int fromComponents = from->GetNumberOfComponents();
  for (vtkIdType v = 0; v < to->GetNumberOfValues(); ++v)
  {
    to->SetComponent(v / components,
      static_cast<int>(v % components),
      from->GetComponent(v / fromComponents, static_cast<int>(v % fromComponents)));
  }
}

inline void ApplyOp(FuzzBytes& in, vtkPolyData* mesh)
{
  const std::uint8_t op = in.U8() % 16;
  const std::vector<ArraySlot> slots = ArraySlots(mesh);
  // The array: by contract name (high bit), else by position.
  auto pick = [&]() -> const ArraySlot*
  {
    const std::uint8_t which = in.U8();
    if (slots.empty())
    {
      return nullptr;
    }
    if (which & 128)
    {
      const char* name = TreeArrayNames()[(which & 127) % TreeArrayNames().size()];
      for (const ArraySlot& s : slots)
      {
        if (s.Array->GetName() && std::strcmp(s.Array->GetName(), name) == 0)
        {
          return &s;
        }
      }
    }
    return &slots[which % slots.size()];
  };
  auto tupleOf = [&](vtkDataArray* a) -> vtkIdType
  {
    const vtkIdType n = a->GetNumberOfTuples();
    const std::uint16_t t = in.U16();
    if (n <= 0)
    {
      return -1;
    }
    // low values count from the start, high ones from the end
    return (t & 0x8000) ? n - 1 - (t & 0x7FFF) % n : t % n;
  };
  switch (op)
  {
    case 0: // one value
    case 1:
    {
      const ArraySlot* s = pick();
      if (!s)
      {
        return;
      }
      const vtkIdType t = tupleOf(s->Array);
      const int c = in.U8() % std::max(1, s->Array->GetNumberOfComponents());
      const double v = FuzzValue(in, mesh);
      if (t >= 0)
      {
        s->Array->SetComponent(t, c, v);
        s->Array->Modified();
      }
      return;
    }
    case 2: // every value of one component
    {
      const ArraySlot* s = pick();
      if (!s)
      {
        return;
      }
      const int c = in.U8() % std::max(1, s->Array->GetNumberOfComponents());
      const double v = FuzzValue(in, mesh);
      for (vtkIdType t = 0; t < s->Array->GetNumberOfTuples(); ++t)
      {
        s->Array->SetComponent(t, c, v);
      }
      s->Array->Modified();
      return;
    }
    case 3: // the tuple count (new tuples copy the last one, or 0)
    {
      const ArraySlot* s = pick();
      if (!s)
      {
        return;
      }
      vtkDataArray* a = s->Array;
      const vtkIdType old = a->GetNumberOfTuples();
      const vtkIdType n = FuzzCount(in, mesh, old);
      if (n > old)
      {
        a->Resize(n); // SetNumberOfTuples alone reallocates without copying: garbage
      }
      if (!s->Owner && !s->Cells)
      {
        mesh->GetPoints()->SetNumberOfPoints(n);
      }
      else
      {
        a->SetNumberOfTuples(n);
      }
      for (vtkIdType t = old; t < n; ++t)
      {
        for (int c = 0; c < a->GetNumberOfComponents(); ++c)
        {
          a->SetComponent(t, c, old > 0 ? a->GetComponent(old - 1, c) : 0.0);
        }
      }
      a->Modified();
      return;
    }
    case 4: // the component count, the values kept in order
    case 5: // the type
    {
      const ArraySlot* s = pick();
      if (!s)
      {
        return;
      }
      const std::uint8_t arg = in.U8();
      const int components = op == 4 ? 1 + arg % 17 : s->Array->GetNumberOfComponents();
      vtkSmartPointer<vtkDataArray> to = NewArrayOfType(
        op == 5 ? arg : static_cast<std::uint8_t>(s->Array->GetDataType() == VTK_DOUBLE));
      CopyValues(s->Array, to, components);
      ReplaceArray(mesh, *s, to);
      return;
    }
    case 6: // removed
    {
      const ArraySlot* s = pick();
      if (!s)
      {
        return;
      }
      if (s->Owner)
      {
        s->Owner->RemoveArray(s->Index);
      }
      else if (!s->Cells)
      {
        mesh->SetPoints(nullptr);
      }
      else
      {
        s->Cells->Initialize();
      }
      return;
    }
    case 7: // renamed to a contract name
    {
      const ArraySlot* s = pick();
      const char* name = TreeArrayNames()[in.U8() % TreeArrayNames().size()];
      if (s && s->Owner)
      {
        s->Array->SetName(name);
      }
      return;
    }
    case 8: // a new array of a contract name, anywhere
    {
      const std::uint8_t where = in.U8();
      const char* name = TreeArrayNames()[in.U8() % TreeArrayNames().size()];
      vtkSmartPointer<vtkDataArray> a = NewArrayOfType(in.U8());
      a->SetName(name);
      a->SetNumberOfComponents(1 + in.U8() % 16);
      const vtkIdType n = FuzzCount(in, mesh, 0);
      a->SetNumberOfTuples(n);
      const double v = FuzzValue(in, mesh);
      for (vtkIdType i = 0; i < a->GetNumberOfValues(); ++i)
      {
        a->SetComponent(i / a->GetNumberOfComponents(),
          static_cast<int>(i % a->GetNumberOfComponents()),
          (where & 4) ? v : static_cast<double>(i % 7));
      }
      vtkFieldData* data = (where & 3) == 0 ? static_cast<vtkFieldData*>(mesh->GetPointData())
        : (where & 3) == 1                  ? static_cast<vtkFieldData*>(mesh->GetCellData())
                                            : mesh->GetFieldData();
      if (where & 8)
      {
        // not a vtkDataArray: GetArray does not see it, the sizes check does
        vtkNew<vtkStringArray> text;
        text->SetName(name);
        text->SetNumberOfValues(n);
        data->AddArray(text);
        return;
      }
      data->AddArray(a);
      return;
    }
    case 9: // another point array as the texture coordinates or the normals
    {
      vtkPointData* pd = mesh->GetPointData();
      const std::uint8_t arg = in.U8();
      vtkDataArray* a = pd->GetNumberOfArrays() > 0
        ? pd->GetArray(static_cast<int>((arg >> 2) % pd->GetNumberOfArrays()))
        : nullptr;
      if (arg & 2)
      {
        pd->SetActiveAttribute(
          -1, (arg & 1) ? vtkDataSetAttributes::NORMALS : vtkDataSetAttributes::TCOORDS);
      }
      else if (a && (arg & 1))
      {
        pd->SetNormals(a); // refused by VTK unless 3 components
      }
      else if (a)
      {
        pd->SetTCoords(a); // refused by VTK beyond 3 components
      }
      return;
    }
    case 10: // a cell of 0 to 6 points in any cell array
    {
      const std::uint8_t arg = in.U8();
      vtkCellArray* cells = (arg & 3) == 0 ? mesh->GetVerts()
        : (arg & 3) == 1                   ? mesh->GetLines()
        : (arg & 3) == 2                   ? mesh->GetPolys()
                                           : mesh->GetStrips();
      if (!cells)
      {
        return;
      }
      const int n = (arg >> 2) % 7;
      std::vector<vtkIdType> ids(static_cast<std::size_t>(n));
      for (vtkIdType& id : ids)
      {
        const double v = FuzzValue(in, mesh);
        id = std::isfinite(v) && std::fabs(v) < 9e18 ? static_cast<vtkIdType>(v) : -1;
      }
      cells->InsertNextCell(n, ids.data());
      return;
    }
    case 11: // the cell storage, 32 or 64 bits
    {
      const std::uint8_t arg = in.U8();
      vtkCellArray* cells = (arg & 3) == 0 ? mesh->GetVerts()
        : (arg & 3) == 1                   ? mesh->GetLines()
        : (arg & 3) == 2                   ? mesh->GetPolys()
                                           : mesh->GetStrips();
      if (!cells)
      {
        return;
      }
      // a conversion narrows the ids: only when they fit (VTK does not check)
      bool fits = true;
      vtkDataArray* ids = cells->GetConnectivityArray();
      vtkDataArray* offsets = cells->GetOffsetsArray();
      for (vtkDataArray* a : { ids, offsets })
      {
        for (vtkIdType v = 0; fits && a && v < a->GetNumberOfValues(); ++v)
        {
          const double x = a->GetComponent(v, 0);
          fits = x >= INT32_MIN && x <= INT32_MAX;
        }
      }
      if (arg & 4)
      {
        cells->ConvertTo64BitStorage();
      }
      else if (fits)
      {
        cells->ConvertTo32BitStorage();
      }
      return;
    }
    case 12: // one tuple copied onto another
    {
      const ArraySlot* s = pick();
      if (!s)
      {
        return;
      }
      const vtkIdType from = tupleOf(s->Array), to = tupleOf(s->Array);
      if (from >= 0 && to >= 0)
      {
        for (int c = 0; c < s->Array->GetNumberOfComponents(); ++c)
        {
          s->Array->SetComponent(to, c, s->Array->GetComponent(from, c));
        }
        s->Array->Modified();
      }
      return;
    }
    case 13: // bone a's parent is bone b (cycles)
    {
      vtkDataArray* parent = mesh->GetFieldData()->GetArray("BoneParent");
      const std::uint16_t a = in.U16(), b = in.U16();
      if (parent && parent->GetNumberOfTuples() > 0 && parent->GetNumberOfComponents() > 0)
      {
        const vtkIdType n = parent->GetNumberOfTuples();
        parent->SetComponent(a % n, 0, static_cast<double>(b % n));
        parent->Modified();
      }
      return;
    }
    case 14: // a value added to one component of every tuple
    {
      const ArraySlot* s = pick();
      if (!s)
      {
        return;
      }
      const int c = in.U8() % std::max(1, s->Array->GetNumberOfComponents());
      const double v = FuzzValue(in, mesh);
      for (vtkIdType t = 0; t < s->Array->GetNumberOfTuples(); ++t)
      {
        s->Array->SetComponent(t, c, s->Array->GetComponent(t, c) + v);
      }
      s->Array->Modified();
      return;
    }
    default: // the last cell of a cell array dropped (offsets shortened)
    {
      const std::uint8_t arg = in.U8();
      vtkCellArray* cells = (arg & 3) == 0 ? mesh->GetVerts()
        : (arg & 3) == 1                   ? mesh->GetLines()
        : (arg & 3) == 2                   ? mesh->GetPolys()
                                           : mesh->GetStrips();
      vtkDataArray* offsets = cells ? cells->GetOffsetsArray() : nullptr;
      if (offsets && offsets->GetNumberOfTuples() > 0)
      {
        offsets->SetNumberOfTuples(offsets->GetNumberOfTuples() - 1);
        offsets->Modified();
      }
      return;
    }
  }
}

//------------------------------------------------------------------------------
// What vtkTreeRefinement, vtkSkinDeformer, vtkWindAnimator and the mapper check.
constexpr unsigned RefinementParts = TreePoints | TreeTriangles | TreeAttributeSizes |
  TreeFaceBones | TreeBoneShape | TreeTextureCoordinates | TreeBonePose;
constexpr unsigned DeformerParts = TreePoints | TreePointBones | TreeNormals | TreeBonePose;
constexpr unsigned AnimatorParts = TreeBoneHierarchy;
constexpr unsigned MapperParts = TreePoints | TreeCells | TreeAttributeSizes | TreeNormals |
  TreeTriangles | TreeFaceBones | TreeBoneShape | TreeTextureCoordinates;

inline bool Check(vtkPolyData* mesh, unsigned parts, std::string& error)
{
  error.clear();
  const bool ok = ValidateRemodelledTree(mesh, parts, error);
  if (!ok && error.empty())
  {
    VtpFail("ValidateRemodelledTree refused the input without saying why");
  }
  return ok;
}

// A filter's output cells and cell arrays must match its points.
inline void CheckOutput(vtkPolyData* out, const char* who)
{
  std::string error;
  if (!ValidateRemodelledTree(out, TreeCells | TreeAttributeSizes, error))
  {
    VtpFail(std::string(who) + " wrote an invalid output: " + error);
  }
}

// An 8 x 8 bark map for vtkTreeRefinement.
inline vtkImageData* SmallDisplacementMap()
{
  static vtkSmartPointer<vtkImageData> image = []
  {
    auto map = vtkSmartPointer<vtkImageData>::New();
    map->SetDimensions(8, 8, 1);
    map->AllocateScalars(VTK_FLOAT, 1);
    auto* values = static_cast<float*>(map->GetScalarPointer());
    for (int i = 0; i < 64; ++i)
    {
      values[i] = static_cast<float>((i * 37) % 11) / 10.0f;
    }
    return map;
  }();
  return image;
}

/// The checks and every GL-free consumer on `mesh`; `knobs` picks their options.
inline void RunTreeConsumers(vtkPolyData* mesh, std::uint8_t knobs)
{
  std::string error;
  constexpr int parts = 14; // TreePoints .. TreeLeafBones
  static_assert(AllTreeParts == (1u << parts) - 1, "every part is checked alone");
  bool partOk[parts];
  for (int bit = 0; bit < parts; ++bit)
  {
    partOk[bit] = Check(mesh, 1u << bit, error);
  }
  const bool allOk = Check(mesh, AllTreeParts, error);
  const unsigned sets[] = { RefinementParts, DeformerParts, AnimatorParts, MapperParts };
  bool setOk[4];
  for (int i = 0; i < 4; ++i)
  {
    setOk[i] = Check(mesh, sets[i], error);
  }
  for (int i = 0; allOk && i < parts + 4; ++i)
  {
    if (!(i < parts ? partOk[i] : setOk[i - parts]))
    {
      Check(mesh, i < parts ? 1u << i : sets[i - parts], error);
      VtpFail("the check accepts the whole tree but refuses a part of it: " + error);
    }
  }
  const vtkIdType numBones = FieldTuples(mesh, "BoneStart");

  // vtkTreeRefinement, from far or from inside the tree, at most level 4.
  {
    vtkNew<vtkTreeRefinement> refinement;
    refinement->SetInputData(mesh);
    refinement->SetNumberOfThreads(1);
    refinement->SetMaxTessellationLevel(1.0 + (knobs & 3));
    refinement->SetDisplacementMap(SmallDisplacementMap()); // the built-in one costs ~40 ms
    double bounds[6] = { 0, 0, 0, 0, 0, 0 };
    if (mesh->GetNumberOfPoints() > 0 && setOk[0])
    {
      mesh->GetBounds(bounds);
    }
    const double far = (knobs & 4) ? 0.0 : 1.0;
    refinement->SetCameraPosition(std::isfinite(bounds[1]) ? bounds[1] * (1.0 + 9.0 * far) : 0.0,
      std::isfinite(bounds[3]) ? bounds[3] : 0.0,
      std::isfinite(bounds[5]) ? bounds[5] : 0.0);
    const bool ok = UpdateChecked(refinement, "vtkTreeRefinement", &error);
    if (ok && !setOk[0] && mesh->GetNumberOfPoints() > 0)
    {
      VtpFail("vtkTreeRefinement refined an input the check refuses");
    }
    if (ok)
    {
      vtkPolyData* out = refinement->GetOutput();
      CheckOutput(out, "vtkTreeRefinement");
      vtkDataArray* source = out->GetCellData()->GetArray("SourceFaceId");
      for (vtkIdType t = 0; source && t < source->GetNumberOfTuples(); ++t)
      {
        const double f = source->GetComponent(t, 0);
        if (!(f >= 0 && f < static_cast<double>(mesh->GetNumberOfCells())))
        {
          VtpFail("vtkTreeRefinement's SourceFaceId of triangle " + std::to_string(t) +
            " names face " + std::to_string(f) + " (the input has " +
            std::to_string(mesh->GetNumberOfCells()) + " cells)");
        }
      }
    }
  }

  // vtkWindAnimator, three frames, each deformed on the CPU.
  {
    vtkNew<vtkWindAnimator> wind;
    wind->SetInputData(mesh);
    wind->SetWindStrength(0.75 * (knobs >> 5));
    vtkNew<vtkSkinDeformer> deformer;
    deformer->SetInputConnection(wind->GetOutputPort());
    for (int frame = 0; frame < 3; ++frame)
    {
      wind->SetTime(0.4 * frame + 0.1 * (knobs & 7));
      const bool ok = UpdateChecked(wind, "vtkWindAnimator", &error);
      if (ok != setOk[2])
      {
        VtpFail(ok ? "vtkWindAnimator posed an input the check refuses"
                   : "vtkWindAnimator refused an input the check accepts: " + error);
      }
      if (!ok)
      {
        break;
      }
      vtkDataArray* poses = wind->GetOutput()->GetFieldData()->GetArray("BonePose");
      if (!poses || poses->GetNumberOfTuples() != numBones || poses->GetNumberOfComponents() != 12)
      {
        VtpFail("vtkWindAnimator's BonePose is not one pose per bone");
      }
      if (UpdateChecked(deformer, "vtkSkinDeformer"))
      {
        if (deformer->GetOutput()->GetNumberOfPoints() != mesh->GetNumberOfPoints())
        {
          VtpFail("vtkSkinDeformer's output has another number of points");
        }
      }
      else if (setOk[1] && allOk)
      {
        VtpFail("vtkSkinDeformer refused the posed output of a valid tree: " + error);
      }
    }
  }

  // vtkSkinDeformer on the input as it is (its own BonePose, or none: passed through).
  {
    vtkNew<vtkSkinDeformer> deformer;
    deformer->SetInputData(mesh);
    if (UpdateChecked(deformer, "vtkSkinDeformer") &&
      deformer->GetOutput()->GetNumberOfPoints() != mesh->GetNumberOfPoints())
    {
      VtpFail("vtkSkinDeformer's output has another number of points");
    }
  }

#ifdef TREEREMODEL_FUZZ_MAPPER
  // The mapper's bounds: the bounds of the cells, read only after the check.
  {
    vtkNew<vtkTreeTessellationMapper> mapper;
    mapper->SetInputData(mesh);
    vtkNew<ErrorCounter> counter;
    mapper->AddObserver(vtkCommand::ErrorEvent, counter);
    mapper->AddObserver(vtkCommand::WarningEvent, counter);
    double bounds[6];
    mapper->GetBounds(bounds);
    mapper->GetBounds(bounds); // unchanged input: checked once
    if (counter->Errors > 1)
    {
      VtpFail("the mapper reported one invalid input more than once");
    }
  }
#endif
}

/// Runs a corruption program on one of the base trees (see the file comment).
inline void FuzzTreeVtp(const std::uint8_t* data, std::size_t size)
{
  const auto& trees = BaseTrees();
  FuzzBytes in(data, size);
  const std::uint8_t pick = in.U8();
  const std::uint8_t knobs = in.U8();
  auto mesh = vtkSmartPointer<vtkPolyData>::New();
  mesh->DeepCopy(trees[pick % trees.size()]);
  if (pick & 4)
  {
    for (vtkCellArray* cells :
      { mesh->GetVerts(), mesh->GetLines(), mesh->GetPolys(), mesh->GetStrips() })
    {
      cells->ConvertTo32BitStorage(); // the ids of these trees fit
    }
  }
  static const bool verbose = std::getenv("FUZZ_VTP_VERBOSE") != nullptr;
  for (int ops = 0; !in.Done() && ops < 64; ++ops)
  {
    ApplyOp(in, mesh);
    if (verbose)
    {
      std::string error;
      ValidateRemodelledTree(mesh, AllTreeParts, error);
      std::fprintf(stderr,
        "fuzz_vtp: op %d: %lld points, %lld cells; %s\n",
        ops,
        static_cast<long long>(mesh->GetNumberOfPoints()),
        static_cast<long long>(mesh->GetNumberOfCells()),
        error.empty() ? "valid" : error.c_str());
    }
  }
  RunTreeConsumers(mesh, knobs);
}

/// Reads the bytes as a .vtp (vtkXMLPolyDataReader, from memory) and runs the consumers;
/// the last byte picks their options. Returns whether the reader took it.
inline bool FuzzTreeVtpXml(const std::uint8_t* data, std::size_t size)
{
  SilenceVTK();
  {
    // What the CLI, the viewer and vtkTreeForestReader run before the reader: it refuses
    // the forms that crash VTK 9.1's reader itself (Testing/Fuzz/vtk-xml-reader-crashes).
    std::istringstream stream(std::string(reinterpret_cast<const char*>(data), size));
    std::string error;
    if (!CheckVtpStructure(stream, "fuzz input", error))
    {
      return false;
    }
  }
  vtkNew<vtkXMLPolyDataReader> reader;
  reader->ReadFromInputStringOn();
  reader->SetInputString(std::string(reinterpret_cast<const char*>(data), size));
  vtkNew<ErrorCounter> counter;
  reader->AddObserver(vtkCommand::ErrorEvent, counter);
  reader->AddObserver(vtkCommand::WarningEvent, counter);
  reader->GetExecutive()->AddObserver(vtkCommand::ErrorEvent, counter);
  reader->Update();
  // The reader reports a bad file but still succeeds; whatever it made is hostile input.
  vtkPolyData* mesh = reader->GetOutput();
  if (!mesh)
  {
    return false;
  }
  if (std::getenv("FUZZ_VTP_VERBOSE"))
  {
    std::string error;
    ValidateRemodelledTree(mesh, AllTreeParts, error);
    std::fprintf(stderr,
      "fuzz_vtp_xml: %d reader errors; %lld points, %lld cells; %s\n",
      counter->Errors,
      static_cast<long long>(mesh->GetNumberOfPoints()),
      static_cast<long long>(mesh->GetNumberOfCells()),
      error.empty() ? "valid" : error.c_str());
  }
  RunTreeConsumers(mesh, size > 0 ? data[size - 1] : 0);
  return counter->Errors == 0;
}

/// Writes the .vtp fuzzers' seeds into `dir`: short programs (vtp-*.bin) and the base trees
/// as ASCII, binary and appended .vtp files (vtp-xml-*.vtp). Returns how many it wrote.
inline int WriteVtpSeeds(const std::string& dir)
{
  int written = 0;
  auto write = [&](const std::string& name, const std::vector<std::uint8_t>& bytes)
  {
    if (FILE* f = std::fopen((dir + "/" + name).c_str(), "wb"))
    {
      written += std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size() ? 1 : 0;
      std::fclose(f);
    }
  };
  // Each tree untouched, with each option set, and one op of each kind on it.
  for (std::uint8_t tree = 0; tree < 8; ++tree)
  {
    write(
      "vtp-tree" + std::to_string(tree) + ".bin", { tree, static_cast<std::uint8_t>(37 * tree) });
  }
  for (std::uint8_t op = 0; op < 16; ++op)
  {
    write("vtp-op" + std::to_string(op) + ".bin",
      { static_cast<std::uint8_t>(op % 3), 0x41, op, 0x85, 0x01, 0x02, 0x15, 0x07, 0x00, 0x00 });
  }
  const auto& trees = BaseTrees();
  const char* modes[] = { "ascii", "binary", "appended" };
  for (std::size_t t = 0; t < trees.size(); ++t)
  {
    for (int mode = 0; mode < 3; ++mode)
    {
      if (t == 1 && mode == 0)
      {
        continue; // large
      }
      vtkNew<vtkXMLPolyDataWriter> writer;
      writer->SetInputData(trees[t]);
      writer->WriteToOutputStringOn();
      writer->SetCompressorTypeToNone();
      if (mode == 0)
      {
        writer->SetDataModeToAscii();
      }
      else if (mode == 1)
      {
        writer->SetDataModeToBinary();
      }
      else
      {
        writer->SetDataModeToAppended();
        writer->EncodeAppendedDataOff();
      }
      writer->Write();
      const std::string text = writer->GetOutputString();
      write("vtp-xml-tree" + std::to_string(t) + "-" + modes[mode] + ".vtp",
        std::vector<std::uint8_t>(text.begin(), text.end()));
    }
  }
  return written;
}

} // namespace fuzz
} // namespace treeremodel
#endif
