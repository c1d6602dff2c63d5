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
 * The parameters are the mapper's: one treeremodel::refine::Parameters each.
 * The actor is taken as untransformed (model = world coordinates).
 *
 * Progress is reported between the steps (reading the tables, refining, writing the
 * mesh) and through the refinement itself; an abort (SetAbortExecute) stops it there and
 * makes RequestData fail ("refinement: aborted") with the output empty.
 *
 * @sa vtkTreeTessellationMapper vtkSkinWeighter
 */
#ifndef vtkTreeRefinement_h
#define vtkTreeRefinement_h

#include "TreeRefinementParameters.h" // for the parameters and their accessors
#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkPolyDataAlgorithm.h"

class vtkCellData;
class vtkFieldData;
class vtkImageData;
class vtkPolyData;
namespace treeremodel
{
struct RefinementInput;
struct RefinementParameters;
struct RefinementResult;
}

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

  /**
   * The refinement parameters, shared with vtkTreeTessellationMapper under the same
   * names, defaults and ranges (documented in treeremodel::refine::Parameters,
   * Core/RefinementParameters.h): Set/Get MaxTessellationLevel, MaxTessellationDistance,
   * TessellationStartDistance, LevelFalloff, RoundingLevel (default 1, off; 3: near the
   * viewer a face gets at least that level, area aside, so thin limbs are round), WidthMode
   * (0: Expression 1, 1: base mesh),
   * MinimumWidthFraction, JunctionFalloff, ChildWeightExponent (default 3: a branch's first
   * bone counts only close to it, so the parent stays round), DisplacementScale,
   * DisplacementLevel (default 8:
   * the level at which the bark shows in full, faded in per bone from a quarter of it, so
   * that sparse samples do not alias it), DisplacementBandLimit (default 1: the map is sampled
   * at the mipmap level the bone's faces can carry, an octave below their Nyquist limit;
   * -16: full resolution); SetLevelCullDistance(level,
   * distance), GetLevelCullDistance(level), RemoveAllLevelCullDistances().
   */
  vtkTreeRefinementParametersMacro(Parameters);

  ///@{
  /**
   * Single-channel displacement map, converted as the mapper converts it
   * (treeremodel::DisplacementMapFromImage). nullptr (the default): the mapper's
   * built-in bark map.
   */
  virtual void SetDisplacementMap(vtkImageData* image);
  vtkGetObjectMacro(DisplacementMap, vtkImageData);
  ///@}

  ///@{
  /// Threads refining faces; 0: the thread-count policy's default (every core unless the
  /// application sets another, Core/ThreadCount.h). Default: 0.
  vtkSetClampMacro(NumberOfThreads, int, 0, 1024);
  vtkGetMacro(NumberOfThreads, int);
  ///@}

  ///@{
  /**
   * Also write what skinning and export need, so vtkSkinDeformer and vtkTreeGLTFWriter
   * take the refined mesh: point BoneIds and BoneWeights (the four strongest of the base
   * face's bone weights interpolated at the vertex, as the evaluation stage interpolates
   * them, normalised), TextureCoordinates (interpolated, u unwrapped per face as the mapper
   * does, then wrapped into [0, 1)) and the input's bone table (its `Bone*` field arrays,
   * without `BonePose`). Refine the rest pose for export. Default: off.
   */
  vtkSetMacro(SkinnedOutput, bool);
  vtkGetMacro(SkinnedOutput, bool);
  vtkBooleanMacro(SkinnedOutput, bool);
  ///@}

  /// Triangles of the last output (what GL_PRIMITIVES_GENERATED counts on the GPU).
  vtkIdType GetNumberOfGeneratedTriangles() const { return this->NumberOfGeneratedTriangles; }

protected:
  vtkTreeRefinement();
  ~vtkTreeRefinement() override;

  int RequestData(vtkInformation*, vtkInformationVector**, vtkInformationVector*) override;

  double CameraPosition[3] = { 0.0, 0.0, 0.0 };
  treeremodel::refine::Parameters Parameters;
  vtkImageData* DisplacementMap = nullptr;
  int NumberOfThreads = 0;
  bool SkinnedOutput = false;

private:
  /// The input's points, faces and tables as RefineTree reads them; false (reported)
  /// where its poses do not fit its bones.
  bool GatherInput(vtkPolyData* input, treeremodel::RefinementInput& in);
  static bool GatherMesh(vtkPolyData* input, treeremodel::RefinementInput& in);
  bool GatherBones(vtkFieldData* fields, treeremodel::RefinementInput& in);
  /// Adds the camera and the displacement map to `p`; false (reported) where the map
  /// cannot be sampled at the input's texture coordinates.
  bool PrepareParameters(const treeremodel::RefinementInput& in,
    treeremodel::RefinementParameters& p);
  /// The refined mesh and the cell arrays passed through from the base faces.
  void WriteMesh(const treeremodel::RefinementResult& result,
    vtkCellData* inputCells,
    vtkPolyData* output);
  /// The SkinnedOutput arrays.
  void AddSkin(const treeremodel::RefinementInput& in,
    const treeremodel::RefinementResult& result,
    vtkFieldData* inputFields,
    vtkPolyData* output);

  vtkTreeRefinement(const vtkTreeRefinement&) = delete;
  void operator=(const vtkTreeRefinement&) = delete;

  vtkIdType NumberOfGeneratedTriangles = 0;
};

#endif
