// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeRefinement
 * @brief   CPU version of vtkTreeTessellationMapper's refinement: the high-detail mesh.
 *
 * Input: vtkSkinWeighter's output (the arrays the mapper uploads: cell `FaceArea`,
 * `Level`, `FaceBoneOffset`, `FaceBoneCount`; field `FaceBones`, `FaceBoneWeights`,
 * `BoneStart`, `BoneEnd`, `BoneArcLength`, `BoneLevel`, `BoneBranchLength`,
 * `BoneBranchRootWidth`; optional point `TextureCoordinates` for the displacement map).
 *
 * Output: the refined triangles the mapper draws for a viewer at CameraPosition, with
 * point `Normals` (from the refined surface, as the evaluation stage computes them) and
 * cell `SourceFaceId` (the base triangle refined), `Level` and `BranchId` (copied from
 * it). Levels follow the control stage exactly (Expression 2, level falloff, cull
 * distances, an edge takes the larger level of its two faces); the triangle pattern is
 * OpenGL's for `fractional_odd_spacing` triangle patches, so the number of output
 * triangles equals the mapper's GetLastPrimitivesGenerated() at the same view; the new
 * vertices are placed by the evaluation stage's Expression 3 and displacement (the
 * formulas are shared: Core/TreeRefinementMath.h mirrors the GLSL). Vertices on shared
 * base edges are merged: the output is as watertight as the base mesh. Save it as .vtp
 * to use the refined tree elsewhere.
 *
 * Where the input carries field data `BonePose` (vtkWindAnimator, or the user's own:
 * one 12- or 16-component pose per bone), every refined vertex is skinned by it as
 * the evaluation stage skins it: the posed high-detail mesh, comparable with what
 * the mapper draws. Levels are chosen from the rest pose, as on the GPU.
 *
 * The parameters mean what the mapper's of the same name mean, with the same defaults.
 * The actor is taken as untransformed (model = world coordinates).
 *
 * @sa vtkTreeTessellationMapper vtkSkinWeighter
 */
#ifndef vtkTreeRefinement_h
#define vtkTreeRefinement_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

#include <map> // for the cull distances

class vtkImageData;

class TREEREMODELFILTERS_EXPORT vtkTreeRefinement : public vtkPolyDataAlgorithm
{
public:
  static vtkTreeRefinement* New();
  vtkTypeMacro(vtkTreeRefinement, vtkPolyDataAlgorithm);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Position of the viewer (the camera position), in world units: every face's level
   * depends on its centroid's distance from here. Default: (0, 0, 0).
   */
  vtkSetVector3Macro(CameraPosition, double);
  vtkGetVector3Macro(CameraPosition, double);
  ///@}

  ///@{
  /// Largest tessellation level, as the mapper's. Default: 16, clamped to [1, 64].
  vtkSetClampMacro(MaxTessellationLevel, double, 1.0, 64.0);
  vtkGetMacro(MaxTessellationLevel, double);
  ///@}

  ///@{
  /// Distance where Expression 2 reaches 0; 0 means 3 x the input's bounding diagonal.
  /// Default: 0.
  vtkSetClampMacro(MaxTessellationDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(MaxTessellationDistance, double);
  ///@}

  ///@{
  /// Distance beyond which faces are not refined nor displaced; 0 means
  /// MaxTessellationDistance. Default: 0.
  vtkSetClampMacro(TessellationStartDistance, double, 0.0, VTK_DOUBLE_MAX);
  vtkGetMacro(TessellationStartDistance, double);
  ///@}

  ///@{
  /// Weight LevelFalloff^L of branch level L in Expression 2. Default: 0.5.
  vtkSetClampMacro(LevelFalloff, double, 0.0, 1.0);
  vtkGetMacro(LevelFalloff, double);
  ///@}

  ///@{
  /// Faces of branch level `level` farther than `distance` are dropped; 0 (the
  /// default for every level) never drops.
  void SetLevelCullDistance(int level, double distance);
  double GetLevelCullDistance(int level) const;
  void RemoveAllLevelCullDistances();
  ///@}

  ///@{
  /**
   * 0: Expression 1 at the closest point of each bone, never thinner than the base
   * mesh; 1: each base vertex's distance from the bone, interpolated (the mapper's
   * WIDTH_EXPRESSION1 / WIDTH_BASE_MESH). Default: 1.
   */
  vtkSetClampMacro(WidthMode, int, 0, 1);
  vtkGetMacro(WidthMode, int);
  ///@}

  ///@{
  /// Smallest Expression 1 width as a fraction of the root width. Default: 0.05.
  vtkSetClampMacro(MinimumWidthFraction, double, 0.0, 1.0);
  vtkGetMacro(MinimumWidthFraction, double);
  ///@}

  ///@{
  /// Extra weight of a bone one level lower at junctions. Default: 2.
  vtkSetClampMacro(JunctionFalloff, double, 1.0, 1000.0);
  vtkGetMacro(JunctionFalloff, double);
  ///@}

  ///@{
  /// Displacement amplitude as a fraction of the root radius; 0: none. Default: 0.15.
  vtkSetMacro(DisplacementScale, double);
  vtkGetMacro(DisplacementScale, double);
  ///@}

  ///@{
  /**
   * Single-channel displacement map (integer scalars scaled by their type's range,
   * first component). nullptr (the default): the mapper's built-in bark map.
   */
  virtual void SetDisplacementMap(vtkImageData* image);
  vtkGetObjectMacro(DisplacementMap, vtkImageData);
  ///@}

  ///@{
  /// Threads refining faces; 0: all cores. Default: 0.
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  /// Triangles of the last output (what GL_PRIMITIVES_GENERATED counts on the GPU).
  vtkIdType GetNumberOfGeneratedTriangles() const { return this->NumberOfGeneratedTriangles; }

protected:
  vtkTreeRefinement();
  ~vtkTreeRefinement() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double CameraPosition[3] = { 0.0, 0.0, 0.0 };
  double MaxTessellationLevel = 16.0;
  double MaxTessellationDistance = 0.0;
  double TessellationStartDistance = 0.0;
  double LevelFalloff = 0.5;
  std::map<int, double> LevelCullDistances;
  int WidthMode = 1;
  double MinimumWidthFraction = 0.05;
  double JunctionFalloff = 2.0;
  double DisplacementScale = 0.15;
  vtkImageData* DisplacementMap = nullptr;
  int NumberOfThreads = 0;

private:
  vtkTreeRefinement(const vtkTreeRefinement&) = delete;
  void operator=(const vtkTreeRefinement&) = delete;

  vtkIdType NumberOfGeneratedTriangles = 0;
};

#endif
