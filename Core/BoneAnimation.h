// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file BoneAnimation.h
 * @brief Bone poses of a remodelled tree: forward kinematics, wind, skinning (no VTK).
 *
 * A pose is one rigid transform per bone that maps the bone (and every point it
 * weighs) from the rest pose to the posed tree, in model coordinates. Poses are
 * built by stacking local rotations from the trunk to the tips along the bone
 * hierarchy (paper, 3.2 and future work): a bone turns about its own start, which
 * lies on its parent bone, so a child follows its parent and no joint opens.
 *
 * Skinning is linear blend skinning with the construction weights of
 * vtkSkinWeighter: a point with bones b_i and weights w_i moves to
 * sum_i w_i P_i(p) / sum_i w_i. The mapper's evaluation stage applies the same
 * formula (SkinPoint in TreeRefinementMath.h mirrors it) to every refined vertex,
 * with the weights interpolated across its base face.
 */
#ifndef treeremodel_BoneAnimation_h
#define treeremodel_BoneAnimation_h

#include <glm/glm.hpp>

#include <array>
#include <string>
#include <vector>

namespace treeremodel
{

/// Rest-pose bone table, as vtkBranchWrapper writes it (BoneStart, BoneEnd, ...).
struct BoneTable
{
  std::vector<glm::vec3> Start, End;
  std::vector<int> Parent; ///< -1 for a root bone (the trunk's first)
  std::vector<int> Level;  ///< branch level of the bone
  std::vector<int> Branch; ///< branch of the bone
  std::vector<float> BranchLength;
  std::vector<float> BranchRootWidth;

