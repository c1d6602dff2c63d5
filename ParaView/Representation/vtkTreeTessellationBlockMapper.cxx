// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeTessellationBlockMapper.h"

#include "TreeArrayNames.h"
#include "vtkCellData.h"
#include "vtkCompositeDataIterator.h"
#include "vtkCompositeDataSet.h"
#include "vtkObjectFactory.h"
#include "vtkPolyData.h"
#include "vtkSmartPointer.h"
#include "vtkTreeTessellationMapper.h"

#include <string>
#include <vector>

vtkStandardNewMacro(vtkTreeTessellationBlockMapper);

vtkTreeTessellationBlockMapper::vtkTreeTessellationBlockMapper() = default;

vtkTreeTessellationBlockMapper::~vtkTreeTessellationBlockMapper() = default;

vtkTreeTessellationMapper* vtkTreeTessellationBlockMapper::GetTessellationMapper()
{
  return this->Inner;
}

bool vtkTreeTessellationBlockMapper::IsLeafBlock(vtkPolyData* poly)
{
  namespace arrays = treeremodel::arrays;
  return poly && poly->GetNumberOfCells() > 0 && poly->GetCellData()->GetArray(arrays::LeafId) &&
    poly->GetCellData()->GetArray(arrays::LeafAttachPoint);
}

vtkPolyData* vtkTreeTessellationBlockMapper::FindLeaves(vtkDataObject* data)
{
  if (auto poly = vtkPolyData::SafeDownCast(data))
  {
    return IsLeafBlock(poly) ? poly : nullptr;
  }
  auto composite = vtkCompositeDataSet::SafeDownCast(data);
  if (!composite)
  {
    return nullptr;
  }
  vtkSmartPointer<vtkCompositeDataIterator> it;
  it.TakeReference(composite->NewIterator());
  for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
  {
    auto poly = vtkPolyData::SafeDownCast(it->GetCurrentDataObject());
    if (IsLeafBlock(poly))
    {
      return poly;
    }
  }
  return nullptr;
}

vtkPolyData* vtkTreeTessellationBlockMapper::FindTree()
{
  vtkDataObject* input = this->GetInputDataObject(0, 0);
  if (auto poly = vtkPolyData::SafeDownCast(input))
  {
    return poly;
  }
  auto composite = vtkCompositeDataSet::SafeDownCast(input);
  if (!composite)
  {
    return nullptr;
  }
  vtkPolyData* found = nullptr;
  vtkSmartPointer<vtkCompositeDataIterator> it;
  it.TakeReference(composite->NewIterator());
  for (it->InitTraversal(); !it->IsDoneWithTraversal(); it->GoToNextItem())
  {
    auto poly = vtkPolyData::SafeDownCast(it->GetCurrentDataObject());
    if (!poly || poly->GetNumberOfCells() == 0 || IsLeafBlock(poly))
    {
      continue; // empty, or the leaves (the representation's leaf actor draws them)
    }
    if (found)
    {
      return nullptr; // several trees: not ours to merge
    }
    found = poly;
  }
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

void vtkTreeTessellationBlockMapper::Render(vtkRenderer* ren, vtkActor* act)
{
  vtkPolyData* tree = this->FindTree();
  if (!tree)
  {
    if (!this->WarnedNotOneBlock && this->GetInputDataObject(0, 0))
    {
      vtkWarningMacro(<< "The input is not one polydata (a remodelled tree): drawing it with "
                         "the standard mapper, without tessellation.");
      this->WarnedNotOneBlock = true;
    }
    this->InnerDrew = false;
    this->Superclass::Render(ren, act);
    return;
  }
  this->UpdateInner(tree);
  this->InnerDrew = true;
  this->Inner->Render(ren, act);
}

void vtkTreeTessellationBlockMapper::ProcessSelectorPixelBuffers(vtkHardwareSelector* sel,
  std::vector<unsigned int>& pixeloffsets,
  vtkProp* prop)
{
  if (this->InnerDrew)
  {
    this->Inner->ProcessSelectorPixelBuffers(sel, pixeloffsets, prop);
    return;
  }
  this->Superclass::ProcessSelectorPixelBuffers(sel, pixeloffsets, prop);
}

bool vtkTreeTessellationBlockMapper::GetLastDrawTessellated()
{
  return this->InnerDrew && this->Inner->GetLastDrawTessellated();
}

bool vtkTreeTessellationBlockMapper::GetLastDrawPosed()
{
  return this->InnerDrew && this->Inner->GetLastDrawPosed();
}

vtkIdType vtkTreeTessellationBlockMapper::GetLastPrimitivesGenerated()
{
  return this->InnerDrew ? this->Inner->GetLastPrimitivesGenerated() : -1;
}

double* vtkTreeTessellationBlockMapper::GetBounds()
{
  if (vtkPolyData* tree = this->FindTree())
  {
    this->UpdateInner(tree);
    return this->Inner->GetBounds();
  }
  return this->Superclass::GetBounds();
}

void vtkTreeTessellationBlockMapper::ReleaseGraphicsResources(vtkWindow* win)
{
  this->Inner->ReleaseGraphicsResources(win);
  this->Superclass::ReleaseGraphicsResources(win);
}

void vtkTreeTessellationBlockMapper::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "TessellationMapper:\n";
  this->Inner->PrintSelf(os, indent.GetNextIndent());
}
