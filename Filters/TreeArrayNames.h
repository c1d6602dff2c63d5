// SPDX-License-Identifier: BSD-3-Clause
// The names of the arrays the filters pass down the chain: the contract between the
// reader, the skeleton, the wrapper, the weighter, the animator, the refinement and the
// mappers. docs/design.md describes each array where its filter writes it. A name used
// in more than one file belongs here, so that the writer and the readers cannot drift.
#ifndef TreeRemodel_TreeArrayNames_h
#define TreeRemodel_TreeArrayNames_h

namespace treeremodel
{
namespace arrays
{
// vtkXfrogReader, port 0 (branch faces) and its branch and section tables
constexpr const char* BranchId = "BranchId";
constexpr const char* Level = "Level";
constexpr const char* CrossSection = "CrossSection";
constexpr const char* BranchName = "BranchName";
constexpr const char* BranchLevel = "BranchLevel";
constexpr const char* BranchSectionOffset = "BranchSectionOffset";
constexpr const char* BranchPieceParent = "BranchPieceParent";
constexpr const char* SectionCenter = "SectionCenter";
constexpr const char* SectionNormal = "SectionNormal";
constexpr const char* SectionWidth = "SectionWidth";
constexpr const char* LevelNames = "LevelNames";
constexpr const char* TreeId = "TreeId";
// vtkXfrogReader, port 1 (leaves)
constexpr const char* LeafId = "LeafId";

// vtkSkeletonExtractor (SkeletonArrays.h): one line per bone, and the branch table
constexpr const char* Width = "Width";
constexpr const char* BoneId = "BoneId";
constexpr const char* ParentBoneId = "ParentBoneId";
constexpr const char* PositionAlongBranch = "PositionAlongBranch";
constexpr const char* NormalizedPosition = "NormalizedPosition";
constexpr const char* BranchParent = "BranchParent";
constexpr const char* BranchTreeId = "BranchTreeId";
constexpr const char* BranchSourceId = "BranchSourceId";
constexpr const char* BranchFirstBone = "BranchFirstBone";
constexpr const char* BranchNumberOfBones = "BranchNumberOfBones";
constexpr const char* BranchLength = "BranchLength";
constexpr const char* BranchRootWidth = "BranchRootWidth";
constexpr const char* BranchMinWidth = "BranchMinWidth";
constexpr const char* BranchMaxWidth = "BranchMaxWidth";
constexpr const char* BranchAttachBone = "BranchAttachBone";
constexpr const char* BranchAttachParameter = "BranchAttachParameter";
constexpr const char* BranchAttachPoint = "BranchAttachPoint";

// vtkQSMReader: the skeleton contract plus the scan's own ids
constexpr const char* MeasuredWidths = "MeasuredWidths";
constexpr const char* QSMCylinderId = "QSMCylinderId";
constexpr const char* QSMCylinderIds = "QSMCylinderIds";
constexpr const char* QSMCylinderCount = "QSMCylinderCount";
constexpr const char* QSMCylinderBone = "QSMCylinderBone";
constexpr const char* QSMBranchId = "QSMBranchId";
constexpr const char* QSMBranchOrder = "QSMBranchOrder";
constexpr const char* QSMBranchFirstCylinderId = "QSMBranchFirstCylinderId";
constexpr const char* QSMOrigin = "QSMOrigin";

// vtkBranchWrapper and vtkSkinWeighter: the mesh and its per-face bone lists
constexpr const char* FaceArea = "FaceArea";
constexpr const char* TextureCoordinates = "TextureCoordinates";
constexpr const char* JointId = "JointId";
constexpr const char* InfluenceBones = "InfluenceBones";
constexpr const char* InfluenceWeights = "InfluenceWeights";
constexpr const char* BaseRing = "BaseRing";
constexpr const char* FaceBoneOffset = "FaceBoneOffset";
constexpr const char* FaceBoneCount = "FaceBoneCount";
constexpr const char* FaceBones = "FaceBones";
constexpr const char* FaceBoneWeights = "FaceBoneWeights";
constexpr const char* SelectedBoneWeight = "SelectedBoneWeight"; // with SelectedBone >= 0
constexpr const char* BoneIds = "BoneIds";
constexpr const char* BoneWeights = "BoneWeights";

// the per-bone table in field data (SkeletonArrays.h, AddBoneTable)
constexpr const char* BoneStart = "BoneStart";
constexpr const char* BoneEnd = "BoneEnd";
constexpr const char* BoneLength = "BoneLength";
constexpr const char* BoneArcLength = "BoneArcLength";
constexpr const char* BoneBranch = "BoneBranch";
constexpr const char* BoneLevel = "BoneLevel";
constexpr const char* BoneParent = "BoneParent";
constexpr const char* BoneBranchLength = "BoneBranchLength";
constexpr const char* BoneBranchWidthRange = "BoneBranchWidthRange";
constexpr const char* BoneBranchRootWidth = "BoneBranchRootWidth";
constexpr const char* BoneTree = "BoneTree";

// vtkWindAnimator: one rigid rest-to-posed transform per bone (12 or 16 components)
constexpr const char* BonePose = "BonePose";

// vtkLeafAttacher: each leaf's bone and where it hangs
constexpr const char* LeafBone = "LeafBone";
constexpr const char* LeafAttachPoint = "LeafAttachPoint";
constexpr const char* LeafAcross = "LeafAcross";
constexpr const char* LeafNormal = "LeafNormal";
constexpr const char* LeafSize = "LeafSize";
constexpr const char* SourceBranchId = "SourceBranchId"; // the reader's BranchId of the leaf

// vtkTreeRefinement's output
constexpr const char* Normals = "Normals";
constexpr const char* SourceFaceId = "SourceFaceId";

// forests (vtkTreeForestReader and every filter that takes its collection; docs/forests.md):
// per tree, in its polydata's field data
constexpr const char* ForestTreeId = "ForestTreeId";
constexpr const char* TreeSourceId = "TreeSourceId";
constexpr const char* TreeSource = "TreeSource";
constexpr const char* TreePlacement = "TreePlacement";
// in the collection's field data
constexpr const char* FailedTrees = "FailedTrees";
constexpr const char* ForestUpAxis = "ForestUpAxis";
} // namespace arrays
} // namespace treeremodel
#endif
