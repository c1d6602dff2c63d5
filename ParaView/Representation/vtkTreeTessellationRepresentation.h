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
 * Forests: where the trees carry the forest arrays (vtkTreeForestReader's, through Tree
 * Remodel or Tree Wind), the mapper draws them all with a vtkTreeForestMapper (see
 * vtkTreeTessellationBlockMapper): each tree at its TreePlacement, with its own distance,
 * level of detail and culling, one table set per source tree. The same properties apply
 * (Leaves and LeafThinningStartDistance to the forest's leaf blocks, grouped with the trees
 * by Group Datasets after Convert To MultiBlock, and matched to them by ForestTreeId); the
 * view's bounds are the placed trees' (as the forest mapper pads them); the interactive
 * level-of-detail copy is not used (it would show the trees unplaced); colouring by an array
 * and hardware selection do not apply to a forest. Under MPI each rank draws the trees it
 * holds and ParaView composites the image.
 *
 * @sa vtkTreeTessellationMapper vtkTreeForestMapper
 */
#ifndef vtkTreeTessellationRepresentation_h
#define vtkTreeTessellationRepresentation_h

#include "TreeRemodelParaViewRepresentationModule.h" // for export macro
#include "vtkGeometryRepresentationWithFaces.h"

#include "vtkNew.h" // for the leaf actor and mapper

class vtkActor;
class vtkTreeForestMapper;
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

  /// The mapper that draws one tree.
  vtkTreeTessellationMapper* GetTessellationMapper();

  /// The mapper that draws a forest.
  vtkTreeForestMapper* GetForestMapper();

  ///@{
  /// Forwarded to vtkTreeTessellationMapper and vtkTreeForestMapper (same names and
  /// defaults).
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
  /// The mappers' level cull distances (SetLevelCullDistance: faces of branch level `level`
  /// farther than `distance` world units are dropped, and the leaves on them); `level` is
  /// rounded, a negative one ignored. None by default. The single tree's leaves take the
  /// bark's.
  void SetLevelCullDistance(double level, double distance);
  void RemoveAllLevelCullDistances();
  ///@}

  ///@{
  /// vtkTreeForestMapper's PerInstanceStatistics: each instance drawn on its own, so that
  /// LastStatistics reports its primitives (slower; for tests and diagnostics). Default: off.
  void SetForestPerInstanceStatistics(int on);
  int GetForestPerInstanceStatistics();
  ///@}

  ///@{
  /// The mapper's statistics of its last draw (a forest's totals): not tessellated, not
  /// posed and -1 primitives before the first, or where the input was neither one polydata
  /// nor a forest.
  int GetLastDrawTessellated();
  int GetLastDrawPosed();
  vtkIdType GetLastPrimitivesGenerated();
  ///@}

  /// The last draw's statistics as JSON, per source tree and per instance for a forest
  /// (vtkTreeTessellationBlockMapper::GetLastStatistics).
  const char* GetLastStatistics();

  ///@{
  /// Draw the leaf block of the input, if it has one. Default: on.
  void SetLeaves(int on);
  int GetLeaves() { return this->ShowLeaves ? 1 : 0; }
  ///@}

  /// vtkTreeLeafMapper's ThinningStartDistance (world units; 0: no thinning, the default).
  void SetLeafThinningStartDistance(double distance);

  /// Leaves drawn by the last render (a forest's in all): 0 before it, with Leaves off or
  /// without a leaf block.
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
  /// The single tree's leaves take the bark's cull distances while it tessellates.
  void SyncLeafCulls();

  vtkNew<vtkTreeLeafMapper> LeafMapper;
  vtkNew<vtkActor> LeafActor;
  bool ShowLeaves = true;
  bool HaveLeaves = false;  // the last delivered piece had a leaf block
  bool ForestPiece = false; // the last piece this rank made for the view is a forest

  vtkTreeTessellationRepresentation(const vtkTreeTessellationRepresentation&) = delete;
  void operator=(const vtkTreeTessellationRepresentation&) = delete;
};

#endif
