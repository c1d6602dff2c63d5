// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file SkinWeights.h
 * @brief Bone weights known from construction, per vertex and per face (paper 3.2, no VTK).
 */
#ifndef treeremodel_SkinWeights_h
#define treeremodel_SkinWeights_h

#include "BranchWrapper.h"

#include <array>
#include <cstdint>
#include <vector>

namespace treeremodel
{

struct SkinWeights
{
  // Per vertex, at most four bones, weights summing to 1 (unused slots: bone -1, weight 0).
  std::vector<std::array<std::int32_t, 4>> BoneIds;
  std::vector<std::array<float, 4>> BoneWeights;
  /// Vertices that had more than four influences (the four largest were kept).
  std::size_t TruncatedVertices = 0;
  // Per face: every bone influencing any of its three vertices, with its weight at
  // each vertex (0 where it does not reach), packed flat for the GPU:
  // face f's entries are FaceBones[FaceOffset[f] .. FaceOffset[f] + FaceCount[f]).
  std::vector<std::int32_t> FaceOffset;
  std::vector<std::int32_t> FaceCount;
  std::vector<std::int32_t> FaceBones;
  std::vector<std::array<float, 3>> FaceBoneWeights; ///< per entry: weight at vertex 0, 1, 2
};

/// Normalise the construction influences to sum to 1 and build the face lists.
SkinWeights ComputeSkinWeights(const WrappedMesh& mesh);

} // namespace treeremodel
#endif
