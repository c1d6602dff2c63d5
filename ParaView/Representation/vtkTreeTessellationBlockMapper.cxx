// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeTessellationBlockMapper.h"

#include "TreeArrayNames.h"
#include "vtkCellData.h"
#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkDataArray.h"
#include "vtkFieldData.h"
#include "vtkMath.h"
#include "vtkObjectFactory.h"
#include "vtkPartitionedDataSetCollection.h"
#include "vtkPointData.h"
#include "vtkPolyData.h"
#include "vtkRenderer.h"
#include "vtkSmartPointer.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeTessellationMapper.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <iomanip>
#include <map>
#include <sstream>
#include <string>
#include <vector>

vtkStandardNewMacro(vtkTreeTessellationBlockMapper);

namespace
{
namespace arrays = treeremodel::arrays;

// Arrays that ParaView's geometry filter and representation add to every block. They are new
// objects at each execution of the geometry filter, so a forest's copies leave them out (the
// forest mapper would take them for a new source geometry and upload its tables again).
constexpr const char* ParaViewBlockArrays[] = { "vtkOriginalPointIds",
  "vtkOriginalCellIds",
  "vtkCompositeIndex",
  "vtkBlockColors",
  "vtkProcessId" };

vtkSmartPointer<vtkPolyData> WithoutParaViewArrays(vtkPolyData* poly)
{
  auto copy = vtkSmartPointer<vtkPolyData>::New();
  copy->ShallowCopy(poly); // its own attribute objects, sharing the arrays
  for (const char* name : ParaViewBlockArrays)
  {
    copy->GetPointData()->RemoveArray(name);
    copy->GetCellData()->RemoveArray(name);
    copy->GetFieldData()->RemoveArray(name);
  }
  return copy;
}

vtkDataArray* FieldArray(vtkPolyData* poly, const char* name)
{
  vtkFieldData* fd = poly ? poly->GetFieldData() : nullptr;
  return fd ? fd->GetArray(name) : nullptr;
}

// The tree's ForestTreeId, or -1.
vtkIdType ForestTreeIdOf(vtkPolyData* poly)
{
  vtkDataArray* id = FieldArray(poly, arrays::ForestTreeId);
  return id && id->GetNumberOfTuples() > 0 ? static_cast<vtkIdType>(id->GetTuple1(0)) : -1;
}

// The tree's TreePlacement (row-major) where it is one finite 4 x 4 matrix; the forest mapper
// reports the others.
bool PlacementOf(vtkPolyData* poly, double m[16])
{
  vtkDataArray* a = FieldArray(poly, arrays::TreePlacement);
  if (!a || a->GetNumberOfComponents() != 16 || a->GetNumberOfTuples() != 1)
  {
    return false;
  }
  a->GetTuple(0, m);
  return std::all_of(m, m + 16, [](double v) { return std::isfinite(v); });
}

// Calls `visit` on every polydata of `data` (itself, or a composite's leaves).
void ForEachPolyData(vtkDataObject* data, const std::function<void(vtkPolyData*)>& visit)
{
  if (auto poly = vtkPolyData::SafeDownCast(data))
  {
    visit(poly);
    return;
  }
  auto composite = vtkCompositeDataSet::SafeDownCast(data);
  if (!composite)
  {
    return;
  }
  vtkSmartPointer<vtkCompositeDataIterator> it;
  it.TakeReference(composite->NewIterator());
  for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
  {
    if (auto poly = vtkPolyData::SafeDownCast(it->GetCurrentDataObject()))
    {
      visit(poly);
    }
  }
}
}

vtkTreeTessellationBlockMapper::vtkTreeTessellationBlockMapper()
{
  // A forest takes the actor's solid colour (see the class doc).
  this->Forest->ScalarVisibilityOff();
}

vtkTreeTessellationBlockMapper::~vtkTreeTessellationBlockMapper() = default;

vtkTreeTessellationMapper* vtkTreeTessellationBlockMapper::GetTessellationMapper()
{
  return this->Inner;
}

vtkTreeForestMapper* vtkTreeTessellationBlockMapper::GetForestMapper()
{
  return this->Forest;
}

bool vtkTreeTessellationBlockMapper::IsLeafBlock(vtkPolyData* poly)
{
  return poly && poly->GetNumberOfCells() > 0 && poly->GetCellData()->GetArray(arrays::LeafId) &&
    poly->GetCellData()->GetArray(arrays::LeafAttachPoint);
}

