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
 *   material of BarkColor; with BakeNormalMap, TEXCOORD_1 (the mapper's own u, v: the
 *   displacement map's address), TANGENT (dP/du of TEXCOORD_1 orthogonal to the normal,
 *   w the handedness of dP/dv) and a tangent-space normal map baked from the
 *   displacement map (treeremodel::BakeNormalMap), a PNG in the buffer, as the bark
 *   material's normalTexture;
 * - with leaves on input port 1 (vtkTreeRemodeler's port 2, vtkLeafAttacher's output)
 *   and ExportLeaves on, a second primitive on the same skin: the leaf cards (polygons
 *   fanned into triangles), POSITION, NORMAL (the leaves' `Normals`), TEXCOORD_0 (the
 *   leaves' `TextureCoordinates`), JOINTS_0/WEIGHTS_0 from their `BoneIds`/`BoneWeights`
 *   through the same joint merge, and a double-sided material: LeafTexture alpha-masked
 *   (MASK, cutoff 0.5) when given, else LeafColor. The clip poses them with their bones;
 *   each leaf's own flutter (vtkLeafFlutter) is not in it (a clip has no per-leaf
 *   channels); the leaves' bone table must be the mesh's;
 * - a skin with one joint per bone, as a node hierarchy following the bones' parents
 *   (`BoneParent`, the mesh's copy of the skeleton's `ParentBoneId`) under one
 *   `TreeSkeleton` root node. Each joint rests at its bone's start, unrotated; its
 *   inverse bind matrix is the translation by minus that start;
 * - with AnimationDuration > 0, an animation `Wind` sampled from WindAnimator every
 *   1/FramesPerSecond s (LINEAR): a rotation channel per joint, and a translation channel
 *   for the joints whose local translation moves (the root, or a joint whose parent
 *   bone was merged away). A viewer's skin matrices then equal the animator's BonePose.
 *
 * Forests: a vtkPartitionedDataSetCollection on port 0 (vtkTreeRemodeler's forest output,
 * docs/forests.md), its leaves collection (port 2 there) on port 1, block for block. One
 * scene holds every present tree (a block's first partition); a block without one (a failed
 * tree) is skipped and named in a warning. Instances of one `TreeSourceId` (with the same
 * points, triangle count and bone starts, as the remodeler's shallow copies have) share one
 * mesh, its buffers and inverse bind matrices written once; each instance has its own skin,
 * joint hierarchy and root. A skinned mesh node's own transform is ignored (glTF 2.0, 3.7.3),
 * so the instance's root joint node, named after the block, carries `TreePlacement` as its
 * matrix (column-major; omitted where it is the identity) and the mesh node (the block's name
 * and ` mesh`) stays at the scene root, untransformed. The `Wind` animation has channels for
 * every instance, each sampled from WindAnimator with the instance's placement, so each has
 * its own gust phase. A placement that is not a rotation times a positive uniform scale plus
 * a translation (to 1e-6) is an error naming the block. The counts below are then totals:
 * vertices and triangles over the meshes, joints over the skins.
 *
 * MaxJoints caps the joints: the bones of the shortest branches are merged into the bone
 * they leave from (treeremodel::MergeJoints) and the vertices re-weighted. The largest
 * vertex displacement this costs is reported, in the rest pose and over the clip.
 *
 * Errors (vtkErrorMacro, GetErrorCode() non-zero, nothing written): an invalid or
 * non-remodelled input, leaves without bones or with another bone table, more joints
 * than MaxJoints allows, or a file that cannot be written.
 *
 * @sa vtkTreeRemodeler vtkWindAnimator vtkSkinDeformer
 */
#ifndef vtkTreeGLTFWriter_h
#define vtkTreeGLTFWriter_h

#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkSmartPointer.h"          // for the animator
#include "vtkWriter.h"

#include <memory> // for the forest's sources
#include <string> // for Fail
#include <vector> // for the source point ids

class vtkAlgorithmOutput;
class vtkDataObject;
class vtkImageData;
class vtkPartitionedDataSetCollection;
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
  /// The leaves (input port 1, optional): vtkTreeRemodeler's port 2 or vtkLeafAttacher's
  /// output, hung on the bones of the mesh on port 0.
  void SetLeavesConnection(vtkAlgorithmOutput* output);
  void SetLeavesData(vtkDataObject* leaves);
  ///@}

  ///@{
  /// Write the leaves of port 1 as a second primitive. Default: on.
  vtkSetMacro(ExportLeaves, bool);
  vtkGetMacro(ExportLeaves, bool);
  vtkBooleanMacro(ExportLeaves, bool);
  ///@}

  ///@{
  /**
   * The leaf image (RGBA or RGB, 8 bits; e.g. the OBJ's map_Kd/map_d): the leaves'
   * base colour texture, alpha-masked. nullptr: a plain LeafColor material. Default:
   * nullptr.
   */
  void SetLeafTexture(vtkImageData* image);
  vtkGetObjectMacro(LeafTexture, vtkImageData);
  ///@}

  ///@{
  /// Base colour of the leaves without a texture (linear RGB). Default: (0.18, 0.40, 0.10).
  vtkSetVector3Macro(LeafColor, double);
  vtkGetVector3Macro(LeafColor, double);
  ///@}

  ///@{
  /**
   * Bake a tangent-space bark normal map from DisplacementMap and DisplacementScale
   * (treeremodel::BakeNormalMap) and give it to the bark material, addressed by
   * TEXCOORD_1. Default: off.
   */
  vtkSetMacro(BakeNormalMap, bool);
  vtkGetMacro(BakeNormalMap, bool);
  vtkBooleanMacro(BakeNormalMap, bool);
  ///@}

  ///@{
  /**
   * The displacement map the normal map is baked from, as the tessellation mapper and
   * vtkTreeRefinement take it (treeremodel::DisplacementMapFromImage). nullptr: their
   * built-in bark map. Default: nullptr.
   */
  void SetDisplacementMap(vtkImageData* image);
  vtkGetObjectMacro(DisplacementMap, vtkImageData);
  ///@}

  ///@{
  /// The displacement's strength, as the mapper's DisplacementScale. Default: 0.15.
  vtkSetClampMacro(DisplacementScale, double, 0.0, 100.0);
  vtkGetMacro(DisplacementScale, double);
  ///@}

  ///@{
  /// What the last write wrote.
  int GetNumberOfJoints() const { return this->NumberOfJoints; }
  int GetNumberOfMergedBranches() const { return this->NumberOfMergedBranches; }
  vtkIdType GetNumberOfVertices() const { return this->NumberOfVertices; }
  vtkIdType GetNumberOfTriangles() const { return this->NumberOfTriangles; }
  int GetNumberOfKeyframes() const { return this->NumberOfKeyframes; }
  vtkIdType GetNumberOfLeafVertices() const { return this->NumberOfLeafVertices; }
  vtkIdType GetNumberOfLeafTriangles() const { return this->NumberOfLeafTriangles; }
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

  ///@{
  /// Of a forest's last write: the meshes (one per source) and the instances (nodes, skins).
  int GetNumberOfMeshes() const { return this->NumberOfMeshes; }
  int GetNumberOfInstances() const { return this->NumberOfInstances; }
  ///@}

  /// Per written vertex, the input point it copies (vertices are duplicated at the u seam);
  /// of a forest, of its first mesh.
  const std::vector<vtkIdType>& GetSourcePointIds() const { return this->SourcePointIds; }
  /// Of a forest's mesh `mesh` (in the file's order): its bark vertices' source points, and
  /// the block whose tree it was written from. Empty and -1 for a mesh that is not there.
  const std::vector<vtkIdType>& GetSourcePointIds(int mesh) const;
  int GetMeshBlock(int mesh) const;
  /// Per written leaf vertex (the second primitive), the leaf point it copies.
  const std::vector<vtkIdType>& GetLeafSourcePointIds() const { return this->LeafSourcePointIds; }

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
  bool ExportLeaves = true;
  vtkImageData* LeafTexture = nullptr;
  double LeafColor[3] = { 0.18, 0.40, 0.10 };
  bool BakeNormalMap = false;
  vtkImageData* DisplacementMap = nullptr;
  double DisplacementScale = 0.15;

  int NumberOfJoints = 0;
  int NumberOfMergedBranches = 0;
  vtkIdType NumberOfVertices = 0;
  vtkIdType NumberOfTriangles = 0;
  int NumberOfKeyframes = 0;
  double MergeDisplacementRest = 0.0;
  double MergeDisplacementClip = 0.0;
  std::vector<vtkIdType> SourcePointIds;
  vtkIdType NumberOfLeafVertices = 0;
  vtkIdType NumberOfLeafTriangles = 0;
  std::vector<vtkIdType> LeafSourcePointIds;
  int NumberOfMeshes = 0;
  int NumberOfInstances = 0;
  std::vector<std::vector<vtkIdType>> MeshSourcePointIds;
  std::vector<int> MeshBlocks;

private:
  // WriteData's passes, in order; each that can fail reports the error and returns false.
  struct ExportState;    // one tree's (one source's) mesh and skin
  struct ForestInstance; // one placed tree of a forest
  struct ModelFile;      // the glTF model and its buffer
  struct Keyframes;      // one skeleton's clip
  void Fail(const std::string& message, unsigned long code);
  bool ReadSkeleton(ExportState& state, vtkPolyData* input); // checks, bone table, merge
  void BuildBark(ExportState& state);                        // bark vertices, u seam split
  bool CheckLeaves(vtkPolyData* leaves, ExportState& state);
  bool BuildLeaves(ExportState& state, vtkPolyData* leaves); // leaf cards as triangle fans
  // Keyframes of `tree` (the state's tree or an instance of it) and the merge's displacement.
  bool SampleWindClip(ExportState& state, vtkPolyData* tree, Keyframes& clip);
  void WriteForest(vtkPartitionedDataSetCollection* forest, const std::string& file);
  bool CollectInstances(vtkPartitionedDataSetCollection* forest,
    std::vector<ForestInstance>& instances);
  bool BuildSources(std::vector<ForestInstance>& instances,
    std::vector<std::unique_ptr<ExportState>>& sources,
    ModelFile& file);
  bool SampleForestClips(std::vector<ForestInstance>& instances,
    std::vector<std::unique_ptr<ExportState>>& sources);
  void AddForestModel(std::vector<ForestInstance>& instances,
    std::vector<std::unique_ptr<ExportState>>& sources,
    ModelFile& file);
  bool AddBarkMaterial(ExportState& state);
  bool AddLeafMaterial(ExportState& state);
  void WriteModel(ModelFile& model, const std::string& file);
  std::string FailPrefix;                // a forest's tree being written, for its errors
  double ClipProgress[2] = { 0.3, 0.5 }; // the clip's share of the progress: start, span

  vtkTreeGLTFWriter(const vtkTreeGLTFWriter&) = delete;
  void operator=(const vtkTreeGLTFWriter&) = delete;
};

#endif
