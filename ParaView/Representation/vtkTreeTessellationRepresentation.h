// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeTessellationRepresentation
 * @brief   ParaView's "Tree Tessellation" representation: the surface, GPU-refined.
 *
 * A vtkGeometryRepresentationWithFaces (ParaView's Surface) whose mapper draws the
 * remodelled tree (Tree Remodel, Tree Skin Weights or Tree Wind output) with
 * vtkTreeTessellationMapper, through vtkTreeTessellationBlockMapper (ParaView hands
 * the mapper multiblock data). Colour, opacity, lighting, transforms and the rest of
 * the Surface properties stay the representation's; the level-of-detail mapper
 * (interaction on large data) draws the decimated mesh as Surface does.
 *
 * The tessellation parameters are forwarded to the mapper; the statistics of its last
 * draw are read back as information properties (the plugin's classes are not Python
 * wrapped).
 *
 * Leaves: where the input is a multiblock holding a leaf block besides the tree (Tree
 * Remodel's Leaves output grouped with its Mesh by Group Datasets, or each posed by its
 * own Tree Wind), the leaves are drawn by a second actor with vtkTreeLeafMapper, skinned
 * by the leaves' BonePose, with the built-in alpha-tested leaf texture, lit on both sides,
 * with the tree's transform. The leaves travel with the tree's data (the same delivered
 * piece), so no second input is needed. `Leaves` switches them on and off (default on);
 * LeafThinningStartDistance thins them with distance (vtkTreeLeafMapper; default 0: off).
 *
 * @sa vtkTreeTessellationMapper
 */
#ifndef vtkTreeTessellationRepresentation_h
#define vtkTreeTessellationRepresentation_h

#include "TreeRemodelParaViewRepresentationModule.h" // for export macro
#include "vtkGeometryRepresentationWithFaces.h"

#include "vtkNew.h" // for the leaf actor and mapper

class vtkActor;
class vtkTreeLeafMapper;
class vtkTreeTessellationBlockMapper;
class vtkTreeTessellationMapper;

class TREEREMODELPARAVIEWREPRESENTATION_EXPORT vtkTreeTessellationRepresentation
  : public vtkGeometryRepresentationWithFaces
{
public:
  static vtkTreeTessellationRepresentation* New();
  vtkTypeMacro(vtkTreeTessellationRepresentation, vtkGeometryRepresentationWithFaces);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// The mapper that draws the tree.
  vtkTreeTessellationMapper* GetTessellationMapper();

  ///@{
  /// Forwarded to vtkTreeTessellationMapper (same names and defaults).
  void SetTessellation(int on);
  int GetTessellation();
  void SetMaxTessellationLevel(double level);
  double GetMaxTessellationLevel();
  void SetMaxTessellationDistance(double distance);
  void SetTessellationStartDistance(double distance);
  void SetLevelFalloff(double falloff);
  void SetDisplacementScale(double scale);
  ///@}

  ///@{
  /// The mapper's statistics of its last draw: not tessellated, not posed and -1
  /// primitives before the first, or where the input was not one polydata.
  int GetLastDrawTessellated();
  int GetLastDrawPosed();
  vtkIdType GetLastPrimitivesGenerated();
  ///@}

  ///@{
  /// Draw the leaf block of the input, if it has one. Default: on.
  void SetLeaves(int on);
  int GetLeaves() { return this->ShowLeaves ? 1 : 0; }
  ///@}

  /// vtkTreeLeafMapper's ThinningStartDistance (world units; 0: no thinning, the default).
  void SetLeafThinningStartDistance(double distance);

  /// Leaves drawn by the last render: 0 before it, with Leaves off or without a leaf block.
  vtkIdType GetLastDrawnLeaves();

  /// The leaf mapper (vtkTreeLeafMapper) and its actor.
  vtkTreeLeafMapper* GetLeafMapper();
  vtkActor* GetLeafActor();

  int ProcessViewRequest(vtkInformationRequestKey* request_type,
    vtkInformation* inInfo,
    vtkInformation* outInfo) override;
  void SetVisibility(bool val) override;

protected:
  vtkTreeTessellationRepresentation();
  ~vtkTreeTessellationRepresentation() override;

  bool AddToView(vtkView* view) override;
  bool RemoveFromView(vtkView* view) override;

private:
  vtkTreeTessellationBlockMapper* GetBlockMapper();
  /// The leaf actor follows the tree actor's transform and visibility.
  void UpdateLeafActor(bool haveLeaves);

  vtkNew<vtkTreeLeafMapper> LeafMapper;
  vtkNew<vtkActor> LeafActor;
  bool ShowLeaves = true;
  bool HaveLeaves = false; // the last delivered piece had a leaf block

  vtkTreeTessellationRepresentation(const vtkTreeTessellationRepresentation&) = delete;
  void operator=(const vtkTreeTessellationRepresentation&) = delete;
};

#endif
