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

} // namespace treeremodel

#endif
