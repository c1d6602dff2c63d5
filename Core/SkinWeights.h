// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file SkinWeights.h
 * @brief Bone weights known from construction, per vertex and per face (paper 3.2, no VTK).
 *
 * Two ways in: `ComputeSkinWeights(mesh)` returns everything in vectors (tests, small trees);
 * the span functions below read flat arrays and write into caller-provided ones, so a caller
 * holding its own arrays (vtkSkinWeighter: the VTK arrays' raw pointers) copies nothing. The
 * face table is sized in a first pass (`CountFaceBones`) and filled in a second
 * (`FillFaceBones`). Each splits its loop over `threads` threads (0: DefaultThreadCount()).
 */
#ifndef treeremodel_SkinWeights_h
#define treeremodel_SkinWeights_h

#include "BranchWrapper.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace treeremodel
{
class WorkControl;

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
  bool Aborted = false; ///< stopped by its WorkControl: everything above is empty
};

/// Normalise the construction influences to sum to 1 and build the face lists. `control`:
/// optional progress and abort (Core/ParallelFor.h); aborted, the result is empty with
/// Aborted set.
SkinWeights ComputeSkinWeights(const WrappedMesh& mesh,
  int threads = 0,
  WorkControl* control = nullptr);

/// Per vertex: `influenceBones` / `influenceWeights` hold `components` values per point
/// (bone -1 or weight <= 0: unused). Writes 4 bone ids and 4 weights per point into `boneIds`
/// / `boneWeights` (numberOfPoints x 4 each). Returns the number of truncated vertices.
std::size_t ComputeVertexWeights(std::size_t numberOfPoints,
  int components,
  const std::int32_t* influenceBones,
  const float* influenceWeights,
  std::int32_t* boneIds,
  float* boneWeights,
  int threads = 0);

/// Per face of `triangles` (3 point ids each): the number of distinct bones of its corners
/// into `faceCount` and the running offset into `faceOffset` (both numberOfTriangles long).
/// Returns the total number of entries (the size of the FaceBones table).
std::size_t CountFaceBones(std::size_t numberOfTriangles,
  const std::int32_t* triangles,
  const std::int32_t* boneIds,
  std::int32_t* faceOffset,
  std::int32_t* faceCount,
  int threads = 0);

/// Fill the face table sized by CountFaceBones: `faceBones` (one id per entry) and
/// `faceBoneWeights` (3 floats per entry: the bone's weight at corners 0, 1, 2).
void FillFaceBones(std::size_t numberOfTriangles,
  const std::int32_t* triangles,
  const std::int32_t* boneIds,
  const float* boneWeights,
  const std::int32_t* faceOffset,
  std::int32_t* faceBones,
  float* faceBoneWeights,
  int threads = 0);

} // namespace treeremodel
#endif