  std::size_t size() const { return this->Start.size(); }
};

/// Rest-to-posed transform of one bone: rows of a 3 x 4 matrix [R | t], p' = R p + t.
/// The layout of the `BonePose` array (12 components) and of the mapper's texels.
using BonePose = std::array<float, 12>;

BonePose IdentityPose();
glm::vec3 ApplyPose(const BonePose& pose, glm::vec3 p);
/// The rotation part only (for directions and normals).
glm::vec3 RotateByPose(const BonePose& pose, glm::vec3 d);
/// From a 4 x 4 row-major matrix (its last row is ignored).
BonePose PoseFromMatrix4(const double m[16]);

/// Checks the table (sizes, parents in range, no cycles). Empty error: fine.
std::string CheckBoneTable(const BoneTable& bones);

/// Bones ordered so that every parent comes before its children (the table must
/// pass CheckBoneTable).
std::vector<int> ParentFirstOrder(const BoneTable& bones);

/// Poses from a local rotation per bone (about the bone's rest start, in the rest
/// frame), stacked from the roots to the tips: P_k = P_parent o Rot(start_k, R_k).
std::vector<BonePose> ComposeBonePoses(const BoneTable& bones,
  const std::vector<glm::mat3>& localRotations);

/// The wind animator's settings (vtkWindAnimator documents each).
struct WindParameters
{
  double Strength = 1.0;                 ///< 0: rest pose
  glm::dvec3 Direction{ 1.0, 0.0, 0.0 }; ///< towards where the wind blows
  double GustStrength = 0.6;             ///< gusts add up to this much strength
  double GustFrequency = 0.15;           ///< gusts per second (Hz)
  double SwayFrequency = 0.5;            ///< the trunk's sway (Hz); twigs faster
  double Flexibility = 1.0;              ///< scales every bend
  /// Several trees (several root bones): a gust front crosses the stand downwind at this
  /// speed (world units per second), so neighbours sway alike and distant trees do not.
  double GustFrontSpeed = 4.0;
  unsigned int Seed = 2011; ///< per-branch phases and frequencies
};

/// Strength of the gusts at `time`, in [0, 1] (smooth, deterministic).
double WindGust(const WindParameters& wind, double time);

/// Per bone, the index of its tree: the root bones (Parent < 0) in table order are trees
/// 0, 1, ...; every other bone belongs to its root's tree. The table must pass CheckBoneTable.
std::vector<int> BoneTrees(const BoneTable& bones);

/// Local rotations of every bone at `time`. Each branch bends towards the wind by
/// an angle that grows with its slenderness (length / root width) and its level,
/// spread over its bones by length, and sways (along and across the wind) at a
/// frequency of its own. Several trees each get the gusts at their own time: when the
/// gust front (GustFrontSpeed) reaches their root, plus a jitter of up to half a second
/// of their own. Deterministic for a given seed and time, whatever the
/// number of threads (0: one below 8192 bones, else DefaultThreadCount(), Core/ThreadCount.h).
std::vector<glm::mat3> WindRotations(const BoneTable& bones,
  const WindParameters& wind,
  double time,
  unsigned threads = 0,
  const std::vector<char>* mask = nullptr);

/// ComposeBonePoses(bones, WindRotations(bones, wind, time)).
std::vector<BonePose> WindPoses(const BoneTable& bones, const WindParameters& wind, double time);

/// The bones that drawing the levels <= maximumLevel needs posed: those whose
/// `levels[k]` (empty: bones.Level) is <= maximumLevel, and every ancestor of them (a
/// pose stacks its ancestors'). maximumLevel < 0: every bone. One flag per bone.
std::vector<char> BonesToPose(const BoneTable& bones,
  int maximumLevel,
  const std::vector<int>& levels = std::vector<int>());

/// WindPoses for the bones with mask[k] != 0 only, bit for bit the same as the full
/// WindPoses there (a pose depends on its ancestors only: the mask must hold them, as
/// BonesToPose gives). The other bones get the rest pose. `poses` is resized to the table
/// and reused (no allocation when its size fits).
void WindPoses(const BoneTable& bones,
  const WindParameters& wind,
  double time,
  const std::vector<char>& mask,
  std::vector<BonePose>& poses);

/// What a bone's wind rotation takes from the bone table and the wind's time-independent
/// parameters: its axes, its share of the branch's bend, and its branch's sway clock.
struct BoneWindTerms
{
  glm::dvec3 BendAxis{ 0.0 }, SwayAxis{ 0.0 };
  double Flex = 0.0; ///< the branch's flexibility times this bone's share of it
  int Clock = -1;    ///< index into WindPoseWorkspace::Clocks; -1: a bone that never turns
};

/// A branch's sway clock: what every bone of one branch (of one tree) shares at a time.
struct BranchWindClock
{
  double Frequency = 0.0, Phase = 0.0, CrossPhase = 0.0, Delay = 0.0;
};

/// What posing the same bones frame after frame keeps between frames (vtkWindAnimator
/// holds one per tree), so that a frame allocates nothing and walks only the posed bones.
/// The wind terms are kept while the wind's direction, flexibility, sway frequency, gust
/// front speed and seed stay the same; a frame then turns only what depends on the time.
struct WindPoseWorkspace
{
  std::vector<int> PosedOrder;                          ///< the bones to pose, parents first
  std::vector<std::size_t> Roots;                       ///< the root bones, in table order
  std::vector<int> BoneTree;                            ///< BoneTrees (several roots only)
  glm::dvec3 Up{ 0.0, 0.0, 1.0 };                       ///< the trunk's axis
  std::vector<glm::mat3> Rotations;                     ///< local rotations, in PosedOrder's order
  std::vector<glm::dmat3> Rotation;                     ///< composed rotation per bone
  std::vector<glm::dvec3> Translation;                  ///< composed translation per bone
  std::vector<BoneWindTerms> Terms;                     ///< per posed bone, in PosedOrder's order
  std::vector<BranchWindClock> Clocks;                  ///< one per posed branch
  std::vector<double> ClockForce, ClockBend, ClockSway; ///< per clock, this frame's
  bool TermsValid = false;                              ///< Terms and Clocks hold TermsWind's
  WindParameters TermsWind;                             ///< the wind they were made for
};

/// Prepares `work` to pose the bones with mask[k] != 0 (a mask of another size: every
/// bone; the mask must hold each posed bone's ancestors, as BonesToPose gives), and sets
/// `poses` to the rest pose of every bone: the bones left out keep it.
void PrepareWindPoses(const BoneTable& bones,
  const std::vector<char>& mask,
  WindPoseWorkspace& work,
  std::vector<BonePose>& poses);

/// One frame of the masked WindPoses with a prepared workspace: writes only the posed
/// bones' entries of `poses` (bit for bit those of WindPoses with the same mask).
void WindPoses(const BoneTable& bones,
  const WindParameters& wind,
  double time,
  WindPoseWorkspace& work,
  std::vector<BonePose>& poses);

/// Linear blend skinning of one point by up to `count` bones; ids < 0 and
/// weights <= 0 are skipped. Without any weight the point stays where it is.
glm::vec3 SkinPoint(glm::vec3 p,
  const int* boneIds,
  const float* weights,
  int count,
  const std::vector<BonePose>& poses);

/// The same for a direction (normals): rotation parts blended, then normalised.
glm::vec3 SkinDirection(glm::vec3 d,
  const int* boneIds,
  const float* weights,
  int count,
  const std::vector<BonePose>& poses);

} // namespace treeremodel

#endif
