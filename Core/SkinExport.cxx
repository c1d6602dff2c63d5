// SPDX-License-Identifier: BSD-3-Clause
#include "SkinExport.h"

#include <algorithm>
#include <cmath>
#include <numeric>

namespace treeremodel
{
namespace
{
/// Rigid transform [R | t] in double.
struct Rigid
{
  glm::dmat3 R{ 1.0 };
  glm::dvec3 t{ 0.0 };
};

Rigid FromPose(const BonePose& m)
{
  Rigid r;
  for (int i = 0; i < 3; ++i) // row i
  {
    for (int j = 0; j < 3; ++j)
    {
      r.R[j][i] = m[static_cast<std::size_t>(4 * i + j)]; // glm: [column][row]
    }
    r.t[i] = m[static_cast<std::size_t>(4 * i + 3)];
  }
  return r;
}

/// The nearest rotation (polar decomposition by Newton's iteration): a float pose's
/// rotation is orthonormal to ~1e-7 only, and glTF stores unit quaternions.
glm::dmat3 Orthonormal(glm::dmat3 r)
{
  for (int i = 0; i < 4; ++i)
  {
    r = 0.5 * (r + glm::transpose(glm::inverse(r)));
  }
  return r;
}
} // namespace

JointMerge MergeJoints(const BoneTable& bones, int maxJoints)
{
  JointMerge out;
  const int n = static_cast<int>(bones.size());
  std::vector<int> target(static_cast<std::size_t>(n), -1); // merged into (-1: kept)
  int remaining = n;
  if (maxJoints > 0 && n > maxJoints)
  {
    // Branches: their bones, and the bone they leave from (-1 for a root branch).
    int numBranches = 0;
    for (int b : bones.Branch)
    {
      numBranches = std::max(numBranches, b + 1);
    }
    std::vector<std::vector<int>> branchBones(static_cast<std::size_t>(numBranches));
    std::vector<int> attach(static_cast<std::size_t>(numBranches), -1);
    std::vector<char> root(static_cast<std::size_t>(numBranches), 0);
    for (int k = 0; k < n; ++k)
    {
      const int b = bones.Branch[static_cast<std::size_t>(k)];
      if (b < 0)
      {
        continue; // not a branch's bone: stays a joint
      }
      branchBones[static_cast<std::size_t>(b)].push_back(k);
      const int p = bones.Parent[static_cast<std::size_t>(k)];
      if (p < 0)
      {
        root[static_cast<std::size_t>(b)] = 1;
      }
      else if (bones.Branch[static_cast<std::size_t>(p)] != b)
      {
        attach[static_cast<std::size_t>(b)] = p;
      }
    }
    std::vector<int> order;
    for (int b = 0; b < numBranches; ++b)
    {
      if (!root[static_cast<std::size_t>(b)] && attach[static_cast<std::size_t>(b)] >= 0)
      {
        order.push_back(b);
      }
    }
    auto length = [&](int b)
    {
      const int k = branchBones[static_cast<std::size_t>(b)].front();
      return bones.BranchLength.empty() ? 0.0f : bones.BranchLength[static_cast<std::size_t>(k)];
    };
    auto level = [&](int b)
    {
      const int k = branchBones[static_cast<std::size_t>(b)].front();
      return bones.Level.empty() ? 0 : bones.Level[static_cast<std::size_t>(k)];
    };
    std::sort(order.begin(),
      order.end(),
      [&](int a, int b)
      {
        if (length(a) != length(b))
        {
          return length(a) < length(b);
        }
        if (level(a) != level(b))
        {
          return level(a) > level(b);
        }
        return a > b;
      });
    for (const int b : order)
    {
      if (remaining <= maxJoints)
      {
        break;
      }
      for (const int k : branchBones[static_cast<std::size_t>(b)])
      {
        target[static_cast<std::size_t>(k)] = attach[static_cast<std::size_t>(b)];
      }
      remaining -= static_cast<int>(branchBones[static_cast<std::size_t>(b)].size());
      ++out.MergedBranches;
    }
    if (remaining > maxJoints)
    {
      out.Error = "at most " + std::to_string(maxJoints) + " joints asked, but the skin needs " +
        std::to_string(remaining) + " with every branch merged into its parent (the bones of " +
        "the trunk stay)";
      return out;
    }
  }
  // Merge targets are ancestors, so in parent-first order each target is resolved first.
  std::vector<int> representative(static_cast<std::size_t>(n), -1);
  for (const int k : ParentFirstOrder(bones))
  {
    const int t = target[static_cast<std::size_t>(k)];
    representative[static_cast<std::size_t>(k)] =
      t < 0 ? k : representative[static_cast<std::size_t>(t)];
  }
  std::vector<int> jointOfBone(static_cast<std::size_t>(n), -1);
  for (int k = 0; k < n; ++k)
  {
    if (target[static_cast<std::size_t>(k)] < 0)
    {
      jointOfBone[static_cast<std::size_t>(k)] = static_cast<int>(out.JointBone.size());
      out.JointBone.push_back(k);
    }
  }
  out.BoneJoint.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < n; ++k)
  {
    out.BoneJoint[static_cast<std::size_t>(k)] =
      jointOfBone[static_cast<std::size_t>(representative[static_cast<std::size_t>(k)])];
  }
  out.JointParent.resize(out.JointBone.size());
  for (std::size_t j = 0; j < out.JointBone.size(); ++j)
  {
    const int p = bones.Parent[static_cast<std::size_t>(out.JointBone[j])];
    out.JointParent[j] = p < 0 ? -1 : out.BoneJoint[static_cast<std::size_t>(p)];
  }
  return out;
}