bool vtkTreeTessellationBlockMapper::IsForestTree(vtkPolyData* poly)
{
  return poly && !IsLeafBlock(poly) &&
    (FieldArray(poly, arrays::ForestTreeId) || FieldArray(poly, arrays::TreeSourceId) ||
      FieldArray(poly, arrays::TreePlacement));
}

void vtkTreeTessellationBlockMapper::Survey(vtkDataObject* data, Contents& contents)
{
  if (auto poly = vtkPolyData::SafeDownCast(data))
  {
    // one polydata is the tree, as it is (the representation hands composites)
    contents.Trees.push_back(poly);
    contents.Forest = IsForestTree(poly);
    return;
  }
  ForEachPolyData(data,
    [&contents](vtkPolyData* poly)
    {
      if (poly->GetNumberOfCells() == 0)
      {
        return; // empty (another rank's tree, or a failed one)
      }
      if (IsLeafBlock(poly))
      {
        contents.Leaves.push_back(poly);
        return;
      }
      contents.Trees.push_back(poly);
      contents.Forest = contents.Forest || IsForestTree(poly);
    });
}

bool vtkTreeTessellationBlockMapper::IsForest(vtkDataObject* data)
{
  Contents contents;
  Survey(data, contents);
  return contents.Forest;
}

bool vtkTreeTessellationBlockMapper::ComputeForestBounds(vtkDataObject* data, double bounds[6])
{
  Contents contents;
  Survey(data, contents);
  if (!contents.Forest)
  {
    return false;
  }
  this->UpdateForest(contents);
  const double* forest = this->Forest->GetBounds();
  if (!vtkMath::AreBoundsInitialized(forest))
  {
    return false;
  }
  std::copy(forest, forest + 6, bounds);
  return true;
}

vtkPolyData* vtkTreeTessellationBlockMapper::FindLeaves(vtkDataObject* data)
{
  vtkPolyData* found = nullptr;
  ForEachPolyData(data,
    [&found](vtkPolyData* poly)
    {
      if (!found && IsLeafBlock(poly))
      {
        found = poly;
      }
    });
  return found;
}

void vtkTreeTessellationBlockMapper::UpdateInner(vtkPolyData* tree)
{
  vtkTreeTessellationMapper* inner = this->Inner;
  if (inner->GetInput() != tree)
  {
    inner->SetInputData(tree);
  }
  // Colouring as the representation set it on this mapper (each Set is a no-op when
  // unchanged, so the inner buffers are not rebuilt every frame).
  inner->SetScalarVisibility(this->GetScalarVisibility());
  inner->SetScalarMode(this->GetScalarMode());
  inner->SetColorMode(this->GetColorMode());
  inner->SetLookupTable(this->GetLookupTable());
  inner->SetUseLookupTableScalarRange(this->GetUseLookupTableScalarRange());
  inner->SetScalarRange(this->GetScalarRange());
  inner->SetInterpolateScalarsBeforeMapping(this->GetInterpolateScalarsBeforeMapping());
  inner->SetFieldDataTupleId(this->GetFieldDataTupleId());
  inner->SetStatic(this->GetStatic());
  const char* name = this->GetArrayName();
  const char* innerName = inner->GetArrayName();
  const bool sameName =
    (!name && !innerName) || (name && innerName && std::string(name) == innerName);
  if (!sameName || inner->GetArrayComponent() != this->GetArrayComponent() ||
    inner->GetArrayAccessMode() != this->GetArrayAccessMode())
  {
    if (this->GetArrayAccessMode() == VTK_GET_ARRAY_BY_ID)
    {
      inner->ColorByArrayComponent(this->GetArrayId(), this->GetArrayComponent());
    }
    else if (name)
    {
      inner->ColorByArrayComponent(name, this->GetArrayComponent());
    }
  }
}

