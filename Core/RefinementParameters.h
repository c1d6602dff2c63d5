// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file RefinementParameters.h
 * @brief The refinement's parameters (paper 3.3), one definition for the GPU and the CPU.
 *
 * vtkTreeTessellationMapper (the GPU), vtkTreeRefinement (the CPU) and RefineTree read
 * the same parameters; their meaning, defaults and ranges are written here only, so the
 * two refinements cannot drift apart. The VTK classes hold one Parameters each and give
 * it their Set/Get methods (Filters/vtkTreeRefinementParameters.h). No VTK and no GLM
 * here: the public VTK headers include this file.
 */
#ifndef treeremodel_RefinementParameters_h
#define treeremodel_RefinementParameters_h

#include <algorithm>
#include <cmath>
#include <map>

namespace treeremodel
{
namespace refine
{

/// Closed range a parameter is clamped to by its VTK setter.
struct Range
{
  double Min;
  double Max;
};

struct Parameters
{
  /// Largest tessellation level a face can get (Expression 2's MaxTessellationLevel).
  double MaxTessellationLevel = 16.0;
  /// 64 is the smallest GL_MAX_TESS_GEN_LEVEL.
  static constexpr Range MaxTessellationLevelRange{ 1.0, 64.0 };

  /// Viewer distance at which Expression 2 falls to zero, in world units (distance
  /// from the eye to the face centre). 0 means 3 times the diagonal of the input's
  /// bounds (see MaxDistance).
  double MaxTessellationDistance = 0.0;
  /// Viewer distance at which tessellation begins: faces farther away are drawn
  /// unrefined (level 1) and without displacement. 0 means MaxTessellationDistance.
  double TessellationStartDistance = 0.0;
  static constexpr Range DistanceRange{ 0.0, 1.0e+299 }; // VTK_DOUBLE_MAX (no VTK here)

  /// Least level of a face near the viewer, whatever its area, so that thin limbs are
  /// round: Expression 2's area factor leaves their faces at level 1, and a ring of four
  /// corners is then a square. A face gets at least min(RoundingLevel, Expression 2
  /// without the area factor), which fades with distance and branch level as Expression
  /// 2 does. 3 gives a four-corner ring 12 segments around (3.4 % off a circle, 30
  /// degrees between them), at 1.4-2.4 times the triangles near by and up to 10 times in
  /// the middle distance on a big tree (docs/benchmarks.md, issue 20). The default 1
  /// switches the floor off (the paper's Expression 2).
  double RoundingLevel = 1.0;
  static constexpr Range RoundingLevelRange{ 1.0, 64.0 };

  /// Weight of branch level L in the level computation: LevelFalloff^L, so the trunk
  /// (level 0) and large limbs refine first.
  double LevelFalloff = 0.5;
  static constexpr Range LevelFalloffRange{ 0.0, 1.0 };

  /// Faces of branch level `level` farther than the level's distance from the viewer
  /// are culled, face by face (paper, Figure 4). Sparse: a missing level (the default
  /// for every level) never culls, and no entry is 0.
  std::map<int, double> LevelCullDistances;

  /// How the evaluation stage sizes a branch. Both modes interpolate each base
  /// vertex's distance from the bone across the face (exact at the base vertices,
  /// round in between). WidthExpression1 (the paper) widens that to Expression 1 at
  /// the closest point on the bone; the base radius stays a lower bound because
  /// vtkBranchWrapper keeps simplified branches wide enough for their knuckles past
  /// the point where Expression 1 runs out, and those widths are not in the bone
  /// table. WidthBaseMesh uses the interpolated base radius alone (any width model).
  /// The default is WidthBaseMesh: on vtkBranchWrapper's meshes WidthExpression1 still
  /// bulges at junctions and on twigs (a child bone's root width is applied around its
  /// start to knuckle vertices it barely weighs).
  int WidthMode = WidthBaseMesh;
  static constexpr int WidthExpression1 = 0;
  static constexpr int WidthBaseMesh = 1;

  /// Smallest width, as a fraction of the branch's root width, that Expression 1 may
  /// give (Expression 1 reaches 0 at a branch's end); as vtkBranchWrapper's
  /// MinimumWidthFraction.
  double MinimumWidthFraction = 0.05;
  static constexpr Range MinimumWidthFractionRange{ 0.0, 1.0 };

