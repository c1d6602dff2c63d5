// SPDX-License-Identifier: BSD-3-Clause
// Surface-quality measures of a refined tree (issue 20): how creased, how round and how
// noisy the close-up surface is. Used by `treeremodel-bench surface`.
#ifndef TreeRemodelSurfaceQuality_h
#define TreeRemodelSurfaceQuality_h

#include <string>
#include <vector>

class vtkPolyData;

namespace treebench
{

/// How the knuckles are measured (see MeasureSurface).
struct KnuckleOptions
{
  /// The fillet allowed for in the crotch, as a blend distance over the child's width (0:
  /// the sharp union of the tubes).
  double Blend = 0.4;
  /// Each triangle is measured on a barycentric grid of this many steps per edge (1: its
  /// corners only; at most 1024).
  int Samples = 4;
  /// false: the measure before the collar was singled out (for comparison), every triangle
  /// within reach against every bone's tube within reach, sharp, at its corners (with
  /// Blend 0 and Samples 1).
  bool CollarOnly = true;
};

struct SurfaceQuality
{
  long long Edges = 0;                // interior edges measured (two faces each, away from tips)
  long long EdgesAbove20 = 0;         // dihedral angle above 20 degrees
  long long EdgesAbove40 = 0;         // ... above 40
  long long EdgesAbove60 = 0;         // ... above 60
  int SectionsCut = 0;                // mid-bone sections of levels 0-2 measured
  int TrunkSectionsCut = 0;           // of them, on level 0
  int SectionsOnAnotherBranch = 0;    // cuts whose only loops lie on another branch's faces
  double WorstRoundness = 0.0;        // (max - min) / mean radius, worst section
  double MedianRoundness = 0.0;       // the same, median section
  double TrunkRoundness = 0.0;        // worst section on level 0
  double LimbRoundness = 0.0;         // worst section on levels 1-2
  int TrunkEighthsCut = 0;            // level-0 sections at eighths of each bone measured
  double TrunkEighthsRoundness = 0.0; // the worst of them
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
  // its parent, how far the collar (the faces that weigh the junction's parent or child
  // bone and no other branch's) stands outside the union of the parent's and the child's
  // round tubes, over the child's width: against the union blended by the fillet of
  // MeasureSurface's `knuckles.Blend` (the headline figures) and against the sharp union.
  int Junctions = 0;
  double WorstKnuckle = 0.0;
  double MedianKnuckle = 0.0;
  double SharpWorstKnuckle = 0.0;
  double SharpMedianKnuckle = 0.0;
  int KnucklesAboveGoal = 0;    // junctions whose (blended) protrusion is above 0.1
  int KnucklesWorstOnChild = 0; // ... whose worst point lies on a face weighing the child
  double TubeScale = 0.0;       // a tube's radius over half the skeleton's width (see below)
  // Per junction, in the order of the children's first bones: the (blended) protrusion and
  // the child's branch level.
  std::vector<double> KnuckleByJunction;
  std::vector<int> KnuckleLevel;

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
///  - Knuckles (with `skeleton`, vtkTreeRemodeler's port 1): each junction of a level 1-3
///    branch with its parent (centre: the closest point on the parent's bone to the child's
///    root). Its collar is the triangles whose base face (`SourceFaceId`; a mesh with as
///    many cells as `base` and no such array is taken face for face) weighs the junction's
///    parent or child bone and no bone outside those two branches, so that a sibling's or a
///    grandchild's opening nearby counts at its own junction, not here. Each collar
///    triangle with a corner within reach (the parent's tube radius plus four of the
///    child's) is measured at its points within reach on a grid of `knuckles.Samples` steps
///    per edge: the triangles drawn, not only their corners, since a flat face between two
///    rings can stand out where no vertex does. A point's distance outside the parent
///    branch's nearest tube (dp) and the child branch's (dc) are blended: SmoothMin(dp, dc,
///    k), k = `knuckles.Blend` x the child's width. That is a union with a fillet in the
///    crotch standing at most k / 4 outside the sharp union, and the sharp union wherever
///    dp and dc differ by more than k. Expression 3 blends the two tubes, so it cannot draw
///    a crotch without some fillet; a swollen child root or parent beside it, which stands
///    out where the other tube is far, counts in full. The default 0.4 lets the fillet
///    stand at most 0.1 child widths out, the goal's own tolerance: a collar that meets the
///    goal stands at most 0.2 child widths outside the sharp union, and only along the line
///    where the tubes meet. A bone's tube is a cone with the skeleton's widths at its
///    joints, times one scale per tree: the median ratio of the base mesh's ring vertices'
///    distance from their bone to half the width there. Measuring the base mesh itself
///    (`refined` = `base`) gives the static mesh's figure. Without the face-bone tables
///    nothing is measured (Junctions 0).
/// False, with `error`, where the tables are missing.
bool MeasureSurface(vtkPolyData* base,
  vtkPolyData* refined,
  SurfaceQuality& q,
  std::string& error,
  vtkPolyData* skeleton = nullptr,
  const KnuckleOptions& knuckles = KnuckleOptions());

}

#endif
