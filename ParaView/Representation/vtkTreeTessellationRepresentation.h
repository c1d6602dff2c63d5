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
 * @sa vtkTreeTessellationMapper
 */
#ifndef vtkTreeTessellationRepresentation_h
#define vtkTreeTessellationRepresentation_h

#include "TreeRemodelParaViewRepresentationModule.h" // for export macro
#include "vtkGeometryRepresentationWithFaces.h"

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

protected:
  vtkTreeTessellationRepresentation();
  ~vtkTreeTessellationRepresentation() override;

private:
  vtkTreeTessellationBlockMapper* GetBlockMapper();

  vtkTreeTessellationRepresentation(const vtkTreeTessellationRepresentation&) = delete;
  void operator=(const vtkTreeTessellationRepresentation&) = delete;
};

#endif
