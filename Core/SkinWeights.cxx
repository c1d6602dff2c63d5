// SPDX-License-Identifier: BSD-3-Clause
#include "SkinWeights.h"

#include <algorithm>

namespace treeremodel
{

namespace
{

constexpr int MaxLocal = 16; // influences gathered per vertex before truncation

} // namespace

SkinWeights ComputeSkinWeights(const WrappedMesh& mesh)
{
  SkinWeights out;
  const std::size_t nv = mesh.Points.size();
  out.BoneIds.assign(nv, { { -1, -1, -1, -1 } });
  out.BoneWeights.assign(nv, { { 0.f, 0.f, 0.f, 0.f } });

  std::array<BoneInfluence, MaxLocal> local;
  for (std::size_t v = 0; v < nv && v < mesh.PointInfluences.size(); ++v)
  {
    // Sum duplicates of a bone (a shared vertex can get the same bone twice).
    int n = 0;
    for (const BoneInfluence& in : mesh.PointInfluences[v])
    {
      if (in.Bone < 0 || !(in.Weight > 0.0))
      {
        continue;
      }
      int k = 0;
      while (k < n && local[k].Bone != in.Bone)
      {
        ++k;
      }
      if (k < n)
      {
        local[k].Weight += in.Weight;
      }
      else if (n < MaxLocal)
      {
        local[n++] = in;
      }
    }
    // Largest first; ties by bone id so the result does not depend on insertion order.
    std::sort(local.begin(),
      local.begin() + n,
      [](const BoneInfluence& a, const BoneInfluence& b)
      { return a.Weight != b.Weight ? a.Weight > b.Weight : a.Bone < b.Bone; });
    if (n > 4)
    {
      ++out.TruncatedVertices;
      n = 4;
    }
    double sum = 0.0;
    for (int k = 0; k < n; ++k)
    {
      sum += local[k].Weight;
    }
    for (int k = 0; k < n; ++k)
    {
      out.BoneIds[v][k] = local[k].Bone;
      out.BoneWeights[v][k] = static_cast<float>(local[k].Weight / sum);
    }
  }

  // Per face: the union of its vertices' bones, each with its weight at the 3 corners.
  const std::size_t nf = mesh.Triangles.size();
  out.FaceOffset.resize(nf);
  out.FaceCount.resize(nf);
  out.FaceBones.reserve(3 * nf);
  out.FaceBoneWeights.reserve(3 * nf);
  std::array<std::int32_t, 12> bones;
  for (std::size_t f = 0; f < nf; ++f)
  {
    const auto& tri = mesh.Triangles[f];
    int n = 0;
    for (int c = 0; c < 3; ++c)
    {
      for (int k = 0; k < 4; ++k)
      {
        const std::int32_t bone = out.BoneIds[tri[c]][k];
        if (bone >= 0 && std::find(bones.begin(), bones.begin() + n, bone) == bones.begin() + n)
        {
          bones[n++] = bone;
        }
      }
    }
    out.FaceOffset[f] = static_cast<std::int32_t>(out.FaceBones.size());
    out.FaceCount[f] = n;
    for (int i = 0; i < n; ++i)
    {
      std::array<float, 3> w{ { 0.f, 0.f, 0.f } };
      for (int c = 0; c < 3; ++c)
      {
        for (int k = 0; k < 4; ++k)
        {
          if (out.BoneIds[tri[c]][k] == bones[i])
          {
            w[c] = out.BoneWeights[tri[c]][k];
          }
        }
      }
      out.FaceBones.push_back(bones[i]);
      out.FaceBoneWeights.push_back(w);
    }
  }
  return out;
}

} // namespace treeremodel
