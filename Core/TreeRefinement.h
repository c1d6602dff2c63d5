// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file TreeRefinement.h
 * @brief CPU version of vtkTreeTessellationMapper's refinement (paper 3.3, no VTK).
 *
 * Computes every base face's tessellation levels as the control stage does (Expression 2,
 * per-level weight and cull distance, an edge takes the larger level of its two faces),
 * generates the triangle pattern that OpenGL's tessellator generates for a triangle patch
 * with `fractional_odd_spacing` (the evaluation stage's layout), and places each vertex
 * with the evaluation stage's Expression 3 and displacement (TreeRefinementMath.h mirrors
 * the GLSL). The triangle count equals GL_PRIMITIVES_GENERATED of the mapper at the same
 * view; vertex positions along a fractional edge follow the GL rules, whose free choice
 * (where the two short segments sit) is made symmetric around the edge's middle.
 *
 * Vertices are shared: base vertices between all their faces, edge vertices between the
 * two faces of the edge (both split it with the same level), so the output is watertight
 * where the base mesh is.
 */
#ifndef treeremodel_TreeRefinement_h
#define treeremodel_TreeRefinement_h

#include "BoneAnimation.h"
#include "RefinementParameters.h"
#include "TreeRefinementMath.h"

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace treeremodel
{
class WorkControl;

/// vtkSkinWeighter's output, as the mapper uploads it.
struct RefinementInput
{
  std::vector<glm::vec3> Points;
  std::vector<glm::vec2> TCoords; ///< optional (empty: 0); the displacement map needs them
  std::vector<std::array<std::int64_t, 3>> Faces;
  std::vector<float> FaceArea;
  std::vector<int> FaceLevel;
  std::vector<int> FaceBoneOffset;
  std::vector<int> FaceBoneCount;
  std::vector<int> FaceBones;
  std::vector<glm::vec3> FaceBoneWeights;
  std::vector<glm::vec3> BoneStart, BoneEnd;
  std::vector<glm::vec2> BoneArcLength;
  std::vector<float> BoneLevel, BoneBranchLength, BoneBranchRootWidth;
  /// One per bone (the `BonePose` array), or empty for the rest pose: every refined
  /// vertex is then skinned as the evaluation stage skins it (refine::Skin).
  std::vector<BonePose> BonePoses;
};

/// What RefineTree reads: the mapper's parameters (distances in world units, 0: the
/// mapper's defaults), the viewer and the displacement map.
struct RefinementParameters : refine::Parameters
{
  RefinementParameters() = default;
  explicit RefinementParameters(const refine::Parameters& shared)
    : refine::Parameters(shared)
  {
  }

  glm::dvec3 CameraPosition{ 0.0 };
  refine::DisplacementMap Displacement; ///< empty: the built-in bark map (256 x 256)
  int MaxTessGenLevel = 64;             ///< GL_MAX_TESS_GEN_LEVEL
};

/// Levels of one face as the control stage writes them (0: culled).
struct FaceTessellation
{
  float Inner = 1.0f;
  std::array<float, 3> Outer{ { 1.0f, 1.0f, 1.0f } }; ///< edge k is opposite vertex k
};

struct RefinementResult
{
  std::vector<glm::vec3> Points;
  std::vector<glm::vec3> Normals;
  std::vector<std::array<std::int64_t, 3>> Triangles;
  std::vector<std::int64_t> SourceFace; ///< per triangle: the base face it refines
  /// Per vertex: a base face it lies on and its barycentric coordinates there (the
  /// evaluation stage's gl_TessCoord), from which its skin weights interpolate. A vertex on
  /// a shared edge gets the same weights from either face (they depend on the edge only).
  std::vector<std::int64_t> VertexFace;
  std::vector<glm::vec3> VertexBarycentric;
  std::vector<FaceTessellation> Levels;          ///< per base face
  std::vector<std::uint8_t> DisplacementCorners; ///< per base face (see DisplacementCorners)
  std::string Error;                             ///< non-empty: the input was rejected
};

/// Per face, the neighbour across edge k (opposite vertex k), -1 on a boundary.
std::vector<std::array<std::int64_t, 3>> FaceNeighbours(
  const std::vector<std::array<std::int64_t, 3>>& faces);

/// Per face, one bit per corner (bit k: vertex k) saying whether the displacement map
/// may show there. The evaluation stage unwraps u per face (refine::FixSeam); where the
/// two faces of an edge unwrap it differently (u half the branch apart: tip apexes,
/// junction rings twisted against the parent's), they would sample the map along
/// different paths and the surface would crack. Such an edge's two vertices get 0, so
/// the displacement fades to nothing along it, from both sides alike.
std::vector<std::uint8_t> DisplacementCorners(const std::vector<std::array<std::int64_t, 3>>& faces,
  const std::vector<glm::vec2>& tcoords,
  const std::vector<std::array<std::int64_t, 3>>& neighbours);

/// Segments OpenGL gives an edge of level `level` with fractional_odd_spacing
/// (clamped to [1, max - 1] for an even max, rounded up to odd).
int OddSegments(float level, int maxTessGenLevel);

/// Triangles OpenGL generates for one triangle patch with these levels and
/// fractional_odd_spacing: 0 if culled, 1 if all levels round to 1; otherwise
/// outer segments + 6 K^2 - 2 with inner segments m = 2K + 1 (an inner 1 with an outer
/// above 1 counts as 1 + epsilon, so m = 3).
std::int64_t PatchTriangleCount(const FaceTessellation& levels, int maxTessGenLevel);

/// Control stage levels of every face (exactly the GPU's formula, in float).
std::vector<FaceTessellation> ComputeFaceLevels(const RefinementInput& input,
  const RefinementParameters& parameters,
  std::string& error);

/// The whole refinement: levels, pattern, Expression 3 placement. `threads` 0:
/// DefaultThreadCount() (Core/ThreadCount.h). `control`: optional progress and abort
/// (Core/ParallelFor.h); aborted, the result is empty with Error "refinement: aborted".
RefinementResult RefineTree(const RefinementInput& input,
  const RefinementParameters& parameters,
  unsigned threads = 0,
  WorkControl* control = nullptr);

} // namespace treeremodel

#endif
