// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeGLTFWriter
 * @brief   Writes a remodelled tree as glTF 2.0: skinned mesh, joint hierarchy, wind clip.
 *
 * Input: vtkSkinWeighter's output (or vtkTreeRemodeler's port 0, or a saved `.vtp` of
 * it): triangles, point `BoneIds`/`BoneWeights` (4 each), `TextureCoordinates`, point
 * `BranchId`, and the bone table in field data (`BoneStart`, `BoneEnd`, `BoneParent`,
 * `BoneLevel`, `BoneBranch`, `BoneBranchLength`, `BoneBranchRootWidth`). The input is
 * checked with treeremodel::ValidateRemodelledTree before any index is followed; a mesh
 * without bone arrays (a plain `.vtp`) is refused.
 *
 * Output (through tinygltf): one scene with
 * - a mesh whose bark primitive holds POSITION, NORMAL (the input's, else area-weighted
 *   vertex normals), TEXCOORD_0 (u around the branch, v along it in world units of bark
 *   length, so a tiling bark texture keeps its aspect; vertices are duplicated where u
 *   wraps round, as the mapper's seam fix unwraps it per face), JOINTS_0 and WEIGHTS_0
 *   (4 per vertex, normalised, decreasing, joint 0 where the weight is 0), and a PBR
 *   material of BarkColor. The mesh is built as a list of primitives on one skin, so the
 *   leaves can become a second one;
 * - a skin with one joint per bone, as a node hierarchy following the bones' parents
 *   (`BoneParent`, the mesh's copy of the skeleton's `ParentBoneId`) under one
 *   `TreeSkeleton` root node. Each joint rests at its bone's start, unrotated; its
 *   inverse bind matrix is the translation by minus that start;
 * - with AnimationDuration > 0, an animation `Wind` sampled from WindAnimator every
 *   1/FramesPerSecond s (LINEAR): a rotation channel per joint, and a translation channel
 *   for the joints whose local translation moves (the root, or a joint whose parent
 *   bone was merged away). A viewer's skin matrices then equal the animator's BonePose.
 *
 * MaxJoints caps the joints: the bones of the shortest branches are merged into the bone
 * they leave from (treeremodel::MergeJoints) and the vertices re-weighted. The largest
 * vertex displacement this costs is reported, in the rest pose and over the clip.
 *
 * Errors (vtkErrorMacro, GetErrorCode() non-zero, nothing written): an invalid or
 * non-remodelled input, more joints than MaxJoints allows, or a file that cannot be
 * written.
 *
 * @sa vtkTreeRemodeler vtkWindAnimator vtkSkinDeformer
 */
#ifndef vtkTreeGLTFWriter_h
#define vtkTreeGLTFWriter_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkSmartPointer.h"          // for the animator
#include "vtkWriter.h"

#include <vector> // for the source point ids

class vtkPolyData;
class vtkWindAnimator;

class TREEREMODELFILTERS_EXPORT vtkTreeGLTFWriter : public vtkWriter
{
public:
  static vtkTreeGLTFWriter* New();
  vtkTypeMacro(vtkTreeGLTFWriter, vtkWriter);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// The file to write. Default: none.
  vtkSetStringMacro(FileName);
  vtkGetStringMacro(FileName);
  ///@}

  ///@{
  /**
   * 1: binary glTF (.glb), 0: JSON glTF with the buffer embedded as a data URI (one file
   * either way), -1: by FileName (`.gltf`: JSON, anything else binary). Default: -1.
   */
  vtkSetClampMacro(Binary, int, -1, 1);
  vtkGetMacro(Binary, int);
  ///@}

  ///@{
  /**
   * The most joints the skin may have; 0: one per bone. JOINTS_0 holds 16-bit indices,
   * so a tree of more than 65536 bones needs a cap. Default: 0.
   */
  vtkSetClampMacro(MaxJoints, int, 0, 65536);
  vtkGetMacro(MaxJoints, int);
  ///@}

  ///@{
  /// Length of the wind clip in seconds; 0: no animation. Default: 0.
  vtkSetClampMacro(AnimationDuration, double, 0.0, 3600.0);
  vtkGetMacro(AnimationDuration, double);
  ///@}

  ///@{
  /// Keyframes per second of the clip (the last one lands on the duration). Default: 24.
  vtkSetClampMacro(FramesPerSecond, double, 0.01, 1000.0);
  vtkGetMacro(FramesPerSecond, double);
  ///@}

  ///@{
  /**
   * Make the clip loop without a jump: keyframe t holds the pose at t + D blended
   * towards the pose at t by t / D (D the duration), so the last keyframe equals the
   * first. Default: off (the animator's poses exactly).
   */
  vtkSetMacro(LoopAnimation, bool);
  vtkGetMacro(LoopAnimation, bool);
  vtkBooleanMacro(LoopAnimation, bool);
  ///@}

  /**
   * The animator the clip is sampled from (its WindStrength, Seed, ...; its input is
   * set by the writer). Never null; a default vtkWindAnimator at first.
   */
  vtkWindAnimator* GetWindAnimator();
  void SetWindAnimator(vtkWindAnimator* animator);

  ///@{
  /// Base colour of the bark material (linear RGB). Default: (0.30, 0.20, 0.13).
  vtkSetVector3Macro(BarkColor, double);
  vtkGetVector3Macro(BarkColor, double);
  ///@}

  ///@{
  /// What the last write wrote.
  int GetNumberOfJoints() const { return this->NumberOfJoints; }
  int GetNumberOfMergedBranches() const { return this->NumberOfMergedBranches; }
  vtkIdType GetNumberOfVertices() const { return this->NumberOfVertices; }
  vtkIdType GetNumberOfTriangles() const { return this->NumberOfTriangles; }
  int GetNumberOfKeyframes() const { return this->NumberOfKeyframes; }
  ///@}

  ///@{
  /**
   * The largest distance any vertex moves because of the joint merge (MaxJoints), in
   * model units: in the rest pose (0: the rest pose never moves), and over every keyframe
   * of the clip (0 without a clip or a merge).
   */
  double GetMergeDisplacementRest() const { return this->MergeDisplacementRest; }
  double GetMergeDisplacementClip() const { return this->MergeDisplacementClip; }
  ///@}

  /// Per written vertex, the input point it copies (vertices are duplicated at the u seam).
  const std::vector<vtkIdType>& GetSourcePointIds() const { return this->SourcePointIds; }

protected:
  vtkTreeGLTFWriter();
  ~vtkTreeGLTFWriter() override;

  int FillInputPortInformation(int port, vtkInformation* info) override;
  void WriteData() override;

  char* FileName = nullptr;
  int Binary = -1;
  int MaxJoints = 0;
  double AnimationDuration = 0.0;
  double FramesPerSecond = 24.0;
  bool LoopAnimation = false;
  double BarkColor[3] = { 0.30, 0.20, 0.13 };
  vtkSmartPointer<vtkWindAnimator> WindAnimator;

  int NumberOfJoints = 0;
  int NumberOfMergedBranches = 0;
  vtkIdType NumberOfVertices = 0;
  vtkIdType NumberOfTriangles = 0;
  int NumberOfKeyframes = 0;
  double MergeDisplacementRest = 0.0;
  double MergeDisplacementClip = 0.0;
  std::vector<vtkIdType> SourcePointIds;

private:
  vtkTreeGLTFWriter(const vtkTreeGLTFWriter&) = delete;
  void operator=(const vtkTreeGLTFWriter&) = delete;
};

#endif
