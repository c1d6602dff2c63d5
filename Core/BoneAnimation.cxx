// SPDX-License-Identifier: BSD-3-Clause
#include "BoneAnimation.h"
#include "ParallelFor.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <tuple>

namespace treeremodel
{
namespace
{
constexpr double Pi = 3.14159265358979323846;

// Per-branch random numbers without state: the same seed, branch and purpose give
// the same value in every frame (splitmix64 finaliser).
double Hash01(unsigned int seed, int branch, int salt)
{
  std::uint64_t x = (static_cast<std::uint64_t>(seed) << 32) ^
    (static_cast<std::uint64_t>(static_cast<std::uint32_t>(branch)) << 8) ^
    static_cast<std::uint64_t>(salt);
  x += 0x9E3779B97F4A7C15ull;
  x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ull;
  x = (x ^ (x >> 27)) * 0x94D049BB133111EBull;
  x ^= x >> 31;
  return static_cast<double>(x >> 11) / static_cast<double>(1ull << 53);
}

glm::dmat3 AxisAngle(glm::dvec3 axis, double angle)
{
  const double c = std::cos(angle), s = std::sin(angle), t = 1.0 - c;
  const double x = axis.x, y = axis.y, z = axis.z;
  // column-major (GLM): m[column][row]
  return glm::dmat3(t * x * x + c,
    t * x * y + s * z,
    t * x * z - s * y,
    t * x * y - s * z,
    t * y * y + c,
    t * y * z + s * x,
    t * x * z + s * y,
    t * y * z - s * x,
    t * z * z + c);
}

glm::dvec3 AnyPerpendicular(glm::dvec3 d)
{
  const glm::dvec3 helper =
    std::fabs(d.x) < 0.9 ? glm::dvec3(1.0, 0.0, 0.0) : glm::dvec3(0.0, 1.0, 0.0);
  return glm::normalize(glm::cross(d, helper));
}

// The trunk's direction: length-weighted sum of the level-0 bones (a tree may be
// Y-up or Z-up).
glm::dvec3 TrunkAxis(const BoneTable& bones)
{
  glm::dvec3 sum(0.0);
  int lowest = 0x7fffffff;
  for (std::size_t k = 0; k < bones.size(); ++k)
  {
    lowest = std::min(lowest, bones.Level[k]);
  }
  for (std::size_t k = 0; k < bones.size(); ++k)
  {
    if (bones.Level[k] == lowest)
    {
      sum += glm::dvec3(bones.End[k]) - glm::dvec3(bones.Start[k]);
    }
  }
  const double l = glm::length(sum);
  return l > 0.0 && std::isfinite(l) ? sum / l : glm::dvec3(0.0, 0.0, 1.0);
}
} // namespace

//------------------------------------------------------------------------------
BonePose IdentityPose()
{
  return BonePose{ { 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0 } };
}

glm::vec3 ApplyPose(const BonePose& m, glm::vec3 p)
{
  // the same order of operations as the evaluation stage's dot(row, vec4(p, 1))
  return glm::vec3(m[0] * p.x + m[1] * p.y + m[2] * p.z + m[3],
    m[4] * p.x + m[5] * p.y + m[6] * p.z + m[7],
    m[8] * p.x + m[9] * p.y + m[10] * p.z + m[11]);
}

glm::vec3 RotateByPose(const BonePose& m, glm::vec3 d)
{
  return glm::vec3(m[0] * d.x + m[1] * d.y + m[2] * d.z,
    m[4] * d.x + m[5] * d.y + m[6] * d.z,
    m[8] * d.x + m[9] * d.y + m[10] * d.z);
}

BonePose PoseFromMatrix4(const double m[16])
{
  BonePose pose;
  for (int i = 0; i < 12; ++i)
  {
    pose[static_cast<std::size_t>(i)] = static_cast<float>(m[i]);
  }
  return pose;
}

//------------------------------------------------------------------------------
std::string CheckBoneTable(const BoneTable& bones)
{
  const std::size_t n = bones.Start.size();
  if (bones.End.size() != n || bones.Parent.size() != n || bones.Level.size() != n ||
    bones.Branch.size() != n || bones.BranchLength.size() != n || bones.BranchRootWidth.size() != n)
  {
    return "the bone table's arrays have different lengths";
  }
  for (std::size_t k = 0; k < n; ++k)
  {
    const int p = bones.Parent[k];
    if (p < -1 || p >= static_cast<int>(n) || p == static_cast<int>(k))
    {
      return "bone " + std::to_string(k) + " has parent " + std::to_string(p) +
        ", which is not another bone of the table";
    }
  }
  // A cycle leaves bones that never reach a root.
  if (ParentFirstOrder(bones).size() != n)
  {
    return "the bone hierarchy has a cycle (a bone is its own ancestor)";
  }
  return std::string();
}

std::vector<int> ParentFirstOrder(const BoneTable& bones)
{
  const int n = static_cast<int>(bones.Parent.size());
  // children lists in CSR form, then a breadth-first walk from the roots
  std::vector<int> first(static_cast<std::size_t>(n) + 1, 0);
  for (int k = 0; k < n; ++k)
  {
    const int p = bones.Parent[static_cast<std::size_t>(k)];
    if (p >= 0 && p < n)
    {
      ++first[static_cast<std::size_t>(p) + 1];
    }
  }
  for (int k = 0; k < n; ++k)
  {
    first[static_cast<std::size_t>(k) + 1] += first[static_cast<std::size_t>(k)];
  }
  std::vector<int> children(static_cast<std::size_t>(first.back()));
  std::vector<int> fill(first.begin(), first.end() - 1);
  std::vector<int> order;
  order.reserve(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
  {
    const int p = bones.Parent[static_cast<std::size_t>(k)];
    if (p >= 0 && p < n)
    {
      children[static_cast<std::size_t>(fill[static_cast<std::size_t>(p)]++)] = k;
    }
    else
    {
      order.push_back(k);
    }
  }
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    const int k = order[i];
    for (int c = first[static_cast<std::size_t>(k)]; c < first[static_cast<std::size_t>(k) + 1];
         ++c)
    {
      order.push_back(children[static_cast<std::size_t>(c)]);
    }
  }
  return order;
}

namespace
{
// ComposeBonePoses into `poses`, for the bones with mask[k] != 0 (null: all); the others
// get the rest pose.
void ComposeMasked(const BoneTable& bones,
  const std::vector<glm::mat3>& localRotations,
  const std::vector<char>* mask,
  std::vector<BonePose>& poses)
{
  const std::size_t n = bones.size();
  // Stacked in double: a twig is the product of a dozen transforms.
  std::vector<glm::dmat3> rotation(n, glm::dmat3(1.0));
  std::vector<glm::dvec3> translation(n, glm::dvec3(0.0));
  for (const int k : ParentFirstOrder(bones))
  {
    const auto kk = static_cast<std::size_t>(k);
    if (mask && !(*mask)[kk])
    {
      continue;
    }
    const glm::dmat3 local =
      kk < localRotations.size() ? glm::dmat3(localRotations[kk]) : glm::dmat3(1.0);
    const glm::dvec3 s(bones.Start[kk]);
    const int p = bones.Parent[kk];
    const glm::dmat3 parentR = p >= 0 ? rotation[static_cast<std::size_t>(p)] : glm::dmat3(1.0);
    const glm::dvec3 parentT = p >= 0 ? translation[static_cast<std::size_t>(p)] : glm::dvec3(0.0);
    // x -> parent(s + local (x - s))
    rotation[kk] = parentR * local;
    translation[kk] = parentR * (s - local * s) + parentT;
  }
  poses.resize(n);
  for (std::size_t k = 0; k < n; ++k)
  {
    BonePose& m = poses[k];
    if (mask && !(*mask)[k])
    {
      m = IdentityPose();
      continue;
    }
    for (int row = 0; row < 3; ++row)
    {
      for (int column = 0; column < 3; ++column)
      {
        m[static_cast<std::size_t>(4 * row + column)] =
          static_cast<float>(rotation[k][column][row]);
      }
      m[static_cast<std::size_t>(4 * row + 3)] = static_cast<float>(translation[k][row]);
    }
  }
}
} // namespace

std::vector<BonePose> ComposeBonePoses(const BoneTable& bones,
  const std::vector<glm::mat3>& localRotations)
{
  std::vector<BonePose> poses;
  ComposeMasked(bones, localRotations, nullptr, poses);
  return poses;
}

//------------------------------------------------------------------------------
double WindGust(const WindParameters& wind, double time)
{
  // Three incommensurate waves, squared so that gusts are short peaks over calm.
  const double f = 2.0 * Pi * wind.GustFrequency * time;
  const double p1 = 2.0 * Pi * Hash01(wind.Seed, -1, 1);
  const double p2 = 2.0 * Pi * Hash01(wind.Seed, -1, 2);
  const double p3 = 2.0 * Pi * Hash01(wind.Seed, -1, 3);
  const double wave =
    0.5 * std::sin(f + p1) + 0.3 * std::sin(2.31 * f + p2) + 0.2 * std::sin(0.43 * f + p3);
  const double g = 0.5 + 0.5 * wave; // [0, 1]
  return g * g;
}

std::vector<int> BoneTrees(const BoneTable& bones)
{
  std::vector<int> tree(bones.size(), 0);
  int trees = 0;
  for (std::size_t k = 0; k < bones.size(); ++k)
  {
    if (bones.Parent[k] < 0)
    {
      tree[k] = trees++;
    }
  }
  for (const int k : ParentFirstOrder(bones))
  {
    const int p = bones.Parent[static_cast<std::size_t>(k)];
    if (p >= 0)
    {
      tree[static_cast<std::size_t>(k)] = tree[static_cast<std::size_t>(p)];
    }
  }
  return tree;
}

namespace
{
// What every bone's wind rotation at one time shares: the trunk's axis, the wind across it,
// and (several trees) each tree's gust-front delay.
struct WindFrame
{
  glm::dvec3 Up, Along;
  std::vector<double> TreeDelay;
  const std::vector<int>* BoneTree = nullptr; // BoneTrees; null or empty for one tree
};

// `roots` the root bones in table order, `boneTree` BoneTrees (only with several roots).
void MakeWindFrame(const BoneTable& bones,
  const WindParameters& wind,
  const glm::dvec3& up,
  const std::vector<std::size_t>& roots,
  WindFrame& frame)
{
  frame.Up = up;
  // the wind blows across the trunk: its component along the trunk bends nothing
  glm::dvec3 along = wind.Direction - glm::dot(wind.Direction, up) * up;
  frame.Along = glm::length(along) > 1e-12 ? glm::normalize(along) : AnyPerpendicular(up);
  // Several trees: the gust front reaches each tree's root in turn, downwind. One tree
  // keeps no delay of its own (its animation does not depend on where it stands).
  frame.TreeDelay.clear();
  if (roots.size() > 1)
  {
    double upwind = std::numeric_limits<double>::infinity();
    for (const std::size_t r : roots)
    {
      upwind = std::min(upwind, glm::dot(glm::dvec3(bones.Start[r]), frame.Along));
    }
    const double speed = std::max(wind.GustFrontSpeed, 1e-9);
    for (std::size_t t = 0; t < roots.size(); ++t)
    {
      const double reach = glm::dot(glm::dvec3(bones.Start[roots[t]]), frame.Along) - upwind;
      const double delay = reach / speed + 0.5 * Hash01(wind.Seed, static_cast<int>(t), 14);
      frame.TreeDelay.push_back(std::isfinite(delay) ? delay : 0.0);
    }
  }
}

std::vector<std::size_t> RootBones(const BoneTable& bones)
{
  std::vector<std::size_t> roots;
  for (std::size_t k = 0; k < bones.size(); ++k)
  {
    if (bones.Parent[k] < 0)
    {
      roots.push_back(k);
    }
  }
  return roots;
}

// What bone k's rotation takes from the table and the wind's fixed parameters; `clock` its
// branch's sway clock. False for a bone that turns nothing (zero length).
bool BoneWindTermsOf(const BoneTable& bones,
  std::size_t k,
  const WindParameters& wind,
  const WindFrame& frame,
  BoneWindTerms& terms,
  BranchWindClock& clock)
{
  const glm::dvec3 d = glm::dvec3(bones.End[k]) - glm::dvec3(bones.Start[k]);
  const double length = glm::length(d);
  const double branchLength = bones.BranchLength[k];
  if (!(length > 0.0) || !(branchLength > 0.0) || !std::isfinite(length))
  {
    return false; // a zero-length bone turns nothing
  }
  const glm::dvec3 dir = d / length;
  glm::dvec3 bendAxis = glm::cross(dir, frame.Along); // turning about it tilts dir downwind
  terms.BendAxis = glm::length(bendAxis) > 1e-6 ? glm::normalize(bendAxis)
                                                : glm::normalize(glm::cross(frame.Up, frame.Along));
  glm::dvec3 swayAxis = frame.Along - glm::dot(frame.Along, dir) * dir; // tilts dir sideways
  terms.SwayAxis = glm::length(swayAxis) > 1e-6 ? glm::normalize(swayAxis) : AnyPerpendicular(dir);

  // How far the whole branch bends (radians at strength 1): slender and
  // high-level branches give more. The bend is spread over the branch's bones by
  // length, so a branch bends the same however finely it is segmented.
  const int branch = bones.Branch[k];
  const int level = std::max(0, bones.Level[k]);
  const double width = std::max(static_cast<double>(bones.BranchRootWidth[k]), 1e-6 * branchLength);
  const double slenderness = std::min(branchLength / width, 1000.0);
  const double flex = std::min(wind.Flexibility * 0.0025 * slenderness * (1.0 + 0.5 * level), 1.5);
  const double share = std::min(length / branchLength, 1.0);
  terms.Flex = flex * share;

  // Each branch sways at its own frequency and phase; thin high levels faster.
  clock.Frequency =
    wind.SwayFrequency * (1.0 + 0.4 * level) * (0.8 + 0.4 * Hash01(wind.Seed, branch, 10));
  clock.Phase = 2.0 * Pi * Hash01(wind.Seed, branch, 11);
  clock.CrossPhase = 2.0 * Pi * Hash01(wind.Seed, branch, 12);
  // the gust front reaches branches at slightly different times
  clock.Delay = 0.5 * Hash01(wind.Seed, branch, 13) +
    (frame.BoneTree && !frame.BoneTree->empty()
        ? frame.TreeDelay[static_cast<std::size_t>((*frame.BoneTree)[k])]
        : 0.0);
  return true;
}

// A clock's force and its bend and sway factors at `time`.
void ClockAt(const BranchWindClock& clock,
  const WindParameters& wind,
  double time,
  double& force,
  double& bend,
  double& sway)
{
  force = wind.Strength * (1.0 + wind.GustStrength * WindGust(wind, time - clock.Delay));
  const double w = 2.0 * Pi * clock.Frequency * time;
  bend = 0.6 + 0.4 * std::sin(w + clock.Phase);
  sway = std::sin(1.37 * w + clock.CrossPhase);
}

// The local rotation from a bone's terms and its clock's factors at some time.
glm::mat3 RotationOf(const BoneWindTerms& terms, double force, double bendFactor, double swayFactor)
{
  const double bend = terms.Flex * force * bendFactor;
  const double sway = terms.Flex * force * 0.25 * swayFactor;
  return glm::mat3(AxisAngle(terms.SwayAxis, sway) * AxisAngle(terms.BendAxis, bend));
}

// The local rotation of bone k at `time`.
glm::mat3 BoneWindRotation(const BoneTable& bones,
  std::size_t k,
  const WindParameters& wind,
  double time,
  const WindFrame& frame)
{
  BoneWindTerms terms;
  BranchWindClock clock;
  if (!BoneWindTermsOf(bones, k, wind, frame, terms, clock))
  {
    return glm::mat3(1.0f);
  }
  double force, bend, sway;
  ClockAt(clock, wind, time, force, bend, sway);
  return RotationOf(terms, force, bend, sway);
}

// Whether terms made for `a` hold for `b`: all but the strengths and the gusts' frequency.
bool SameWindTerms(const WindParameters& a, const WindParameters& b)
{
  return a.Direction == b.Direction && a.Flexibility == b.Flexibility &&
    a.SwayFrequency == b.SwayFrequency && a.GustFrontSpeed == b.GustFrontSpeed && a.Seed == b.Seed;
}

// The workspace's terms and clocks for `wind`: bones of one branch and one tree share a
// clock (of one level too: their frequency, phases and delay are the same numbers).
void MakeWindTerms(const BoneTable& bones, const WindParameters& wind, WindPoseWorkspace& work)
{
  WindFrame frame;
  MakeWindFrame(bones, wind, work.Up, work.Roots, frame);
  frame.BoneTree = &work.BoneTree;
  work.Terms.assign(work.PosedOrder.size(), BoneWindTerms());
  work.Clocks.clear();
  std::map<std::tuple<int, int, int>, int> clockOf; // (tree, branch, level) -> clock
  for (std::size_t i = 0; i < work.PosedOrder.size(); ++i)
  {
    const auto k = static_cast<std::size_t>(work.PosedOrder[i]);
    BranchWindClock clock;
    if (!BoneWindTermsOf(bones, k, wind, frame, work.Terms[i], clock))
    {
      continue;
    }
    const int tree = work.BoneTree.empty() ? 0 : work.BoneTree[k];
    const auto found = clockOf.emplace(std::make_tuple(tree, bones.Branch[k], bones.Level[k]), 0);
    if (found.second)
    {
      found.first->second = static_cast<int>(work.Clocks.size());
      work.Clocks.push_back(clock);
    }
    work.Terms[i].Clock = found.first->second;
  }
  work.ClockForce.resize(work.Clocks.size());
  work.ClockBend.resize(work.Clocks.size());
  work.ClockSway.resize(work.Clocks.size());
  work.TermsWind = wind;
  work.TermsValid = true;
}

// Calls rotate(i) for i in [0, n), split over `threads` (0: one below 8192, else the
// thread-count policy's default, Core/ThreadCount.h).
template<typename Rotate>
void ForEachSplit(std::size_t n, unsigned threads, const Rotate& rotate)
{
  // Bones turn independently: a large tree is split over the cores (the animator runs
  // once per frame, on the render thread).
  if (threads == 0)
  {
    threads = n < 8192 ? 1u : ResolveThreadCount(0);
  }
  ParallelChunks(n,
    threads,
    [&](std::size_t begin, std::size_t end, std::size_t)
    {
      for (std::size_t i = begin; i < end; ++i)
      {
        rotate(i);
      }
    });
}
} // namespace

std::vector<glm::mat3> WindRotations(const BoneTable& bones,
  const WindParameters& wind,
  double time,
  unsigned threads,
  const std::vector<char>* mask)
{
  const std::size_t n = bones.size();
  std::vector<glm::mat3> rotations(n, glm::mat3(1.0f));
  if (wind.Strength == 0.0 || wind.Flexibility == 0.0 || n == 0)
  {
    return rotations; // exactly the rest pose
  }
  const std::vector<std::size_t> roots = RootBones(bones);
  WindFrame frame;
  MakeWindFrame(bones, wind, TrunkAxis(bones), roots, frame);
  const std::vector<int> boneTree = roots.size() > 1 ? BoneTrees(bones) : std::vector<int>();
  frame.BoneTree = &boneTree;
  if (mask && mask->size() != n)
  {
    mask = nullptr;
  }
  ForEachSplit(n,
    threads,
    [&](std::size_t k)
    {
      if (!mask || (*mask)[k])
      {
        rotations[k] = BoneWindRotation(bones, k, wind, time, frame);
      }
    });
  return rotations;
}

std::vector<BonePose> WindPoses(const BoneTable& bones, const WindParameters& wind, double time)
{
  return ComposeBonePoses(bones, WindRotations(bones, wind, time));
}

std::vector<char> BonesToPose(const BoneTable& bones,
  int maximumLevel,
  const std::vector<int>& levels)
{
  const std::size_t n = bones.size();
  if (maximumLevel < 0)
  {
    return std::vector<char>(n, 1);
  }
  const std::vector<int>& level = levels.size() == n ? levels : bones.Level;
  std::vector<char> mask(n, 0);
  for (std::size_t k = 0; k < n; ++k)
  {
    mask[k] = level[k] <= maximumLevel ? 1 : 0;
  }
  // children after parents: walking backwards hands each flag up to the root
  const std::vector<int> order = ParentFirstOrder(bones);
  for (auto it = order.rbegin(); it != order.rend(); ++it)
  {
    const int p = bones.Parent[static_cast<std::size_t>(*it)];
    if (p >= 0 && mask[static_cast<std::size_t>(*it)])
    {
      mask[static_cast<std::size_t>(p)] = 1;
    }
  }
  return mask;
}

void WindPoses(const BoneTable& bones,
  const WindParameters& wind,
  double time,
  const std::vector<char>& mask,
  std::vector<BonePose>& poses)
{
  const std::vector<char>* m = mask.size() == bones.size() ? &mask : nullptr;
  ComposeMasked(bones, WindRotations(bones, wind, time, 0, m), m, poses);
}

void PrepareWindPoses(const BoneTable& bones,
  const std::vector<char>& mask,
  WindPoseWorkspace& work,
  std::vector<BonePose>& poses)
{
  const std::size_t n = bones.size();
  const bool all = mask.size() != n;
  work.PosedOrder.clear();
  for (const int k : ParentFirstOrder(bones))
  {
    if (all || mask[static_cast<std::size_t>(k)])
    {
      work.PosedOrder.push_back(k);
    }
  }
  work.Roots = RootBones(bones);
  work.BoneTree = work.Roots.size() > 1 ? BoneTrees(bones) : std::vector<int>();
  work.Up = TrunkAxis(bones);
  work.Rotations.resize(work.PosedOrder.size());
  work.TermsValid = false; // other bones: their terms are made at the next frame
  work.Rotation.assign(n, glm::dmat3(1.0));
  work.Translation.assign(n, glm::dvec3(0.0));
  poses.assign(n, IdentityPose());
}

void WindPoses(const BoneTable& bones,
  const WindParameters& wind,
  double time,
  WindPoseWorkspace& work,
  std::vector<BonePose>& poses)
{
  const std::vector<int>& order = work.PosedOrder;
  if (wind.Strength == 0.0 || wind.Flexibility == 0.0)
  {
    std::fill(work.Rotations.begin(), work.Rotations.end(), glm::mat3(1.0f));
  }
  else
  {
    if (!work.TermsValid || work.Terms.size() != order.size() ||
      !SameWindTerms(work.TermsWind, wind))
    {
      MakeWindTerms(bones, wind, work);
    }
    // what depends on the time: once per branch, then per bone only its two turns
    for (std::size_t c = 0; c < work.Clocks.size(); ++c)
    {
      ClockAt(work.Clocks[c], wind, time, work.ClockForce[c], work.ClockBend[c], work.ClockSway[c]);
    }
    ForEachSplit(order.size(),
      0,
      [&](std::size_t i)
      {
        const BoneWindTerms& terms = work.Terms[i];
        const auto c = static_cast<std::size_t>(terms.Clock);
        work.Rotations[i] = terms.Clock < 0
          ? glm::mat3(1.0f)
          : RotationOf(terms, work.ClockForce[c], work.ClockBend[c], work.ClockSway[c]);
      });
  }
  // as ComposeMasked, over the posed bones only
  for (std::size_t i = 0; i < order.size(); ++i)
  {
    const auto kk = static_cast<std::size_t>(order[i]);
    const glm::dmat3 local(work.Rotations[i]);
    const glm::dvec3 s(bones.Start[kk]);
    const int p = bones.Parent[kk];
    const glm::dmat3 parentR =
      p >= 0 ? work.Rotation[static_cast<std::size_t>(p)] : glm::dmat3(1.0);
    const glm::dvec3 parentT =
      p >= 0 ? work.Translation[static_cast<std::size_t>(p)] : glm::dvec3(0.0);
    work.Rotation[kk] = parentR * local;
    work.Translation[kk] = parentR * (s - local * s) + parentT;
    BonePose& m = poses[kk];
    for (int row = 0; row < 3; ++row)
    {
      for (int column = 0; column < 3; ++column)
      {
        m[static_cast<std::size_t>(4 * row + column)] =
          static_cast<float>(work.Rotation[kk][column][row]);
      }
      m[static_cast<std::size_t>(4 * row + 3)] = static_cast<float>(work.Translation[kk][row]);
    }
  }
}

//------------------------------------------------------------------------------
namespace
{
// sum_i w_i move(pose_i) over the valid influences, and their weight.
template<typename Move>
float Blend(const int* boneIds,
  const float* weights,
  int count,
  const std::vector<BonePose>& poses,
  const Move& move,
  glm::vec3& sum)
{
  sum = glm::vec3(0.0f);
  float weightSum = 0.0f;
  for (int i = 0; i < count; ++i)
  {
    const int bone = boneIds[i];
    const float w = weights[i];
    if (bone < 0 || static_cast<std::size_t>(bone) >= poses.size() || !(w > 0.0f))
    {
      continue;
    }
    sum += w * move(poses[static_cast<std::size_t>(bone)]);
    weightSum += w;
  }
  return weightSum;
}
} // namespace

glm::vec3 SkinPoint(glm::vec3 p,
  const int* boneIds,
  const float* weights,
  int count,
  const std::vector<BonePose>& poses)
{
  glm::vec3 sum;
  const float weightSum = Blend(
    boneIds, weights, count, poses, [p](const BonePose& m) { return ApplyPose(m, p); }, sum);
  return weightSum > 0.0f ? sum / weightSum : p;
}

glm::vec3 SkinDirection(glm::vec3 d,
  const int* boneIds,
  const float* weights,
  int count,
  const std::vector<BonePose>& poses)
{
  glm::vec3 sum;
  const float weightSum = Blend(
    boneIds, weights, count, poses, [d](const BonePose& m) { return RotateByPose(m, d); }, sum);
  const float l = glm::length(sum);
  return weightSum > 0.0f && l > 0.0f ? sum / l : d;
}

} // namespace treeremodel
