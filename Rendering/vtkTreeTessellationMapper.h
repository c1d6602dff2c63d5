// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeTessellationMapper
 * @brief   Draws a wrapped tree with GPU tessellation (Reynolds et al. 2011, 3.3).
 *
 * The input is vtkSkinWeighter's output: the low-polygon mesh of vtkBranchWrapper
 * with per-face `FaceArea`, `Level`, `FaceBoneOffset`, `FaceBoneCount`, field data
 * `FaceBones`, `FaceBoneWeights` and the bone table `BoneStart`, `BoneEnd`,
 * `BoneArcLength`, `BoneLevel`, `BoneBranchLength`, `BoneBranchRootWidth`
 * (optional point `TextureCoordinates`, used by the displacement map).
 *
 * Each triangle is drawn as a patch of three vertices. A tessellation control
 * stage picks the face's subdivision from Expression 2,
 * `(1 - FaceDistance / MaxTessellationDistance) * (FaceArea / MaxFaceArea) *
 * MaxTessellationLevel`, times a weight per branch level (trunk and large limbs
 * first), clamped to [1, MaxTessellationLevel]; beyond TessellationStartDistance a
 * face is drawn as it is (level 1), and a face whose level has a cull distance
 * (SetLevelCullDistance) that it exceeds gets level 0 and is dropped. An edge
 * takes the larger level of its two faces, so neighbours split it identically.
 * The evaluation stage places every new vertex around each bone of its face (the
 * closest point on the bone gives the direction, Expression 1 the width at that
 * point of the branch), blends these positions by the bone weights interpolated
 * across the face (Expression 3; bones of a lower level fall off more slowly,
 * JunctionFalloff) and adds a single-channel displacement map that fades in with
 * the tessellation level. Normals are taken from the refined surface.
 *
 * Face and bone data live in buffer textures indexed by gl_PrimitiveID and bone
 * id, uploaded once per input change (their layout: Core/TreeTableLayout.h; packed
 * on the CPU by Rendering/TreeTablePacker.h). Camera, actor matrix, vtkProperty colours
 * and VTK lights work as for vtkOpenGLPolyDataMapper: only the vertex stage is
 * replaced, VTK's fragment stage is kept and fed the same varyings
 * (vertexVCVSOutput, normalVCVSOutput, and colours or texture coordinates when it
 * asks for them; cell scalars get the patch id).
 *
 * Where tessellation is switched off, the context is older than OpenGL 4.0 (a
 * warning, once), or the input lacks the arrays, the standard
 * vtkOpenGLPolyDataMapper path draws the base mesh. The same is done for hardware
 * picking, wireframe and points representations, and edge visibility.
 *
 * GetLastPrimitivesGenerated() returns the GL_PRIMITIVES_GENERATED count of the
 * last draw (tessellated triangles, or base triangles on the standard path).
 *
 * The input is checked before anything reads its cells (treeremodel::
 * ValidateRemodelledTree): any input's points and cells, and, where it carries the
 * tables above, their shapes, indices and values. An invalid input (a hostile .vtp)
 * is an error, reported once per change of the input; it is not drawn
 * (GetLastPrimitivesGenerated() is 0) and its bounds are uninitialised.
 *
 * Animation: where the input carries field data `BonePose` (vtkWindAnimator's
 * output, or any array of one rigid rest-to-posed transform per bone: 12
 * components, the rows of [R | t], or 16, a row-major 4 x 4 matrix), or SetBonePoses
 * gives one, the evaluation stage skins every refined vertex with the face's bone
 * weights interpolated at it (exactly each base vertex's own weights at the
 * corners), after rounding, junction blending and displacement in the rest pose, so
 * all three follow the motion. An edge's points depend on its two vertices only, so
 * the posed surface has no cracks. Only the poses are uploaded again when they
 * change (a buffer texture, one frame's worth); the face and bone tables stay. Where the
 * pose array carries vtkWindAnimator::POSED_BONES (the bones not listed hold the identity),
 * a frame costs only the posed bones: their rows are packed and sent (glBufferSubData), and
 * the bounds of the unposed bones are kept while the list stays the same. The
 * levels of detail are chosen from the rest pose. The standard path (no
 * tessellation) draws the rest pose: put vtkSkinDeformer in front of a plain mapper
 * for a posed base mesh.
 *
 * Coordinate shift and scale of the vertex buffer is disabled: the bones are in
 * model coordinates and the refined vertices must be in the same frame. Instead the
 * tables and the shaders multiply model coordinates by a power of two that brings
 * the tree to about unit size, so a tree measured in units of 1e-15 or of 1e20
 * refines as one of unit size (float squares of lengths would under- or overflow).
 *
 * Parts: the tables are packed by TreeTablePacker.h, the culling decided by
 * TreeRunCulling.h and the shader sources assembled by TreeTessellationShaders.h (all
 * without GL); the GL resources and their uploads (tables, level table, displacement map,
 * poses) are TreeGPUTables.h's; the mapper gathers their inputs and draws.
 * VTK 9.1 internals it relies on (re-check them on a VTK upgrade): vtkOpenGLPolyDataMapper's
 * RenderPieceStart/Draw/Finish split, its protected UpdateShaders, BuildShaders,
 * GetNeedToRebuildShaders (which records PrimitiveInfo[LastBoundBO].LastLightComplexity, read
 * by ReplaceShaderNormal), the Set*ShaderParameters calls, VBOBuildState/TempState and
 * CurrentInput; the cell BO layout: Primitives[PrimitiveTris]'s IBO holds 3 indices per
 * triangle in cell order (drawn as patches, so gl_PrimitiveID is the face) and the VBO group's
 * "vertexMC"; vtkOpenGLHelper's Program, VAO, ShaderSourceTime and AttributeUpdateTime;
 * vtkOpenGLShaderCache::ReadyShaderProgram(vtkShaderProgram*) compiling through the program's
 * virtual CompileShader and replacing no template tags. The program is VTK's own where VTK has
 * tessellation stages (9.4 and later) and vtkTreeTessellationProgram before that
 * (Rendering/TreeTessellationProgram.h).
 *
 * @sa vtkSkinWeighter vtkBranchWrapper
 */
#ifndef vtkTreeTessellationMapper_h
#define vtkTreeTessellationMapper_h

#include "TreeRefinementParameters.h"   // for the parameters and their accessors
#include "TreeRemodelRenderingModule.h" // for export macro
#include "vtkDataArray.h"               // for vtkSmartPointer<vtkDataArray>
#include "vtkOpenGLPolyDataMapper.h"
#include "vtkSmartPointer.h" // for members
#include "vtkWeakPointer.h"  // for the query's window

#include <cstdint> // for std::uintptr_t
#include <memory>  // for std::unique_ptr
#include <string>  // for the shader hooks
#include <vector>  // for the input state

class vtkImageData;
class vtkOpenGLRenderWindow;
class vtkShaderProgram;
namespace treeremodel
{
struct CullSphere;
struct DeepestLevelCache;
struct TreeTableSummary;
class TreeGPUTables;
}

class TREEREMODELRENDERING_EXPORT vtkTreeTessellationMapper : public vtkOpenGLPolyDataMapper
{
public:
  static vtkTreeTessellationMapper* New();
  vtkTypeMacro(vtkTreeTessellationMapper, vtkOpenGLPolyDataMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /**
   * Tessellate (on) or draw the base mesh with the standard path (off).
   * Default: on.
   */
  vtkSetMacro(Tessellation, bool);
  vtkGetMacro(Tessellation, bool);
  vtkBooleanMacro(Tessellation, bool);
  ///@}

  /**
   * The refinement parameters, shared with vtkTreeRefinement under the same names,
   * defaults and ranges (documented in treeremodel::refine::Parameters,
   * Core/RefinementParameters.h): Set/Get MaxTessellationLevel, MaxTessellationDistance,
   * TessellationStartDistance, LevelFalloff, RoundingLevel (default 1, off; 3: near the
   * viewer a face gets at least that level, area aside, so thin limbs are round), WidthMode
   * (WidthModes below),
   * MinimumWidthFraction, JunctionFalloff, ChildWeightExponent (default 3: a branch's first
   * bone counts only close to it, so the parent stays round), DisplacementScale,
   * DisplacementLevel (default 8:
   * the level at which the bark shows in full, faded in per bone from a quarter of it, so
   * that sparse samples do not alias it), DisplacementBandLimit (default 1: the map is sampled
   * at the mipmap level the bone's faces can carry, an octave below their Nyquist limit;
   * -16: full resolution); SetLevelCullDistance(level,
   * distance), GetLevelCullDistance(level), RemoveAllLevelCullDistances(). Each change
   * marks the mapper modified, so the level table and vertex buffers are rebuilt.
   */
  vtkTreeRefinementParametersMacro(Parameters);

  enum WidthModes
  {
    /// Expression 1 at the closest point of each bone (the paper)
    WIDTH_EXPRESSION1 = treeremodel::refine::Parameters::WidthExpression1,
    /// only each base vertex's distance from the bone, interpolated (the default)
    WIDTH_BASE_MESH = treeremodel::refine::Parameters::WidthBaseMesh
  };
  void SetWidthModeToExpression1() { this->SetWidthMode(WIDTH_EXPRESSION1); }
  void SetWidthModeToBaseMesh() { this->SetWidthMode(WIDTH_BASE_MESH); }

  ///@{
  /**
   * Single-channel displacement map, addressed by the mesh's texture coordinates
   * (u around the branch, v along it; both repeat), converted by
   * treeremodel::DisplacementMapFromImage. nullptr (the default) uses a built-in
   * procedural bark map (furrows along the branch and noise, 256 x 256).
   */
  virtual void SetDisplacementMap(vtkImageData* image);
  vtkGetObjectMacro(DisplacementMap, vtkImageData);
  ///@}

  ///@{
  /**
   * Bone poses to draw with, instead of the input's `BonePose` field array (one
   * tuple per bone of 12 or 16 components; see the class description), for a
   * simulation that poses bones itself without re-executing the pipeline: change
   * the array's values in place and call Modified() on the array; only the poses
   * are uploaded again at the next render. (Setting another array works too; it
   * does not mark the mapper modified, so the vertex buffers stay.)
   * nullptr (the default): the input's `BonePose`, if any.
   */
  virtual void SetBonePoses(vtkDataArray* poses);
  vtkDataArray* GetBonePoses();
  ///@}

  /// Whether the last draw was skinned with bone poses.
  bool GetLastDrawPosed() const { return this->LastDrawPosed; }

  /**
   * Bones whose poses the last pose upload sent to the GPU: every bone for a full upload;
   * where the poses carry vtkWindAnimator::POSED_BONES, from the second frame of a posed set
   * on, only the posed bones' rows (runs of them, gaps of up to 16 bones sent with them).
   */
  vtkIdType GetLastUploadedPoses() const;

  /**
   * Primitives (triangles) generated by the last draw, from a GL_PRIMITIVES_GENERATED
   * query around it; -1 before the first draw. The query is read when asked for (making the
   * window's context current; this waits for the draw to end) or at the next draw, never in
   * the middle of a frame: a read there would make the GL finish the frame's draws so far.
   */
  vtkIdType GetLastPrimitivesGenerated() const;

  /// Patches the last draw skipped on the CPU: runs of faces of one level (a branch's)
  /// that the control stage would all have culled, so the primitive count is the same.
  vtkIdType GetLastSkippedPatches() const { return this->LastSkippedPatches; }

  /**
   * The deepest branch level that a face (or a leaf, whose twig's level decides) can be
   * drawn at when `ren`'s active camera draws `act` next: a level with a cull distance
   * is counted where the nearest point of any of its patch runs, or of a branch's
   * rest-pose bones of that level, is within that distance (with the draw's float margin), a level
   * without one always. The levels of detail are chosen from the rest pose, so the wind's sway does
   * not change the answer. Conservative: never shallower than what the GPU draws; for
   * vtkWindAnimator::SetMaximumPosedLevel before the frame's update. -1 where it cannot
   * tell (nothing drawn tessellated yet, the input changed since the last draw, the
   * standard path): every level.
   */
  int GetDeepestDrawnLevel(vtkRenderer* ren, vtkActor* act);

  /// Whether the last draw went through the tessellation stages.
  bool GetLastDrawTessellated() const { return this->LastDrawTessellated; }

  /// How many times the face, face-bone and bone tables went to the GPU (once per
  /// change of what they are built from; vtkTreeForestMapper's tests count them).
  vtkIdType GetNumberOfTableUploads() const;

  /// Bounds of the input, grown by the widest branch's radius times
  /// (1 + DisplacementScale): rounding and displacement may leave the base mesh.
  /// Uninitialised for an invalid input.
  void ComputeBounds() override;

  /// Updates and checks the input, then draws it, or nothing where it is invalid.
  void RenderPiece(vtkRenderer* ren, vtkActor* act) override;

  void ReleaseGraphicsResources(vtkWindow* win) override;

protected:
  vtkTreeTessellationMapper();
  ~vtkTreeTessellationMapper() override;

  bool GetNeedToRebuildBufferObjects(vtkRenderer* ren, vtkActor* act) override;
  void RenderPieceStart(vtkRenderer* ren, vtkActor* act) override;
  void RenderPieceDraw(vtkRenderer* ren, vtkActor* act) override;
  void RenderPieceFinish(vtkRenderer* ren, vtkActor* act) override;
  void UpdateShaders(vtkOpenGLHelper& cellBO, vtkRenderer* ren, vtkActor* act) override;
  void ReplaceShaderNormal(std::map<vtkShader::Type, vtkShader*> shaders,
    vtkRenderer* ren,
    vtkActor* act) override;
  void SetMapperShaderParameters(vtkOpenGLHelper& cellBO, vtkRenderer* ren, vtkActor* act) override;

  bool Tessellation = true;
  treeremodel::refine::Parameters Parameters;
  vtkImageData* DisplacementMap = nullptr;

  // Hooks for vtkTreeForestMapper's instanced helper (the shaders' TREE_INSTANCED path).
  /// #define lines added to every stage's header; none here.
  virtual std::string GetShaderDefines() { return std::string(); }
  /// Draws `count` patches from patch `first` (treePrimitiveBase is set); one
  /// glDrawRangeElements here.
  virtual void DrawPatchBatch(std::size_t first, std::size_t count, int numVerts);
  /// One flag per patch run of Tables: 1 where the control stage would cull every face.
  virtual std::vector<char> CulledRuns(vtkRenderer* ren, vtkActor* act);
  /// Checks the input (once per change of it); false, with the error reported once, where
  /// it is not to be drawn.
  bool InputIsValid(vtkPolyData* input);
  /// Whether CurrentInput can be drawn tessellated now (uploads its tables if needed).
  bool CanTessellate(vtkRenderer* ren, vtkActor* act);
  /// Whether this draw goes through the tessellation stages (set in RenderPieceStart).
  bool Tessellating = false;
  /// What drawing needs of the uploaded tables: the patch runs, ModelScale (the power of
  /// two that brings the tree to about unit size on the GPU), levels and bones.
  std::unique_ptr<treeremodel::TreeTableSummary> Tables;

private:
  vtkTreeTessellationMapper(const vtkTreeTessellationMapper&) = delete;
  void operator=(const vtkTreeTessellationMapper&) = delete;

  bool ContextSupportsTessellation(vtkOpenGLRenderWindow* renWin);
  vtkDataArray* CurrentBonePoses(vtkPolyData* input);
  /// Grows Bounds by the bones `bones` lists (nullptr: every bone) under their poses;
  /// false where the input has no posed bone table of the poses' shape.
  bool GrowBoundsByPosedBones(vtkPolyData* input, const std::vector<int>* bones);

  bool BuildTessellationShaders(vtkOpenGLHelper& cellBO, vtkRenderer* ren, vtkActor* act);

  // what the draw in progress does
  bool LastDrawTessellated = false;
  bool LastDrawPosed = false;
  bool Posed = false; // the draw in progress skins with PoseTexture
  // the primitives query of the last draw, read lazily (GetLastPrimitivesGenerated)
  void ReadPrimitivesQuery() const;
  mutable vtkIdType LastPrimitivesGenerated = -1;
  mutable bool PrimitivesQueryPending = false;
  vtkWeakPointer<vtkRenderWindow> PrimitivesQueryWindow;
  vtkIdType LastSkippedPatches = 0;
  unsigned int PrimitivesQuery = 0;

  // the last input check: what it saw (objects and their MTimes) and its verdict
  std::vector<std::uintptr_t> CheckedInputState;
  bool CheckedInputValid = false;

  // ComputeBounds' last result and what it was computed from (GetBounds is called several
  // times a frame, and a posed tree's bounds pass over every bone)
  std::vector<std::uintptr_t> BoundsState;
  double CachedBounds[6];
  // with POSED_BONES: the bounds before the posed bones and the padding, while the mesh, the
  // bone ends and the list stay (an animated frame grows them by the posed bones only)
  std::vector<std::uintptr_t> StaticBoundsState;
  std::vector<int> StaticPosedBones;
  double StaticBounds[6];
  double StaticPad = 0.0;

  // once-only warnings
  bool WarnedNoTessellation = false;
  bool ProgramFailed = false;
  bool TexturesActive = false;

  // the GL resources: the program, and the tables, maps and poses (TreeGPUTables.h)
  vtkSmartPointer<vtkShaderProgram> Program; // with tessellation stages
  std::unique_ptr<treeremodel::TreeGPUTables> GPUTables;
  vtkSmartPointer<vtkDataArray> BonePoses; // SetBonePoses
  // runs of rest-pose bones of one branch (GetDeepestDrawnLevel)
  std::vector<treeremodel::CullSphere> BoneSpheres;
  // per level, a sphere around all its patch runs and bone spheres: a level out of reach
  // skips the test of each of them (a far tree's frame)
  std::vector<treeremodel::CullSphere> LevelSpheres;
  vtkMTimeType BoneSpheresTime = 0;
  std::unique_ptr<treeremodel::DeepestLevelCache> LevelCache; // GetDeepestDrawnLevel's last answer
  int ContextMajor = -1; // GL version of the context last checked
  vtkOpenGLRenderWindow* CheckedWindow = nullptr;
};

#endif
