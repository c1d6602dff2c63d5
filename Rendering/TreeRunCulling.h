// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeTessellationMapper's culling decisions on the CPU, from plain inputs: which patch
// runs the control stage would drop whole (CulledRuns) and the deepest branch level a draw
// can reach (DeepestDrawnLevel). No GL and no renderer: the mapper passes the model-to-eye
// matrix (the camera's model-view times the actor's matrix), the cull distances and the
// spheres, and draws what this decides (private to the module).
//
// VTK 9.1 internals relied on: none beyond vtkMatrix4x4's static products on row-major
// double[16]. The tests here mirror the control stage's (glsl/vtkTreeTessellationTCS.glsl):
// a face is culled where its centroid's eye-space distance exceeds its level's cull
// distance; both sides keep a relative margin of 1e-4 for the stage's float arithmetic.
#ifndef TreeRemodel_TreeRunCulling_h
#define TreeRemodel_TreeRunCulling_h

#include "RefinementParameters.h"       // for treeremodel::refine::Parameters
#include "TreeRemodelRenderingModule.h" // for export macro
#include "TreeTablePacker.h"            // for treeremodel::PatchRun

#include <vector>

namespace treeremodel
{
/// A sphere of some branch level, in model coordinates.
struct CullSphere
{
  int Level = 0;
  double Centre[3] = { 0.0, 0.0, 0.0 };
  double Radius = 0.0;
};

/// The rest-pose bones, as the mapper reads them from the input's field data.
struct CullBones
{
  std::vector<double> Starts, Ends; ///< 3 per bone
  std::vector<double> Levels;       ///< per bone, as stored (clamped to the tables' levels)
  std::vector<double> Branches;     ///< per bone; bones past its end are of branch 0
};

/// The largest stretch of the linear part of a row-major 4x4 matrix (its largest column norm).
TREEREMODELRENDERING_EXPORT double LargestStretch(const double modelToEye[16]);

/// Whether a sphere may hold a point within `cull` of the eye (the eye-space origin): cull <=
/// 0 (no cull distance) always; else whether the nearest point of the sphere, its centre's
/// eye distance less stretch * radius, is not beyond cull * (1 + 1e-4).
TREEREMODELRENDERING_EXPORT bool SphereWithinCull(const double modelToEye[16],
  double stretch,
  const double centre[3],
  double radius,
  double cull);

/// One flag per run: 1 where the control stage would cull every face (its level has a cull
/// distance and the run's sphere lies wholly beyond it). Conservative, so that skipping the
/// flagged runs leaves the primitive count as it is. All 0 without cull distances.
TREEREMODELRENDERING_EXPORT std::vector<char> CulledRuns(const std::vector<PatchRun>& runs,
  const double modelToEye[16],
  const refine::Parameters& parameters);

/// Each run's cull distance (its level's; 0 where none), for CullRunsInto.
TREEREMODELRENDERING_EXPORT std::vector<double> RunCullDistances(const std::vector<PatchRun>& runs,
  const refine::Parameters& parameters);

/// CulledRuns with each run's cull distance given (RunCullDistances), for many draws of one
/// tree under one set of parameters (the forest mapper's instances): `culled` gets one flag
/// per run; returns whether any run is drawn.
TREEREMODELRENDERING_EXPORT bool CullRunsInto(const std::vector<PatchRun>& runs,
  const double modelToEye[16],
  const std::vector<double>& cullDistances,
  std::vector<char>& culled);

/// Spheres around runs of at most 16 bones of one level and one branch: leaves are culled
/// with their bone's level at their attach point, which lies on the bone.
TREEREMODELRENDERING_EXPORT std::vector<CullSphere> BoneRunSpheres(const CullBones& bones,
  int numLevels);

/// Per level (index = level), a sphere about all its runs and bone spheres: the middle of
/// their centres and a radius that holds them all; a level with none is a point at 0.
TREEREMODELRENDERING_EXPORT std::vector<CullSphere> LevelSpheres(const std::vector<PatchRun>& runs,
  const std::vector<CullSphere>& boneSpheres,
  int numLevels);

/// The deepest level a face or leaf can be drawn at: a level with a cull distance counts
/// where a run or bone sphere of it is within that distance (SphereWithinCull), a level
/// without one always; 0 where nothing deeper counts. `levelSpheres` (LevelSpheres) lets a
/// level wholly beyond its distance skip the test of each of its spheres.
TREEREMODELRENDERING_EXPORT int DeepestDrawnLevel(const std::vector<PatchRun>& runs,
  const std::vector<CullSphere>& boneSpheres,
  const std::vector<CullSphere>& levelSpheres,
  int numLevels,
  const double modelToEye[16],
  const refine::Parameters& parameters);

/// DeepestDrawnLevel's last answer, for a caller that asks every frame: kept while the
/// model-to-eye matrix is the same to the bit and the two stamps of the state it came from
/// (the caller's: the tables' and the parameters' times) are the same.
struct DeepestLevelCache
{
  bool Valid = false;
  double ModelToEye[16] = {};
  unsigned long long Stamps[2] = { 0, 0 };
  int Level = -1;

  /// The kept level where the matrix and stamps match, else -2.
  int Find(const double modelToEye[16], unsigned long long stampA, unsigned long long stampB) const;
  void Store(const double modelToEye[16],
    unsigned long long stampA,
    unsigned long long stampB,
    int level);
};
} // namespace treeremodel

#endif