  /// At junctions, how much more a bone one level lower counts than its interpolated
  /// weight says: the trunk shapes the join more than the limb leaving it (paper 3.3).
  /// 1 gives plain linear interpolation.
  double JunctionFalloff = 2.0;
  static constexpr Range JunctionFalloffRange{ 1.0, 1000.0 };

  /// At junctions, the power the interpolated weight of a branch's first bone (branches
  /// above level 0) is raised to before the blend. The child's first bone weighs the
  /// parent's faces around its opening, and its wide interpolated radius there pushes them
  /// out of the parent's circle; sharpened, its weight counts only close to the child, so
  /// the parent stays round: the trunk's worst section goes from 0.09-0.16 to 0.015-0.03 off
  /// a circle with 3 (docs/benchmarks.md, issue 20). The rule depends on the point and the
  /// bone only, so faces sharing an edge still agree. 1 gives the paper's plain Expression 3.
  double ChildWeightExponent = 3.0;
  static constexpr Range ChildWeightExponentRange{ 1.0, 16.0 };

  /// Amplitude of the displacement map as a fraction of the branch's root radius: a
  /// map value h in [0, 1] adds DisplacementScale * (2h - 1) * RootWidth / 2 to the
  /// vertex's distance from the bone. 0 switches displacement off. Not clamped. The
  /// map itself: DisplacementMapFromImage (Filters), or the built-in bark map.
  double DisplacementScale = 0.15;

  /// The tessellation level at which the displacement map shows in full. Around each
  /// bone the map fades in from a quarter of it, by the level Expression 2 (with
  /// RoundingLevel) gives the bone's mean face at that distance: at lower levels the
  /// samples are too sparse for the bark, which would only add noise (aliasing), and
  /// the paper's displacement "has no effect" there. Default 8 (the bark then shows on
  /// the trunk near by at the mapper's default MaxTessellationLevel 16); 1 shows it in
  /// full wherever the distance allows.
  double DisplacementLevel = 8.0;
  static constexpr Range DisplacementLevelRange{ 1.0, 64.0 };

  /// How far below what the tessellation can carry the displacement map is band-limited,
  /// in octaves. Each bone asks for the mipmap level whose finest wavelength spans
  /// 2^(1 + DisplacementBandLimit) segments of the level its faces get (the level of
  /// DisplacementLevel's fade), and the map is read at the mean of those levels, weighted
  /// as the bones blend: finer bark would only alias into creases (docs/benchmarks.md,
  /// issue 20). Default 1 (four segments; 0 is the samples' Nyquist
  /// limit). The minimum, -16, switches the band limit off: the map's full resolution
  /// wherever it shows, as before.
  double DisplacementBandLimit = 1.0;
  static constexpr Range DisplacementBandLimitRange{ -16.0, 16.0 };

  /// Sets `level`'s cull distance (negative counts as 0, which never culls). True if
  /// it changed; a negative level changes nothing.
  bool SetLevelCullDistance(int level, double distance)
  {
    distance = std::max(distance, 0.0);
    if (level < 0 || this->GetLevelCullDistance(level) == distance)
    {
      return false;
    }
    if (distance == 0.0)
    {
      this->LevelCullDistances.erase(level);
    }
    else
    {
      this->LevelCullDistances[level] = distance;
    }
    return true;
  }

  /// 0 (never) for a level without a cull distance.
  double GetLevelCullDistance(int level) const
  {
    const auto found = this->LevelCullDistances.find(level);
    return found == this->LevelCullDistances.end() ? 0.0 : found->second;
  }

  /// The weight of level `level` in Expression 2.
  double LevelWeight(int level) const { return std::pow(this->LevelFalloff, level); }

  /// MaxTessellationDistance with its 0 resolved against the input's bounding diagonal.
  double MaxDistance(double diagonal) const
  {
    return this->MaxTessellationDistance > 0.0 ? this->MaxTessellationDistance : 3.0 * diagonal;
  }

  /// ChildWeightExponent within its range (the struct can be filled without the setters).
  double ClampedChildWeightExponent() const
  {
    return std::min(std::max(this->ChildWeightExponent, ChildWeightExponentRange.Min),
      ChildWeightExponentRange.Max);
  }

  /// TessellationStartDistance with its 0 resolved (MaxDistance).
  double StartDistance(double diagonal) const
  {
    return this->TessellationStartDistance > 0.0 ? this->TessellationStartDistance
                                                 : this->MaxDistance(diagonal);
  }
};

} // namespace refine
} // namespace treeremodel

#endif