void vtkTreeTessellationBlockMapper::UpdateForest(const Contents& contents)
{
  std::vector<std::pair<vtkSmartPointer<vtkPolyData>, vtkMTimeType>> key;
  key.reserve(contents.Trees.size() + contents.Leaves.size() + 1);
  for (vtkPolyData* tree : contents.Trees)
  {
    key.emplace_back(tree, tree->GetMTime());
  }
  key.emplace_back(vtkSmartPointer<vtkPolyData>(), 0); // trees, then leaves
  for (vtkPolyData* leaves : contents.Leaves)
  {
    key.emplace_back(leaves, leaves->GetMTime());
  }
  this->Forest->SetStatic(this->GetStatic());
  if (key == this->ForestKey)
  {
    return; // the same delivered trees: the forest mapper keeps its groups and tables
  }
  this->ForestKey = std::move(key);

  // The leaf blocks by their tree's ForestTreeId (vtkTreeRemodeler copies it onto them).
  std::map<vtkIdType, vtkPolyData*> leavesOf;
  for (vtkPolyData* leaves : contents.Leaves)
  {
    const vtkIdType id = ForestTreeIdOf(leaves);
    if (id >= 0)
    {
      leavesOf.emplace(id, leaves);
    }
  }
  const auto blocks = static_cast<unsigned int>(contents.Trees.size());
  this->ForestTrees->Initialize();
  this->ForestTrees->SetNumberOfPartitionedDataSets(blocks);
  this->ForestLeaves->Initialize();
  this->ForestLeaves->SetNumberOfPartitionedDataSets(blocks);
  this->ForestPosed = false;
  this->ForestHasLeaves = false;
  for (unsigned int b = 0; b < blocks; ++b)
  {
    vtkPolyData* tree = contents.Trees[b];
    this->ForestTrees->SetPartition(b, 0, WithoutParaViewArrays(tree));
    this->ForestPosed = this->ForestPosed || FieldArray(tree, arrays::BonePose) != nullptr;
    const vtkIdType id = ForestTreeIdOf(tree);
    const auto found = id >= 0 ? leavesOf.find(id) : leavesOf.end();
    if (found != leavesOf.end())
    {
      this->ForestLeaves->SetPartition(b, 0, WithoutParaViewArrays(found->second));
      this->ForestHasLeaves = true;
    }
  }
  this->Forest->SetInputDataObject(0, this->ForestTrees);
  this->Forest->SetLeavesData(this->ForestHasLeaves ? this->ForestLeaves.GetPointer() : nullptr);
}

void vtkTreeTessellationBlockMapper::Render(vtkRenderer* ren, vtkActor* act)
{
  Contents contents;
  Survey(this->GetInputDataObject(0, 0), contents);
  if (contents.Forest)
  {
    this->LastPath = FOREST;
    if (ren->GetSelector())
    {
      return; // hardware selection: a forest is not pickable
    }
    const char* colorArray = this->GetArrayName();
    if (this->GetScalarVisibility() && colorArray && colorArray[0] && !this->WarnedForestColors)
    {
      vtkWarningMacro(<< "A forest is drawn in the representation's solid colour; colouring by '"
                      << colorArray << "' is not applied to it.");
      this->WarnedForestColors = true;
    }
    this->UpdateForest(contents);
    this->Forest->Render(ren, act);
    return;
  }
  if (contents.Trees.size() != 1)
  {
    if (contents.Trees.size() > 1 && !this->WarnedNotOneBlock)
    {
      vtkWarningMacro(<< "The input is not one polydata (a remodelled tree) nor a forest (trees "
                         "with ForestTreeId, as the Tree Forest Reader makes): drawing it with "
                         "the standard mapper, without tessellation.");
      this->WarnedNotOneBlock = true;
    }
    this->LastPath = STANDARD;
    this->Superclass::Render(ren, act);
    return;
  }
  this->UpdateInner(contents.Trees[0]);
  this->LastPath = TREE;
  this->Inner->Render(ren, act);
}

void vtkTreeTessellationBlockMapper::ProcessSelectorPixelBuffers(vtkHardwareSelector* sel,
  std::vector<unsigned int>& pixeloffsets,
  vtkProp* prop)
{
  if (this->LastPath == TREE)
  {
    this->Inner->ProcessSelectorPixelBuffers(sel, pixeloffsets, prop);
    return;
  }
  if (this->LastPath == FOREST)
  {
    return; // nothing was drawn for the selection
  }
  this->Superclass::ProcessSelectorPixelBuffers(sel, pixeloffsets, prop);
}

