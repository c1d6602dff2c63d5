// SPDX-License-Identifier: BSD-3-Clause
#include "SkinWeights.h"
#include "ParallelFor.h"

#include <algorithm>

namespace treeremodel
{

namespace
{

constexpr int MaxLocal = 16; // influences gathered per vertex before truncation

/// Contiguous chunks for a loop of n items: small loops stay on the caller's thread.
std::size_t Chunks(std::size_t n, int threads)
{
  return PartCount(n, threads, 65536);
}

/// Distinct bones of a face's corners, in corner then slot order.
inline int FaceUnion(const std::int32_t* tri, const std::int32_t* boneIds, std::int32_t* bones)
{
  int n = 0;
  for (int c = 0; c < 3; ++c)
  {
    const std::int32_t* ids = boneIds + 4 * static_cast<std::size_t>(tri[c]);
    for (int k = 0; k < 4; ++k)
    {
      const std::int32_t bone = ids[k];
      if (bone >= 0 && std::find(bones, bones + n, bone) == bones + n)
      {
        bones[n++] = bone;
      }
    }
  }
  return n;
}

} // namespace

std::size_t ComputeVertexWeights(std::size_t numberOfPoints,
  int components,
  const std::int32_t* influenceBones,
  const float* influenceWeights,
  std::int32_t* boneIds,
  float* boneWeights,
  int threads)
{
  std::vector<std::size_t> truncated(std::size_t{ ResolveThreadCount(threads) } + 1, 0);
  ParallelChunks(numberOfPoints,
    Chunks(numberOfPoints, threads),
    [&](std::size_t begin, std::size_t end, std::size_t chunk)
    {
      std::size_t count = 0;
      std::array<BoneInfluence, MaxLocal> local;
      for (std::size_t v = begin; v < end; ++v)
      {
        // Sum duplicates of a bone (a shared vertex can get the same bone twice).
        int n = 0;
        const std::int32_t* ib = influenceBones + static_cast<std::size_t>(components) * v;
        const float* iw = influenceWeights + static_cast<std::size_t>(components) * v;
        for (int c = 0; c < components; ++c)
        {
          const int bone = ib[c];
          const double weight = iw[c];
          if (bone < 0 || !(weight > 0.0))
          {
            continue;
          }
          int k = 0;
          while (k < n && local[k].Bone != bone)
          {
            ++k;
          }
          if (k < n)
          {
            local[k].Weight += weight;
          }
          else if (n < MaxLocal)
          {
            local[n++] = { bone, weight };
          }
        }
        // Largest first; ties by bone id so the result does not depend on insertion order.
        // (Insertion sort: n is at most a few.)
        for (int i = 1; i < n; ++i)
        {
          const BoneInfluence x = local[i];
          int j = i;
          for (; j > 0 &&
               (local[j - 1].Weight != x.Weight ? local[j - 1].Weight < x.Weight
                                                : local[j - 1].Bone > x.Bone);
               --j)
          {
            local[j] = local[j - 1];
          }
          local[j] = x;
        }
        if (n > 4)
        {
          ++count;
          n = 4;
        }
        double sum = 0.0;
        for (int k = 0; k < n; ++k)
        {
          sum += local[k].Weight;
        }
        std::int32_t* ids = boneIds + 4 * v;
        float* ws = boneWeights + 4 * v;
        for (int k = 0; k < 4; ++k)
        {
          ids[k] = k < n ? local[k].Bone : -1;
          ws[k] = k < n ? static_cast<float>(local[k].Weight / sum) : 0.f;
        }
      }
      truncated[chunk] = count;
    });
  std::size_t total = 0;
  for (const std::size_t c : truncated)
  {
    total += c;
  }
  return total;
}

std::size_t CountFaceBones(std::size_t numberOfTriangles,
  const std::int32_t* triangles,
  const std::int32_t* boneIds,
  std::int32_t* faceOffset,
  std::int32_t* faceCount,
  int threads)
{
  // Counts (and chunk-local offsets) in parallel, then each chunk shifted by the entries of
  // the chunks before it.
  const std::size_t slots = std::size_t{ ResolveThreadCount(threads) } + 1;
  std::vector<std::size_t> chunkEntries(slots, 0), chunkBegin(slots, 0), chunkEnd(slots, 0);
  ParallelChunks(numberOfTriangles,
    Chunks(numberOfTriangles, threads),
    [&, triangles, boneIds, faceOffset, faceCount](
      std::size_t begin, std::size_t end, std::size_t chunk)
    {
      std::int32_t bones[12];
      std::size_t offset = 0;
      for (std::size_t f = begin; f < end; ++f)
      {
        const int n = FaceUnion(triangles + 3 * f, boneIds, bones);
        faceCount[f] = n;
        faceOffset[f] = static_cast<std::int32_t>(offset);
        offset += static_cast<std::size_t>(n);
      }
      chunkEntries[chunk] = offset;
      chunkBegin[chunk] = begin;
      chunkEnd[chunk] = end;
    });
  std::size_t total = chunkEntries[0];
  std::vector<std::size_t> shift(slots, 0);
  for (std::size_t c = 1; c < slots; ++c)
  {
    shift[c] = total;
    total += chunkEntries[c];
  }
  ParallelChunks(numberOfTriangles,
    Chunks(numberOfTriangles, threads),
    [&](std::size_t begin, std::size_t end, std::size_t chunk)
    {
      const auto s = static_cast<std::int32_t>(shift[chunk]);
      if (s != 0)
      {
        for (std::size_t f = begin; f < end; ++f)
        {
          faceOffset[f] += s;
        }
      }
    });
  return total;
}

void FillFaceBones(std::size_t numberOfTriangles,
  const std::int32_t* triangles,
  const std::int32_t* boneIds,
  const float* boneWeights,
  const std::int32_t* faceOffset,
  std::int32_t* faceBones,
  float* faceBoneWeights,
  int threads)
{
  ParallelChunks(numberOfTriangles,
    Chunks(numberOfTriangles, threads),
    [=](std::size_t begin, std::size_t end, std::size_t)
    {
      std::int32_t bones[12];
      std::int32_t ids[12];
      float ws[12];
      for (std::size_t f = begin; f < end; ++f)
      {
        const std::int32_t* tri = triangles + 3 * f;
        for (int c = 0; c < 3; ++c)
        {
          const std::size_t p = 4 * static_cast<std::size_t>(tri[c]);
          std::copy_n(boneIds + p, 4, ids + 4 * c);
          std::copy_n(boneWeights + p, 4, ws + 4 * c);
        }
        int n = 0;
        for (int k = 0; k < 12; ++k)
        {
          if (ids[k] >= 0 && std::find(bones, bones + n, ids[k]) == bones + n)
          {
            bones[n++] = ids[k];
          }
        }
        std::int32_t* outBones = faceBones + faceOffset[f];
        float* outWeights = faceBoneWeights + 3 * static_cast<std::size_t>(faceOffset[f]);
        for (int i = 0; i < n; ++i)
        {
          float w[3] = { 0.f, 0.f, 0.f };
          for (int k = 0; k < 12; ++k)
          {
            if (ids[k] == bones[i])
            {
              w[k >> 2] = ws[k];
            }
          }
          outBones[i] = bones[i];
          outWeights[3 * i] = w[0];
          outWeights[3 * i + 1] = w[1];
          outWeights[3 * i + 2] = w[2];
        }
      }
    });
}

SkinWeights ComputeSkinWeights(const WrappedMesh& mesh, int threads, WorkControl* control)
{
  // Progress after each of the three passes; an abort leaves the weights empty.
  const WorkRange work(control);
  SkinWeights out;
  const auto stop = [&]
  {
    out = SkinWeights();
    out.Aborted = true;
    return out;
  };
  if (!work.Report(0.0))
  {
    return stop();
  }
  const std::size_t nv = std::min(mesh.Points.size(),
    std::min(mesh.PointInfluenceBones.size(), mesh.PointInfluenceWeights.size()));
  out.BoneIds.assign(mesh.Points.size(), { { -1, -1, -1, -1 } });
  out.BoneWeights.assign(mesh.Points.size(), { { 0.f, 0.f, 0.f, 0.f } });
  out.TruncatedVertices = ComputeVertexWeights(nv,
    MaxPointInfluences,
    mesh.PointInfluenceBones.empty() ? nullptr : mesh.PointInfluenceBones[0].data(),
    mesh.PointInfluenceWeights.empty() ? nullptr : mesh.PointInfluenceWeights[0].data(),
    out.BoneIds.empty() ? nullptr : out.BoneIds[0].data(),
    out.BoneWeights.empty() ? nullptr : out.BoneWeights[0].data(),
    threads);

  if (!work.Report(0.4))
  {
    return stop();
  }

  // Per face: the union of its vertices' bones, each with its weight at the 3 corners.
  const std::size_t nf = mesh.Triangles.size();
  out.FaceOffset.resize(nf);
  out.FaceCount.resize(nf);
  if (nf == 0)
  {
    return work.Report(1.0) ? out : stop();
  }
  const std::int32_t* tris = mesh.Triangles[0].data();
  const std::size_t ne = CountFaceBones(
    nf, tris, out.BoneIds[0].data(), out.FaceOffset.data(), out.FaceCount.data(), threads);
  if (!work.Report(0.6))
  {
    return stop();
  }
  out.FaceBones.resize(ne);
  out.FaceBoneWeights.resize(ne);
  if (ne > 0)
  {
    FillFaceBones(nf,
      tris,
      out.BoneIds[0].data(),
      out.BoneWeights[0].data(),
      out.FaceOffset.data(),
      out.FaceBones.data(),
      out.FaceBoneWeights[0].data(),
      threads);
  }
  return work.Report(1.0) ? out : stop();
}

} // namespace treeremodel