void JointWeights(const int* boneIds,
  const float* weights,
  int count,
  const std::vector<int>& boneJoint,
  std::array<std::uint16_t, 4>& joints,
  std::array<float, 4>& jointWeights)
{
  std::array<int, 16> j{};
  std::array<double, 16> w{};
  int used = 0;
  for (int i = 0; i < count && i < 16; ++i)
  {
    if (boneIds[i] < 0 || static_cast<std::size_t>(boneIds[i]) >= boneJoint.size() ||
      !(weights[i] > 0.0f))
    {
      continue;
    }
    const int joint = boneJoint[static_cast<std::size_t>(boneIds[i])];
    int s = 0;
    while (s < used && j[static_cast<std::size_t>(s)] != joint)
    {
      ++s;
    }
    if (s == used)
    {
      j[static_cast<std::size_t>(used++)] = joint;
    }
    w[static_cast<std::size_t>(s)] += weights[i];
  }
  std::array<int, 16> slot;
  std::iota(slot.begin(), slot.begin() + used, 0);
  std::stable_sort(slot.begin(),
    slot.begin() + used,
    [&](int a, int b) { return w[static_cast<std::size_t>(a)] > w[static_cast<std::size_t>(b)]; });
  used = std::min(used, 4);
  double sum = 0.0;
  for (int i = 0; i < used; ++i)
  {
    sum += w[static_cast<std::size_t>(slot[static_cast<std::size_t>(i)])];
  }
  joints.fill(0);
  jointWeights.fill(0.0f);
  if (used == 0 || !(sum > 0.0))
  {
    jointWeights[0] = 1.0f;
    return;
  }
  for (int i = 0; i < used; ++i)
  {
    const auto s = static_cast<std::size_t>(slot[static_cast<std::size_t>(i)]);
    joints[static_cast<std::size_t>(i)] = static_cast<std::uint16_t>(j[s]);
    jointWeights[static_cast<std::size_t>(i)] = static_cast<float>(w[s] / sum);
  }
}

std::vector<JointTransform> JointLocalTransforms(const BoneTable& bones,
  const JointMerge& joints,
  const std::vector<BonePose>& poses)
{
  const std::size_t nj = joints.JointBone.size();
  // World transforms W = P T(start): rotation R, translation R start + t.
  std::vector<Rigid> world(nj);
  for (std::size_t j = 0; j < nj; ++j)
  {
    const auto k = static_cast<std::size_t>(joints.JointBone[j]);
    const glm::dvec3 start(bones.Start[k]);
    Rigid w;
    if (!poses.empty())
    {
      w = FromPose(poses[k]);
      w.R = Orthonormal(w.R);
    }
    w.t = w.R * start + (poses.empty() ? glm::dvec3(0.0) : FromPose(poses[k]).t);
    world[j] = w;
  }
  std::vector<JointTransform> local(nj);
  for (std::size_t j = 0; j < nj; ++j)
  {
    const int p = joints.JointParent[j];
    Rigid l = world[j];
    if (p >= 0)
    {
      const Rigid& wp = world[static_cast<std::size_t>(p)];
      const glm::dmat3 inv = glm::transpose(wp.R);
      l.R = inv * world[j].R;
      l.t = inv * (world[j].t - wp.t);
    }
    local[j].Translation = l.t;
    local[j].Rotation = glm::normalize(glm::quat_cast(l.R));
  }
  return local;
}