bool vtkTreeTessellationBlockMapper::GetLastDrawTessellated()
{
  switch (this->LastPath)
  {
    case TREE:
      return this->Inner->GetLastDrawTessellated();
    case FOREST:
      return this->Forest->GetLastDrawTessellated();
    default:
      return false;
  }
}

bool vtkTreeTessellationBlockMapper::GetLastDrawPosed()
{
  switch (this->LastPath)
  {
    case TREE:
      return this->Inner->GetLastDrawPosed();
    case FOREST:
      return this->ForestPosed && this->Forest->GetLastInstancesDrawn() > 0;
    default:
      return false;
  }
}

vtkIdType vtkTreeTessellationBlockMapper::GetLastPrimitivesGenerated()
{
  switch (this->LastPath)
  {
    case TREE:
      return this->Inner->GetLastPrimitivesGenerated();
    case FOREST:
      return this->Forest->GetLastPrimitivesGenerated();
    default:
      return -1;
  }
}

vtkIdType vtkTreeTessellationBlockMapper::GetLastForestLeavesDrawn()
{
  return this->LastPath == FOREST ? this->Forest->GetLastLeavesDrawn() : 0;
}

const char* vtkTreeTessellationBlockMapper::GetLastStatistics()
{
  static const char* const paths[] = { "standard", "tree", "forest" };
  std::ostringstream json;
  json << std::setprecision(9) << "{\"path\": \"" << paths[this->LastPath] << "\"";
  if (this->LastPath == FOREST)
  {
    vtkTreeForestMapper* forest = this->Forest;
    json << ", \"tessellated\": " << (forest->GetLastDrawTessellated() ? "true" : "false")
         << ", \"primitives\": " << forest->GetLastPrimitivesGenerated()
         << ", \"leaves\": " << forest->GetLastLeavesDrawn()
         << ", \"instances_drawn\": " << forest->GetLastInstancesDrawn() << ", \"sources\": [";
    for (int s = 0; s < forest->GetNumberOfSourceTrees(); ++s)
    {
      json << (s ? ", " : "") << "{\"id\": " << forest->GetSourceTreeId(s)
           << ", \"instances\": " << forest->GetSourceInstances(s)
           << ", \"drawn\": " << forest->GetLastSourceInstancesDrawn(s)
           << ", \"primitives\": " << forest->GetLastSourcePrimitivesGenerated(s)
           << ", \"leaves\": " << forest->GetLastSourceLeavesDrawn(s) << "}";
    }
    json << "], \"instances\": [";
    const unsigned int blocks = this->ForestTrees->GetNumberOfPartitionedDataSets();
    for (unsigned int b = 0; b < blocks; ++b)
    {
      auto tree = vtkPolyData::SafeDownCast(this->ForestTrees->GetPartition(b, 0));
      double m[16] = { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1 };
      PlacementOf(tree, m);
      json << (b ? ", " : "") << "{\"tree\": " << ForestTreeIdOf(tree) << ", \"position\": ["
           << m[3] << ", " << m[7] << ", " << m[11]
           << "], \"primitives\": " << forest->GetLastInstancePrimitivesGenerated(b)
           << ", \"leaves\": " << forest->GetLastInstanceLeavesDrawn(b) << "}";
    }
    json << "]";
  }
  json << "}";
  this->Statistics = json.str();
  return this->Statistics.c_str();
}

double* vtkTreeTessellationBlockMapper::GetBounds()
{
  Contents contents;
  Survey(this->GetInputDataObject(0, 0), contents);
  if (contents.Forest)
  {
    this->UpdateForest(contents);
    return this->Forest->GetBounds();
  }
  if (contents.Trees.size() == 1)
  {
    this->UpdateInner(contents.Trees[0]);
    return this->Inner->GetBounds();
  }
  return this->Superclass::GetBounds();
}

void vtkTreeTessellationBlockMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  this->Inner->ReleaseGraphicsResources(win);
  this->Forest->ReleaseGraphicsResources(win);
  this->Superclass::ReleaseGraphicsResources(win);
}

void vtkTreeTessellationBlockMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "LastDrawPath: " << this->LastPath << "\n";
  os << indent << "TessellationMapper:\n";
  this->Inner->PrintSelf(os, indent.GetNextIndent());
  os << indent << "ForestMapper:\n";
  this->Forest->PrintSelf(os, indent.GetNextIndent());
}
