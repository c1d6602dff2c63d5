// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeTessellationRepresentation.h"

#include "vtkObjectFactory.h"
#include "vtkTreeTessellationBlockMapper.h"
#include "vtkTreeTessellationMapper.h"

vtkStandardNewMacro(vtkTreeTessellationRepresentation);

vtkTreeTessellationRepresentation::vtkTreeTessellationRepresentation()
{
  // Replace the superclass's main mapper (the LOD mapper stays: decimated data has no
  // bone tables to tessellate) and set it up as the superclass did its own.
  this->Mapper->Delete();
  auto mapper = vtkTreeTessellationBlockMapper::New();
  mapper->SetProcessIdArrayName("vtkProcessId");
  mapper->SetCompositeIdArrayName("vtkCompositeIndex");
  this->Mapper = mapper;
  this->SetArrayIdNames(nullptr, nullptr);
  this->SetupDefaults();
}

vtkTreeTessellationRepresentation::~vtkTreeTessellationRepresentation() = default;

vtkTreeTessellationMapper* vtkTreeTessellationRepresentation::GetTessellationMapper()
{
  return this->GetBlockMapper()->GetTessellationMapper();
}

void vtkTreeTessellationRepresentation::SetTessellation(int on)
{
  this->GetTessellationMapper()->SetTessellation(on != 0);
}

int vtkTreeTessellationRepresentation::GetTessellation()
{
  return this->GetTessellationMapper()->GetTessellation() ? 1 : 0;
}

void vtkTreeTessellationRepresentation::SetMaxTessellationLevel(double level)
{
  this->GetTessellationMapper()->SetMaxTessellationLevel(level);
}

double vtkTreeTessellationRepresentation::GetMaxTessellationLevel()
{
  return this->GetTessellationMapper()->GetMaxTessellationLevel();
}

void vtkTreeTessellationRepresentation::SetMaxTessellationDistance(double distance)
{
  this->GetTessellationMapper()->SetMaxTessellationDistance(distance);
}

void vtkTreeTessellationRepresentation::SetTessellationStartDistance(double distance)
{
  this->GetTessellationMapper()->SetTessellationStartDistance(distance);
}

void vtkTreeTessellationRepresentation::SetLevelFalloff(double falloff)
{
  this->GetTessellationMapper()->SetLevelFalloff(falloff);
}

void vtkTreeTessellationRepresentation::SetDisplacementScale(double scale)
{
  this->GetTessellationMapper()->SetDisplacementScale(scale);
}

vtkTreeTessellationBlockMapper* vtkTreeTessellationRepresentation::GetBlockMapper()
{
  return static_cast<vtkTreeTessellationBlockMapper*>(this->Mapper);
}

int vtkTreeTessellationRepresentation::GetLastDrawTessellated()
{
  return this->GetBlockMapper()->GetLastDrawTessellated() ? 1 : 0;
}

int vtkTreeTessellationRepresentation::GetLastDrawPosed()
{
  return this->GetBlockMapper()->GetLastDrawPosed() ? 1 : 0;
}

vtkIdType vtkTreeTessellationRepresentation::GetLastPrimitivesGenerated()
{
  return this->GetBlockMapper()->GetLastPrimitivesGenerated();
}

void vtkTreeTessellationRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
}
