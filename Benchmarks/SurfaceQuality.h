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
  // Where the edges above 40 degrees lie (each counted in the first class that holds):
  // beside a base face the refinement left at level 1, on a face several bones blend
  // (junctions, knuckles), or on a refined one-bone face; and across two base faces
  // (Border) or inside one patch.
  long long CreasesLevel1 = 0;
  long long CreasesBlend = 0;
  long long CreasesJunction = 0;  // of CreasesBlend: the face's bones belong to several branches
  long long EdgesJunction = 0;    // all measured edges beside such a face
  long long EdgesByLevel[5] = {}; // measured edges by the branch level of their first face (4: 4+)
  long long CreasesByLevel[5] = {}; // ... of them above 40 degrees
  long long CreasesOneBone = 0;
  long long CreasesBorder = 0;
  // The worst section's cause: the fewest refined triangles per base face among the
  // triangles it cuts, and the most bones on one of those faces.
  int WorstSectionFewestTriangles = 0;
  int WorstSectionMostBones = 0;
  // ... and (max - min) / mean distance of those faces' base corners from the bone: the
  // part of the non-roundness the base mesh brings (a ring off the bone's axis).
  double WorstSectionCornerSpread = 0.0;

  // Knuckle protrusion, with the skeleton only: at each junction of a level 1-3 branch with
  // its parent, how far the surface near the junction stands outside the union of the round
  // tubes there, over the child's width.
  int Junctions = 0;
  double WorstKnuckle = 0.0;
  double MedianKnuckle = 0.0;
  int KnucklesAboveGoal = 0; // junctions whose protrusion is above 0.1 of the child's width
  double TubeScale = 0.0;    // a tube's radius over half the skeleton's width (see below)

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
///  - Knuckles (with `skeleton`, vtkTreeRemodeler's port 1): the refined vertices within
///    reach of each junction (the closest point on the parent's bone to the child's root;
///    reach: the parent's tube radius plus four of the child's) against every bone tube that
///    passes within that reach. A bone's tube is a cone with the skeleton's widths at its
///    joints, times one scale per tree: the median ratio of the base mesh's ring vertices'
///    distance from their bone to half the width there. Measuring the base mesh itself
///    (`refined` = `base`) gives the static mesh's figure.
/// False, with `error`, where the tables are missing.
bool MeasureSurface(vtkPolyData* base,
  vtkPolyData* refined,
  SurfaceQuality& q,
  std::string& error,
  vtkPolyData* skeleton = nullptr);

}

#endif