std::vector<BonePose> JointSkinMatrices(const BoneTable& bones,
  const JointMerge& joints,
  const std::vector<JointTransform>& local)
{
  const std::size_t nj = joints.JointBone.size();
  std::vector<Rigid> world(nj);
  std::vector<char> done(nj, 0);
  // Parents first: follow each joint's chain up to a resolved ancestor.
  std::vector<std::size_t> chain;
  for (std::size_t j0 = 0; j0 < nj; ++j0)
  {
    chain.clear();
    for (std::size_t j = j0; !done[j];)
    {
      chain.push_back(j);
      const int p = joints.JointParent[j];
      if (p < 0)
      {
        break;
      }
      j = static_cast<std::size_t>(p);
    }
    for (auto it = chain.rbegin(); it != chain.rend(); ++it)
    {
      const std::size_t j = *it;
      const Rigid l{ glm::mat3_cast(local[j].Rotation), local[j].Translation };
      const int p = joints.JointParent[j];
      if (p < 0)
      {
        world[j] = l;
      }
      else
      {
        const Rigid& wp = world[static_cast<std::size_t>(p)];
        world[j] = Rigid{ wp.R * l.R, wp.R * l.t + wp.t };
      }
      done[j] = 1;
    }
  }
  std::vector<BonePose> skin(nj);
  for (std::size_t j = 0; j < nj; ++j)
  {
    const glm::dvec3 start(bones.Start[static_cast<std::size_t>(joints.JointBone[j])]);
    const glm::dvec3 t = world[j].t - world[j].R * start; // W T(-start)
    for (int i = 0; i < 3; ++i)
    {
      for (int c = 0; c < 3; ++c)
      {
        skin[j][static_cast<std::size_t>(4 * i + c)] = static_cast<float>(world[j].R[c][i]);
      }
      skin[j][static_cast<std::size_t>(4 * i + 3)] = static_cast<float>(t[i]);
    }
  }
  return skin;
}

NormalMap BakeNormalMap(const refine::DisplacementMap& displacement, double scale)
{
  NormalMap out;
  const int w = displacement.Width, h = displacement.Height;
  if (w <= 0 || h <= 0 ||
    displacement.Values.size() < static_cast<std::size_t>(w) * static_cast<std::size_t>(h))
  {
    out.Width = out.Height = 1;
    out.Normals.assign(1, glm::vec3(0.0f, 0.0f, 1.0f));
    return out;
  }
  constexpr double pi = 3.14159265358979323846;
  out.Width = w;
  out.Height = h;
  out.Normals.resize(static_cast<std::size_t>(w) * static_cast<std::size_t>(h));
  auto at = [&](int i, int j)
  {
    const int x = (i % w + w) % w, y = (j % h + h) % h;
    return static_cast<double>(
      displacement.Values[static_cast<std::size_t>(y) * static_cast<std::size_t>(w) +
        static_cast<std::size_t>(x)]);
  };
  for (int j = 0; j < h; ++j)
  {
    for (int i = 0; i < w; ++i)
    {
      // Per unit of u and v: one texel is 1 / w of u, 1 / h of v.
      const double dhdu = (at(i + 1, j) - at(i - 1, j)) * 0.5 * w;
      const double dhdv = (at(i, j + 1) - at(i, j - 1)) * 0.5 * h;
      glm::dvec3 n(-scale / pi * dhdu, -scale * dhdv, 1.0);
      const double len = glm::length(n);
      n = std::isfinite(len) && len > 0.0 ? n / len : glm::dvec3(0.0, 0.0, 1.0);
      out.Normals[static_cast<std::size_t>(j) * static_cast<std::size_t>(w) +
        static_cast<std::size_t>(i)] = glm::vec3(n);
    }
  }
  return out;
}

std::vector<std::uint8_t> EncodeNormalMap(const NormalMap& map)
{
  std::vector<std::uint8_t> rgb(3 * map.Normals.size());
  for (std::size_t k = 0; k < map.Normals.size(); ++k)
  {
    for (int c = 0; c < 3; ++c)
    {
      const float v = std::clamp((map.Normals[k][c] + 1.0f) * 0.5f, 0.0f, 1.0f);
      rgb[3 * k + static_cast<std::size_t>(c)] = static_cast<std::uint8_t>(std::lround(255.0f * v));
    }
  }
  return rgb;
}

} // namespace treeremodel
