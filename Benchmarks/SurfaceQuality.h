// SPDX-License-Identifier: BSD-3-Clause
// Surface-quality measures of a refined tree (issue 20): how creased, how round and how
// noisy the close-up surface is. Used by `treeremodel-bench surface`.
#ifndef TreeRemodelSurfaceQuality_h
#define TreeRemodelSurfaceQuality_h

#include <string>

class vtkPolyData;

namespace treebench
{

struct SurfaceQuality
{
  long long Edges = 0;          // interior edges measured (two faces each, away from tips)
  long long EdgesAbove20 = 0;   // dihedral angle above 20 degrees
  long long EdgesAbove40 = 0;   // ... above 40
  long long EdgesAbove60 = 0;   // ... above 60
  int SectionsCut = 0;          // mid-bone sections of levels 0-2 measured
  double WorstRoundness = 0.0;  // (max - min) / mean radius, worst section
  double MedianRoundness = 0.0; // the same, median section
  double TrunkRoundness = 0.0;  // worst section on level 0
  double LimbRoundness = 0.0;   // worst section on levels 1-2

  double CreaseFraction() const { return Edges > 0 ? double(EdgesAbove40) / Edges : 0.0; }
};

/// Measures `refined` (vtkTreeRefinement's output, vertices merged) against the bone table
/// of `base` (the weighted base mesh: BoneStart, BoneEnd, BoneParent, BoneBranch, BoneLevel,
/// BoneArcLength, BoneBranchLength, BoneBranchWidthRange).
///  - Creases: the angle between the normals of the two triangles at each edge. Edges within
///    a root width of a branch's tip are left out (a tip closes the tube: it must bend).
///  - Roundness: the refined surface cut by the plane through each bone's middle, across the
///    bone, on levels 0-2. Only the closed loop around the bone counts, and only where no
///    child's opening crosses the cut.
/// False, with `error`, where the tables are missing.
bool MeasureSurface(vtkPolyData* base, vtkPolyData* refined, SurfaceQuality& q, std::string& error);

}

#endif
