// SPDX-License-Identifier: BSD-3-Clause
// The VTK side of treeremodel::refine::Parameters (Core/RefinementParameters.h), shared by
// vtkTreeRefinement and vtkTreeTessellationMapper so that their Set/Get methods, ranges
// and displacement map conversion are written once. It lives in Filters because the
// mapper already consumes the Filters' output and is checked against vtkTreeRefinement:
// TreeRemodel::Rendering depends on TreeRemodel::Filters, not the reverse (the ParaView
// plugin builds Filters alone). A private header: not a class, so not wrapped; the
// project installs no headers.
#ifndef TreeRemodel_TreeRefinementParameters_h
#define TreeRemodel_TreeRefinementParameters_h

#include "RefinementParameters.h"     // for the members
#include "TreeRemodelFiltersModule.h" // for export macro
#include "vtkIndent.h"
#include "vtkSetGet.h"

#include <string>

class vtkImageData;

namespace treeremodel
{
namespace refine
{
struct DisplacementMap;
}

/// The map both refinements read from a displacement image: its first component, row
/// by row. Integer scalars are scaled by their type's range to [0, 1], floating-point
/// ones are used as they are (expected in [0, 1]). Returns false, with `map` left as it
/// is, where the image has no scalars for its points.
TREEREMODELFILTERS_EXPORT bool DisplacementMapFromImage(vtkImageData* image,
  refine::DisplacementMap& map,
  std::string& error);

/// PrintSelf lines of the shared parameters.
TREEREMODELFILTERS_EXPORT void PrintRefinementParameters(ostream& os,
  vtkIndent indent,
  const refine::Parameters& parameters);
} // namespace treeremodel

// vtkSetClampMacro / vtkSetMacro / vtkGetMacro over `this->member.name`: the same
// signatures, clamping, debug output and Modified() on change. The set body prints the
// setter's own `_arg`, as VTK's does, and stores `value` (the clamped one).
#define vtkTreeRefinementSetBodyMacro(member, name, value)                                         \
  vtkDebugMacro(<< this->GetClassName() << " (" << this << "): setting " << #name " to " << _arg); \
  if (this->member.name != (value))                                                                \
  {                                                                                                \
    this->member.name = (value);                                                                   \
    this->Modified();                                                                              \
  }

#define vtkTreeRefinementGetMacro(member, name, type)                                              \
  virtual type Get##name()                                                                         \
  {                                                                                                \
    vtkDebugMacro(<< this->GetClassName() << " (" << this << "): returning " << #name " of "       \
                  << this->member.name);                                                           \
    return this->member.name;                                                                      \
  }

#define vtkTreeRefinementSetGetMacro(member, name, type)                                           \
  virtual void Set##name(type _arg)                                                                \
  {                                                                                                \
    vtkTreeRefinementSetBodyMacro(member, name, _arg);                                             \
  }                                                                                                \
  vtkTreeRefinementGetMacro(member, name, type)

#define vtkTreeRefinementSetGetClampMacro(member, name, type, min, max)                            \
  virtual void Set##name(type _arg)                                                                \
  {                                                                                                \
    vtkTreeRefinementSetBodyMacro(                                                                 \
      member, name, _arg < (min) ? (min) : (_arg > (max) ? (max) : _arg));                         \
  }                                                                                                \
  virtual type Get##name##MinValue()                                                               \
  {                                                                                                \
    return (min);                                                                                  \
  }                                                                                                \
  virtual type Get##name##MaxValue()                                                               \
  {                                                                                                \
    return (max);                                                                                  \
  }                                                                                                \
  vtkTreeRefinementGetMacro(member, name, type)

// The clamped accessor over a field whose range is the refine::Parameters constant `range`.
#define vtkTreeRefinementRangeMacro(member, name, type, range)                                     \
  vtkTreeRefinementSetGetClampMacro(member,                                                        \
    name,                                                                                          \
    type,                                                                                          \
    treeremodel::refine::Parameters::range.Min,                                                    \
    treeremodel::refine::Parameters::range.Max)

/**
 * The Set/Get methods of every treeremodel::refine::Parameters field, over the
 * refine::Parameters member `member` (meaning, default and range: see there):
 * MaxTessellationLevel, MaxTessellationDistance, TessellationStartDistance, LevelFalloff,
 * RoundingLevel, WidthMode, MinimumWidthFraction, JunctionFalloff, ChildWeightExponent (each with
 * Get...MinValue and Get...MaxValue), DisplacementScale, DisplacementLevel, DisplacementBandLimit;
 * SetLevelCullDistance(level, distance), GetLevelCullDistance(level),
 * RemoveAllLevelCullDistances(). Every change calls Modified().
 */
#define vtkTreeRefinementParametersMacro(member)                                                   \
  vtkTreeRefinementRangeMacro(member, MaxTessellationLevel, double, MaxTessellationLevelRange);    \
  vtkTreeRefinementRangeMacro(member, MaxTessellationDistance, double, DistanceRange);             \
  vtkTreeRefinementRangeMacro(member, TessellationStartDistance, double, DistanceRange);           \
  vtkTreeRefinementRangeMacro(member, LevelFalloff, double, LevelFalloffRange);                    \
  vtkTreeRefinementRangeMacro(member, RoundingLevel, double, RoundingLevelRange);                  \
  vtkTreeRefinementSetGetClampMacro(member,                                                        \
    WidthMode,                                                                                     \
    int,                                                                                           \
    treeremodel::refine::Parameters::WidthExpression1,                                             \
    treeremodel::refine::Parameters::WidthBaseMesh);                                               \
  vtkTreeRefinementRangeMacro(member, MinimumWidthFraction, double, MinimumWidthFractionRange);    \
  vtkTreeRefinementRangeMacro(member, JunctionFalloff, double, JunctionFalloffRange);              \
  vtkTreeRefinementRangeMacro(member, ChildWeightExponent, double, ChildWeightExponentRange);      \
  vtkTreeRefinementSetGetMacro(member, DisplacementScale, double);                                 \
  vtkTreeRefinementRangeMacro(member, DisplacementLevel, double, DisplacementLevelRange);          \
  vtkTreeRefinementRangeMacro(member, DisplacementBandLimit, double, DisplacementBandLimitRange);  \
  void SetLevelCullDistance(int level, double distance)                                            \
  {                                                                                                \
    if (level < 0)                                                                                 \
    {                                                                                              \
      vtkErrorMacro(<< "SetLevelCullDistance: level " << level << " is negative.");                \
      return;                                                                                      \
    }                                                                                              \
    if (this->member.SetLevelCullDistance(level, distance))                                        \
    {                                                                                              \
      this->Modified();                                                                            \
    }                                                                                              \
  }                                                                                                \
  double GetLevelCullDistance(int level) const                                                     \
  {                                                                                                \
    return this->member.GetLevelCullDistance(level);                                               \
  }                                                                                                \
  void RemoveAllLevelCullDistances()                                                               \
  {                                                                                                \
    if (!this->member.LevelCullDistances.empty())                                                  \
    {                                                                                              \
      this->member.LevelCullDistances.clear();                                                     \
      this->Modified();                                                                            \
    }                                                                                              \
  }

#endif
