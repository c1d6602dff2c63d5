// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeLeafMapper
 * @brief   Draws the leaves of a remodelled tree, skinned on the GPU by the bark's poses.
 *
 * Input: vtkLeafAttacher's output (vtkTreeRemodeler's port 2), optionally through
 * vtkWindAnimator, which adds field `BonePose`: point `BoneIds`/`BoneWeights` (4 each) and
 * the bone table. The vertex stage moves each point and its normal by linear blend
 * skinning with the poses (uploaded to a buffer texture, 3 texels per bone, when the array
 * or its MTime changes), as vtkSkinDeformer does on the CPU; everything else (lighting,
 * texture, colour, the actor's property and shader replacements) is
 * vtkOpenGLPolyDataMapper's. Without `BonePose`, or with poses or point bones that do
 * not fit the bone table, the rest pose is drawn (a warning once per input change). An
 * animated frame costs only its posed bones, as vtkTreeTessellationMapper's does: with
 * vtkWindAnimator::POSED_BONES on the poses, their rows alone are packed and sent
 * (GetLastUploadedPoses).
 *
 * Level of detail (on the vertex stage, from the camera's distance to each leaf's rest
 * attach point, cell `LeafAttachPoint`): a leaf whose bone's level (`LeafBone`, field
 * `BoneLevel`) has a cull distance closer than that goes with its twig (SetLevelCullDistance,
 * as vtkTreeTessellationMapper's; CopyLevelCullDistances takes the bark's), and beyond
 * ThinningStartDistance the leaves are thinned into fewer, larger cards that keep the crown's
 * covered area, each card growing or fading continuously about its attach point
 * (treeremodel::LeafCardScale, Core/LeafAttachment.h, with a stable per-leaf rank from
 * `LeafId`). A dropped leaf's card collapses onto its attach point and draws no pixel.
 * Leaves without `LeafAttachPoint` are neither thinned nor culled. The last draw's count of
 * leaves drawn and their total card area are reported. Distances are in world units (the
 * model distance times the actor matrix's largest stretch), as vtkTreeTessellationMapper's
 * cull distances are, so a scaled actor's leaves still go with its twigs.
 *
 * Coordinate shift and scale is off: the poses act on model coordinates.
 *
 * @sa vtkLeafAttacher vtkWindAnimator vtkSkinDeformer vtkTreeTessellationMapper
 */
#ifndef vtkTreeLeafMapper_h
#define vtkTreeLeafMapper_h

#include "TreeRemodelRenderingModule.h" // for export macro
#include "vtkOpenGLPolyDataMapper.h"
#include "vtkSmartPointer.h" // for vtkSmartPointer

#include <cstdint> // for the checked states
#include <map>     // for the cull distances
#include <memory>  // for std::unique_ptr
#include <string>  // for the checks' errors
#include <vector>  // for the per-leaf level-of-detail data

class vtkActor;
class vtkFloatArray;
class vtkPolyData;
class vtkTexture;
class vtkTextureObject;
class vtkTreeTessellationMapper;
namespace treeremodel
{
class PoseUpload;
}

class TREEREMODELRENDERING_EXPORT vtkTreeLeafMapper : public vtkOpenGLPolyDataMapper
{
public:
  static vtkTreeLeafMapper* New();
  vtkTypeMacro(vtkTreeLeafMapper, vtkOpenGLPolyDataMapper);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  /// Whether the last draw was skinned with the input's BonePose (false before any draw).
  bool GetLastDrawPosed() const { return this->LastDrawPosed; }

  /// Bone poses sent to the GPU by the last draw that changed them: every bone, or, from the
  /// second frame of poses that carry vtkWindAnimator::POSED_BONES with the same list, only
  /// (the runs around) the posed bones, whose rows alone are repacked (the others hold the
  /// identity); 0 for the rest pose.
  vtkIdType GetLastUploadedPoses() const;

  ///@{
  /// Thinning with distance: beyond ThinningStartDistance (world units; <= 0 turns thinning
  /// off) the kept share of leaves falls as (start / distance)^ThinningExponent, never below
  /// ThinningMinimumFraction, and each leaf fades out over ThinningFadeWidth (relative to the
  /// kept share) of rank. Defaults: 0 (off), 2 (a kept card keeps its size on screen), 0.1,
  /// 0.25. See treeremodel::LeafThinningOptions.
  vtkSetMacro(ThinningStartDistance, double);
  vtkGetMacro(ThinningStartDistance, double);
  vtkSetClampMacro(ThinningExponent, double, 0.0, 8.0);
  vtkGetMacro(ThinningExponent, double);
  vtkSetClampMacro(ThinningMinimumFraction, double, 0.001, 1.0);
  vtkGetMacro(ThinningMinimumFraction, double);
  vtkSetClampMacro(ThinningFadeWidth, double, 0.01, 4.0);
  vtkGetMacro(ThinningFadeWidth, double);
  ///@}

  ///@{
  /// Leaves whose bone's level is `level` are not drawn beyond `distance` (world units, from
  /// the camera to the leaf's attach point); <= 0 removes the level's cull. Default: none.
  /// CopyLevelCullDistances takes the tessellation mapper's (levels 0 .. 63), so the leaves
  /// go with their twigs.
  void SetLevelCullDistance(int level, double distance);
  double GetLevelCullDistance(int level) const;
  void RemoveAllLevelCullDistances();
  void CopyLevelCullDistances(vtkTreeTessellationMapper* bark);
  ///@}

  /// Leaves (distinct `LeafId`) drawn by the last draw, i.e. neither culled nor thinned
  /// away (0 before any draw).
  vtkIdType GetLastDrawnLeafCount() const { return this->LastDrawnLeafCount; }

  /// The sum of the squared card scales of the last draw's leaves: their covered area in
  /// full-size leaves (the count of leaves not culled, to the rank sequence's accuracy,
  /// whatever the thinning).
  double GetLastDrawnCardArea() const { return this->LastDrawnCardArea; }

  /// Leaves of the last draw that no cull removed (thinned or not).
  vtkIdType GetLastUnculledLeafCount() const { return this->LastUnculledLeafCount; }

  /// Triangles of the last draw's leaves (a polygon of n vertices counts n - 2).
  vtkIdType GetLastDrawnLeafTriangles() const { return this->LastDrawnLeafTriangles; }

  /// Leaves a draw from `ren`'s camera now would draw (after culling and thinning), counted
  /// on the CPU from the leaves of the last draw, without updating the input; -1 when that
  /// is not known (no draw yet, or the input's cells, leaf arrays or the culls changed
  /// since). Lets an animation skip posing leaves that would all be culled.
  vtkIdType CountLeavesToDraw(vtkRenderer* ren, vtkActor* act);

  /// A new built-in leaf texture (the caller owns it): 64 x 128 RGBA, v from the stalk (0)
  /// to the tip (1), u across, as vtkLeafAttacher lays its texture coordinates; green with a
  /// lighter midrib, alpha 255 inside the outline (a short stalk, then a pointed ellipse) and
  /// 0 outside.
  static vtkTexture* NewBuiltInLeafTexture();

  /// Sets `actor` up to draw leaves: `texture` (null: the built-in leaf), alpha-tested (a
  /// fragment under alpha 0.5 is discarded) in the opaque pass, so leaves have correct depth
  /// against the bark; white (the texture's colour), lit on both sides.
  static void SetUpLeafActor(vtkActor* actor, vtkTexture* texture);

  void ReleaseGraphicsResources(vtkWindow* window) override;

protected:
  vtkTreeLeafMapper();
  ~vtkTreeLeafMapper() override;

  /// GLSL lines put before the vertex stage's declarations (a subclass's #defines; the
  /// forest mapper's instanced leaves define TREE_LEAF_INSTANCED).
  virtual std::string GetShaderDefines() { return std::string(); }
  /// Sets the last draw's counts (GetLastDrawnLeafCount ...) for a draw from `ren`'s camera.
  virtual void CountDrawnLeaves(vtkRenderer* ren, vtkActor* act);
  /// Zeroes the counts; then adds those of one copy of the leaves seen from `eye` (model
  /// coordinates), model distances times `toWorld`: the leaves that copy draws.
  void ResetLeafCounts();
  vtkIdType AccumulateLeafCounts(const double eye[3], double toWorld);
  /// With FlutterAttributes on, the level-of-detail input also gets point `LeafFlutter`
  /// (the unit flutter axis `LeafAcross`, zero without one, and the leaf's flutter phase for
  /// FlutterSeed, treeremodel::FlutterPoint's), for a subclass that flutters on the GPU.
  void SetFlutterAttributes(bool on, unsigned int seed);
  bool FlutterAttributes = false;
  unsigned int FlutterSeed = 2011;

  void RenderPieceStart(vtkRenderer* ren, vtkActor* act) override;
  void RenderPieceFinish(vtkRenderer* ren, vtkActor* act) override;
  void ReplaceShaderValues(std::map<vtkShader::Type, vtkShader*> shaders,
    vtkRenderer* ren,
    vtkActor* act) override;
  void SetMapperShaderParameters(vtkOpenGLHelper& cellBO, vtkRenderer* ren, vtkActor* act) override;

private:
  vtkTreeLeafMapper(const vtkTreeLeafMapper&) = delete;
  void operator=(const vtkTreeLeafMapper&) = delete;

  void UpdatePoses(vtkRenderer* ren);
  /// The input with the per-point level-of-detail attributes (`LeafLOD`: attach point and
  /// rank; `LeafCullDistance`), rebuilt when the input or the culls change.
  vtkPolyData* UpdateLODInput(vtkPolyData* input);
  /// The camera's position in the actor's model coordinates.
  void EyeInModel(vtkRenderer* ren, vtkActor* act, double eye[3]) const;
  /// What the per-leaf level-of-detail data of `input` depend on (not its points).
  vtkMTimeType LODKey(vtkPolyData* input) const;

  double ThinningStartDistance = 0.0;
  double ThinningExponent = 2.0;
  double ThinningMinimumFraction = 0.1;
  double ThinningFadeWidth = 0.25;
  std::map<int, double> CullDistances;
  vtkTimeStamp CullTime;

  // Level of detail: the augmented input, its per-point arrays, and per leaf (on the CPU,
  // for the count) the attach point, rank and cull distance.
  vtkSmartPointer<vtkPolyData> LODInput;
  vtkSmartPointer<vtkFloatArray> LODPointArray;
  vtkSmartPointer<vtkFloatArray> CullPointArray;
  vtkSmartPointer<vtkFloatArray> FlutterPointArray;
  vtkMTimeType LODInputMTime = 0;
  vtkPolyData* LODSource = nullptr; // identity only
  vtkMTimeType LODArraysKey = 0;
  std::vector<double> LeafAttach; // 3 per leaf
  std::vector<double> LeafRanks;
  std::vector<double> LeafCulls;
  std::vector<vtkIdType> LeafTriangles;
  vtkIdType LastDrawnLeafCount = 0;
  vtkIdType LastUnculledLeafCount = 0;
  vtkIdType LastDrawnLeafTriangles = 0;
  double LastDrawnCardArea = 0.0;

  // the last checks of the points and of their bones: what they saw and their errors
  std::vector<std::uintptr_t> CheckedPointsState;
  std::string CheckedPointsError;
  std::vector<std::uintptr_t> CheckedBonesState;
  std::string CheckedBonesError;
  // the pose table on the GPU (full or, with POSED_BONES, partial uploads)
  std::unique_ptr<treeremodel::PoseUpload> Poses;
  vtkDataArray* PoseArray = nullptr; // identity only: never dereferenced unless current
  vtkMTimeType PoseArrayMTime = 0;
  vtkMTimeType InputMTime = 0;
  bool Posed = false;
  bool LastDrawPosed = false;
  bool Warned = false;
};

#endif
