// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file SkinExport.h
 * @brief The skin of a remodelled tree as a game engine's skeleton (glTF 2.0), no VTK.
 *
 * glTF skins a vertex by joint world matrices times inverse bind matrices. Each joint here
 * rests at its bone's start with no rotation, so its inverse bind matrix is a translation
 * by minus that start, and a joint's world matrix times it is exactly the bone's
 * rest-to-posed transform (BonePose) when the joint's local transform is
 * W_parent^-1 P_k T(start_k): with the wind's poses that is a constant translation (the
 * bone's start relative to its parent's) and the bone's own local rotation, so a clip
 * needs one rotation channel per joint.
 *
 * Engines cap the joints of one skin: MergeJoints folds the bones of the smallest
 * branches into the parent bone they leave from (a merged branch then moves rigidly with
 * that bone) until few enough are left; JointWeights re-weights the vertices.
 */
#ifndef treeremodel_SkinExport_h
#define treeremodel_SkinExport_h

#include "BoneAnimation.h"
#include "TreeRefinementMath.h" // refine::DisplacementMap

#include <glm/gtc/quaternion.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace treeremodel
{

/// The joints of a skin: the bones kept, and where every bone went.
struct JointMerge
{
  std::vector<int> BoneJoint;   ///< per bone: the joint that carries it
  std::vector<int> JointBone;   ///< per joint: the bone it is (ascending bone ids)
  std::vector<int> JointParent; ///< per joint: its parent joint, -1 for a root
  int MergedBranches = 0;       ///< branches folded into their parents
  std::string Error;            ///< non-empty: impossible (too few joints allowed)
};

/// One joint per bone when `maxJoints` is 0 or at least the number of bones. Otherwise
/// whole branches, shortest first (`BranchLength`; ties: the higher level, then the later
/// branch), are folded into the bone they leave from until at most `maxJoints` joints are
/// left. A root branch (the trunk) is never folded, so fewer joints than its bones is an
/// error naming that minimum. The table must pass CheckBoneTable.
JointMerge MergeJoints(const BoneTable& bones, int maxJoints);

/// The four joints and weights of one vertex: the bones mapped to their joints, weights of
/// the same joint summed, the strongest four kept in decreasing order, normalised to sum 1
/// (a vertex without any weight gets joint 0 with weight 1), joint 0 where the weight is 0
/// (glTF wants unused joints 0). Ids < 0 and weights <= 0 are skipped.
void JointWeights(const int* boneIds,
  const float* weights,
  int count,
  const std::vector<int>& boneJoint,
  std::array<std::uint16_t, 4>& joints,
  std::array<float, 4>& jointWeights);

/// A joint's local transform: p_parent = T + R p_local.
struct JointTransform
{
  glm::dvec3 Translation{ 0.0 };
  glm::dquat Rotation{ 1.0, 0.0, 0.0, 0.0 };
};

/// Each joint's local transform for which its world matrix times its inverse bind matrix
/// (a translation by minus its bone's start) is its bone's pose; `poses` empty: the rest
/// pose (translations only). Rotations are made orthonormal (float poses are not quite).
std::vector<JointTransform> JointLocalTransforms(const BoneTable& bones,
  const JointMerge& joints,
  const std::vector<BonePose>& poses);

/// The skin matrices (joint world times inverse bind, as a glTF viewer computes them) of
/// every joint from local transforms: what a viewer skins with.
std::vector<BonePose> JointSkinMatrices(const BoneTable& bones,
  const JointMerge& joints,
  const std::vector<JointTransform>& local);

/// A tangent-space normal map baked from the refinement's displacement map, texel for
/// texel (row j at v = (j + 0.5) / height, as DisplacementMap::Sample reads it). The
/// refinement moves a point out by scale * (2h - 1) * RootWidth / 2; u goes once round
/// a branch of circumference ~ pi * RootWidth and v one RootWidth per unit, so the
/// surface slopes are (scale / pi) dh/du across and scale dh/dv along (central
/// differences, wrapping as the texture repeats). Each normal is
/// normalize(-slope_u, -slope_v, 1): +X along increasing u, +Y along increasing v,
/// +Z out of the bark (MikkTSpace's frame from the same texture coordinates). A flat
/// map gives (0, 0, 1) everywhere; an empty map gives one texel (0, 0, 1).
struct NormalMap
{
  int Width = 0;
  int Height = 0;
  std::vector<glm::vec3> Normals; ///< unit, row-major, Width * Height
};
NormalMap BakeNormalMap(const refine::DisplacementMap& displacement, double scale);

/// The map as 8-bit RGB, row-major from row 0: (n + 1) / 2 rounded, as glTF stores normals.
std::vector<std::uint8_t> EncodeNormalMap(const NormalMap& map);

} // namespace treeremodel

#endif
