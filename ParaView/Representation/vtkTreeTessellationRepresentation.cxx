// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeTessellationRepresentation.h"

#include "vtkActor.h"
#include "vtkInformation.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkPVLODActor.h"
#include "vtkPVRenderView.h"
#include "vtkPVView.h"
#include "vtkPolyData.h"
#include "vtkRenderer.h"
#include "vtkTreeLeafMapper.h"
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

  // The leaves: their own actor (texture, alpha test, two-sided), not pickable (hardware
  // selection picks the tree's cells).
  this->LeafMapper->ScalarVisibilityOff();
  this->LeafActor->SetMapper(this->LeafMapper);
  vtkTreeLeafMapper::SetUpLeafActor(this->LeafActor, nullptr);
  this->LeafActor->PickableOff();
  this->LeafActor->VisibilityOff(); // until a piece with leaves is delivered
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

//------------------------------------------------------------------------------
vtkTreeLeafMapper* vtkTreeTessellationRepresentation::GetLeafMapper()
{
  return this->LeafMapper;
}

vtkActor* vtkTreeTessellationRepresentation::GetLeafActor()
{
  return this->LeafActor;
}

void vtkTreeTessellationRepresentation::SetLeaves(int on)
{
  if (this->ShowLeaves != (on != 0))
  {
    this->ShowLeaves = on != 0;
    this->UpdateLeafActor(this->HaveLeaves);
    this->Modified();
  }
}

void vtkTreeTessellationRepresentation::SetLeafThinningStartDistance(double distance)
{
  this->LeafMapper->SetThinningStartDistance(distance);
}

vtkIdType vtkTreeTessellationRepresentation::GetLastDrawnLeaves()
{
  return this->LeafActor->GetVisibility() ? this->LeafMapper->GetLastDrawnLeafCount() : 0;
}

void vtkTreeTessellationRepresentation::UpdateLeafActor(bool haveLeaves)
{
  this->HaveLeaves = haveLeaves;
  this->LeafActor->SetVisibility(haveLeaves && this->ShowLeaves && this->GetVisibility());
  // The tree's transform (Position, Orientation, Scale, Origin, user transform): its matrix.
  vtkNew<vtkMatrix4x4> matrix;
  this->Actor->GetMatrix(matrix);
  this->LeafActor->SetUserMatrix(matrix);
}

int vtkTreeTessellationRepresentation::ProcessViewRequest(vtkInformationRequestKey* request_type,
  vtkInformation* inInfo,
  vtkInformation* outInfo)
{
  if (!this->Superclass::ProcessViewRequest(request_type, inInfo, outInfo))
  {
    return 0; // hidden
  }
  if (request_type == vtkPVView::REQUEST_RENDER())
  {
    // The leaves travel in the tree's delivered piece (a block of it).
    vtkPolyData* leaves =
      vtkTreeTessellationBlockMapper::FindLeaves(vtkPVView::GetDeliveredPiece(inInfo, this));
    if (leaves)
    {
      if (this->LeafMapper->GetInput() != leaves)
      {
        this->LeafMapper->SetInputData(leaves);
      }
    }
    this->UpdateLeafActor(leaves != nullptr);
  }
  return 1;
}

void vtkTreeTessellationRepresentation::SetVisibility(bool val)
{
  this->Superclass::SetVisibility(val);
  this->UpdateLeafActor(this->HaveLeaves);
}

bool vtkTreeTessellationRepresentation::AddToView(vtkView* view)
{
  if (auto rview = vtkPVRenderView::SafeDownCast(view))
  {
    rview->GetRenderer()->AddActor(this->LeafActor);
  }
  return this->Superclass::AddToView(view);
}

bool vtkTreeTessellationRepresentation::RemoveFromView(vtkView* view)
{
  if (auto rview = vtkPVRenderView::SafeDownCast(view))
  {
    rview->GetRenderer()->RemoveActor(this->LeafActor);
  }
  return this->Superclass::RemoveFromView(view);
}

void vtkTreeTessellationRepresentation::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "Leaves: " << this->ShowLeaves << "\n";
  os << indent << "HaveLeaves: " << this->HaveLeaves << "\n";
}
