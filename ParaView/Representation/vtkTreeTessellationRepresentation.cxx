// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeTessellationRepresentation.h"

#include "vtkActor.h"
#include "vtkAlgorithm.h"
#include "vtkInformation.h"
#include "vtkMatrix4x4.h"
#include "vtkObjectFactory.h"
#include "vtkPVLODActor.h"
#include "vtkPVRenderView.h"
#include "vtkPVView.h"
#include "vtkPolyData.h"
#include "vtkRenderer.h"
#include "vtkTreeForestMapper.h"
#include "vtkTreeLeafMapper.h"
#include "vtkTreeTessellationBlockMapper.h"
#include "vtkTreeTessellationMapper.h"

#include <cmath>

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

vtkTreeForestMapper* vtkTreeTessellationRepresentation::GetForestMapper()
{
  return this->GetBlockMapper()->GetForestMapper();
}

// The parameters go to both mappers: which one draws depends on the delivered data.
void vtkTreeTessellationRepresentation::SetTessellation(int on)
{
  this->GetTessellationMapper()->SetTessellation(on != 0);
  this->GetForestMapper()->SetTessellation(on != 0);
  this->SyncLeafCulls();
}

int vtkTreeTessellationRepresentation::GetTessellation()
{
  return this->GetTessellationMapper()->GetTessellation() ? 1 : 0;
}

void vtkTreeTessellationRepresentation::SetMaxTessellationLevel(double level)
{
  this->GetTessellationMapper()->SetMaxTessellationLevel(level);
  this->GetForestMapper()->SetMaxTessellationLevel(level);
}

double vtkTreeTessellationRepresentation::GetMaxTessellationLevel()
{
  return this->GetTessellationMapper()->GetMaxTessellationLevel();
}

void vtkTreeTessellationRepresentation::SetMaxTessellationDistance(double distance)
{
  this->GetTessellationMapper()->SetMaxTessellationDistance(distance);
  this->GetForestMapper()->SetMaxTessellationDistance(distance);
}

void vtkTreeTessellationRepresentation::SetTessellationStartDistance(double distance)
{
  this->GetTessellationMapper()->SetTessellationStartDistance(distance);
  this->GetForestMapper()->SetTessellationStartDistance(distance);
}

void vtkTreeTessellationRepresentation::SetLevelFalloff(double falloff)
{
  this->GetTessellationMapper()->SetLevelFalloff(falloff);
  this->GetForestMapper()->SetLevelFalloff(falloff);
}

void vtkTreeTessellationRepresentation::SetDisplacementScale(double scale)
{
  this->GetTessellationMapper()->SetDisplacementScale(scale);
  this->GetForestMapper()->SetDisplacementScale(scale);
}

void vtkTreeTessellationRepresentation::SetLevelCullDistance(double level, double distance)
{
  if (!(level >= 0.0) || level > 1e6)
  {
    return; // not a level (ParaView's property gives doubles)
  }
  const int rounded = static_cast<int>(std::lround(level));
  this->GetTessellationMapper()->SetLevelCullDistance(rounded, distance);
  this->GetForestMapper()->SetLevelCullDistance(rounded, distance);
  this->SyncLeafCulls();
}

void vtkTreeTessellationRepresentation::RemoveAllLevelCullDistances()
{
  this->GetTessellationMapper()->RemoveAllLevelCullDistances();
  this->GetForestMapper()->RemoveAllLevelCullDistances();
  this->SyncLeafCulls();
}

void vtkTreeTessellationRepresentation::SyncLeafCulls()
{
  vtkTreeTessellationMapper* bark = this->GetTessellationMapper();
  if (bark->GetTessellation())
  {
    this->LeafMapper->CopyLevelCullDistances(bark);
  }
  else
  {
    this->LeafMapper->RemoveAllLevelCullDistances(); // the base mesh keeps every twig
  }
}

void vtkTreeTessellationRepresentation::SetForestPerInstanceStatistics(int on)
{
  this->GetForestMapper()->SetPerInstanceStatistics(on != 0);
}

int vtkTreeTessellationRepresentation::GetForestPerInstanceStatistics()
{
  return this->GetForestMapper()->GetPerInstanceStatistics() ? 1 : 0;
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

const char* vtkTreeTessellationRepresentation::GetLastStatistics()
{
  return this->GetBlockMapper()->GetLastStatistics();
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
  this->GetForestMapper()->SetDrawLeaves(on != 0);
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
  this->GetForestMapper()->SetLeafThinningStartDistance(distance);
}

vtkIdType vtkTreeTessellationRepresentation::GetLastDrawnLeaves()
{
  vtkTreeTessellationBlockMapper* mapper = this->GetBlockMapper();
  if (mapper->GetLastDrawPath() == vtkTreeTessellationBlockMapper::FOREST)
  {
    return this->ShowLeaves ? mapper->GetLastForestLeavesDrawn() : 0;
  }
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
  if (request_type == vtkPVView::REQUEST_UPDATE_LOD() && this->ForestPiece)
  {
    // No decimated copy of a forest: it would be drawn with its trees unplaced.
    return this->GetVisibility() ? 1 : 0;
  }
  if (!this->Superclass::ProcessViewRequest(request_type, inInfo, outInfo))
  {
    return 0; // hidden
  }
  if (request_type == vtkPVView::REQUEST_UPDATE())
  {
    // A forest's trees stand at their placements: the view's bounds (camera reset,
    // clipping range, reduced over the ranks) are those, as the forest mapper pads them (the
    // camera reset also reads the drawing rank's prop bounds: the two must agree).
    vtkDataObject* piece = this->MultiBlockMaker->GetOutputDataObject(0);
    this->ForestPiece = vtkTreeTessellationBlockMapper::IsForest(piece);
    double bounds[6];
    if (this->ForestPiece && this->GetBlockMapper()->ComputeForestBounds(piece, bounds))
    {
      vtkNew<vtkMatrix4x4> matrix;
      this->Actor->GetMatrix(matrix);
      vtkPVRenderView::SetGeometryBounds(inInfo, this, bounds, matrix);
    }
  }
  else if (request_type == vtkPVView::REQUEST_RENDER())
  {
    vtkDataObject* piece = vtkPVView::GetDeliveredPiece(inInfo, this);
    if (vtkTreeTessellationBlockMapper::IsForest(piece))
    {
      // The forest mapper draws the forest's leaves; no interactive LOD copy.
      this->Actor->SetEnableLOD(0);
      this->UpdateLeafActor(false);
      return 1;
    }
    // The leaves travel in the tree's delivered piece (a block of it).
    vtkPolyData* leaves = vtkTreeTessellationBlockMapper::FindLeaves(piece);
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
  os << indent << "ForestPiece: " << this->ForestPiece << "\n";
}
