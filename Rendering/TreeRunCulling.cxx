// SPDX-License-Identifier: BSD-3-Clause
#include "TreeRunCulling.h"

#include "vtkMatrix4x4.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace treeremodel
{
namespace
{
// The relative margin for the control stage's float arithmetic (its distances are floats).
constexpr double FloatMargin = 1e-4;

double EyeDistance(const double modelToEye[16], const double centre[3])
{
  const double c[4] = { centre[0], centre[1], centre[2], 1.0 };
  double e[4];
  vtkMatrix4x4::MultiplyPoint(modelToEye, c, e);
  return std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]);
}

// Per level, whether its whole sphere is beyond its cull distance by more than the rounding
// of the per-sphere tests, so that none of its spheres is within it (the Frobenius norm of
// the linear part bounds every stretch). Level 0 is never away.
std::vector<char> LevelsAway(const std::vector<CullSphere>& levelSpheres,
  int numLevels,
  const double modelToEye[16],
  const refine::Parameters& parameters)
{
  double frobenius = 0.0;
  for (int i = 0; i < 3; ++i)
  {
    for (int j = 0; j < 3; ++j)
    {
      frobenius += modelToEye[4 * i + j] * modelToEye[4 * i + j];
    }
  }
  frobenius = std::sqrt(frobenius);
  std::vector<char> away(static_cast<std::size_t>(std::max(numLevels, 0)), 0);
  for (int l = 1; l < numLevels && static_cast<std::size_t>(l) < levelSpheres.size(); ++l)
  {
    const double cull = parameters.GetLevelCullDistance(l);
    const CullSphere& sphere = levelSpheres[static_cast<std::size_t>(l)];
    const double centre = EyeDistance(modelToEye, sphere.Centre);
    const double reach = frobenius * sphere.Radius;
    away[l] =
      cull > 0.0 && centre - reach > cull * (1.0 + FloatMargin) + 1e-9 * (centre + reach) ? 1 : 0;
  }
  return away;
}
}

double LargestStretch(const double modelToEye[16])
{
  double scale = 0.0;
  for (int j = 0; j < 3; ++j)
  {
    double column = 0.0;
    for (int i = 0; i < 3; ++i)
    {
      column += modelToEye[4 * i + j] * modelToEye[4 * i + j];
    }
    scale = std::max(scale, std::sqrt(column));
  }
  return scale;
}

bool SphereWithinCull(const double modelToEye[16],
  double stretch,
  const double centre[3],
  double radius,
  double cull)
{
  if (cull <= 0.0)
  {
    return true;
  }
  const double nearest = EyeDistance(modelToEye, centre) - stretch * radius;
  return !(nearest > cull * (1.0 + FloatMargin));
}

std::vector<char> CulledRuns(const std::vector<PatchRun>& runs,
  const double modelToEye[16],
  const refine::Parameters& parameters)
{
  std::vector<char> culled(runs.size(), 0);
  if (!parameters.LevelCullDistances.empty())
  {
    CullRunsInto(runs, modelToEye, RunCullDistances(runs, parameters), culled);
  }
  return culled;
}

std::vector<double> RunCullDistances(const std::vector<PatchRun>& runs,
  const refine::Parameters& parameters)
{
  std::vector<double> cull(runs.size(), 0.0);
  for (std::size_t r = 0; r < runs.size(); ++r)
  {
    cull[r] = std::max(parameters.GetLevelCullDistance(runs[r].Level), 0.0);
  }
  return cull;
}

bool CullRunsInto(const std::vector<PatchRun>& runs,
  const double modelToEye[16],
  const std::vector<double>& cullDistances,
  std::vector<char>& culled)
{
  culled.assign(runs.size(), 0);
  const double stretch = LargestStretch(modelToEye);
  bool drawn = false;
  for (std::size_t r = 0; r < runs.size(); ++r)
  {
    const double cull = r < cullDistances.size() ? cullDistances[r] : 0.0;
    culled[r] =
      cull > 0.0 && !SphereWithinCull(modelToEye, stretch, runs[r].Centre, runs[r].Radius, cull)
      ? 1
      : 0;
    drawn = drawn || !culled[r];
  }
  return drawn;
}

std::vector<CullSphere> BoneRunSpheres(const CullBones& bones, int numLevels)
{
  std::vector<CullSphere> spheres;
  const std::size_t n =
    std::min({ bones.Levels.size(), bones.Starts.size() / 3, bones.Ends.size() / 3 });
  double box[6] = { 0, 0, 0, 0, 0, 0 };
  int runLevel = -1, runLength = 0;
  double runBranch = 0.0;
  auto flush = [&]()
  {
    if (runLength > 0)
    {
      CullSphere sphere;
      sphere.Level = runLevel;
      double r2 = 0.0;
      for (int i = 0; i < 3; ++i)
      {
        sphere.Centre[i] = 0.5 * (box[2 * i] + box[2 * i + 1]);
        r2 += 0.25 * (box[2 * i + 1] - box[2 * i]) * (box[2 * i + 1] - box[2 * i]);
      }
      sphere.Radius = std::sqrt(r2);
      spheres.push_back(sphere);
    }
    runLength = 0;
  };
  for (std::size_t b = 0; b < n; ++b)
  {
    const int l = std::min(std::max(static_cast<int>(bones.Levels[b]), 0), numLevels - 1);
    const double br = b < bones.Branches.size() ? bones.Branches[b] : 0.0;
    if (runLength == 32 || l != runLevel || br != runBranch) // 32 ends: 16 bones
    {
      flush();
    }
    runLevel = l;
    runBranch = br;
    for (const double* p : { &bones.Starts[3 * b], &bones.Ends[3 * b] })
    {
      for (int i = 0; i < 3; ++i)
      {
        box[2 * i] = runLength ? std::min(box[2 * i], p[i]) : p[i];
        box[2 * i + 1] = runLength ? std::max(box[2 * i + 1], p[i]) : p[i];
      }
      ++runLength;
    }
  }
  flush();
  return spheres;
}

std::vector<CullSphere> LevelSpheres(const std::vector<PatchRun>& runs,
  const std::vector<CullSphere>& boneSpheres,
  int numLevels)
{
  const std::size_t levels = static_cast<std::size_t>(std::max(numLevels, 0));
  std::vector<double> levelBox(6 * levels, 0.0);
  std::vector<char> seen(levels, 0);
  auto each = [&](const auto& visit)
  {
    for (const PatchRun& run : runs)
    {
      visit(run.Level, run.Centre, run.Radius);
    }
    for (const CullSphere& sphere : boneSpheres)
    {
      visit(sphere.Level, sphere.Centre, sphere.Radius);
    }
  };
  each(
    [&](int l, const double* c, double)
    {
      if (l < 0 || l >= numLevels)
      {
        return;
      }
      double* b = &levelBox[6 * static_cast<std::size_t>(l)];
      for (int i = 0; i < 3; ++i)
      {
        b[2 * i] = seen[l] ? std::min(b[2 * i], c[i]) : c[i];
        b[2 * i + 1] = seen[l] ? std::max(b[2 * i + 1], c[i]) : c[i];
      }
      seen[l] = 1;
    });
  std::vector<CullSphere> spheres(levels);
  for (std::size_t l = 0; l < levels; ++l)
  {
    spheres[l].Level = static_cast<int>(l);
    for (int i = 0; i < 3; ++i)
    {
      spheres[l].Centre[i] = 0.5 * (levelBox[6 * l + 2 * i] + levelBox[6 * l + 2 * i + 1]);
    }
  }
  each(
    [&](int l, const double* c, double r)
    {
      if (l < 0 || l >= numLevels)
      {
        return;
      }
      CullSphere& sphere = spheres[static_cast<std::size_t>(l)];
      const double* s = sphere.Centre;
      const double d = std::sqrt((c[0] - s[0]) * (c[0] - s[0]) + (c[1] - s[1]) * (c[1] - s[1]) +
        (c[2] - s[2]) * (c[2] - s[2]));
      sphere.Radius = std::max(sphere.Radius, (d + r) * (1.0 + 1e-9));
    });
  return spheres;
}

int DeepestDrawnLevel(const std::vector<PatchRun>& runs,
  const std::vector<CullSphere>& boneSpheres,
  const std::vector<CullSphere>& levelSpheres,
  int numLevels,
  const double modelToEye[16],
  const refine::Parameters& parameters)
{
  const double stretch = LargestStretch(modelToEye);
  const std::vector<char> away = LevelsAway(levelSpheres, numLevels, modelToEye, parameters);
  auto counts = [&](int l, const double centre[3], double radius)
  {
    if (l >= 0 && l < numLevels && away[static_cast<std::size_t>(l)])
    {
      return false;
    }
    return SphereWithinCull(
      modelToEye, stretch, centre, radius, parameters.GetLevelCullDistance(l));
  };
  int deepest = 0;
  for (const PatchRun& run : runs)
  {
    if (run.Level > deepest && counts(run.Level, run.Centre, run.Radius))
    {
      deepest = run.Level;
    }
  }
  for (const CullSphere& sphere : boneSpheres)
  {
    if (sphere.Level > deepest && counts(sphere.Level, sphere.Centre, sphere.Radius))
    {
      deepest = sphere.Level;
    }
  }
  return deepest;
}

int DeepestLevelCache::Find(const double modelToEye[16],
  unsigned long long stampA,
  unsigned long long stampB) const
{
  if (!this->Valid || stampA != this->Stamps[0] || stampB != this->Stamps[1])
  {
    return -2;
  }
  for (int i = 0; i < 16; ++i)
  {
    if (!(modelToEye[i] == this->ModelToEye[i]))
    {
      return -2;
    }
  }
  return this->Level;
}

void DeepestLevelCache::Store(const double modelToEye[16],
  unsigned long long stampA,
  unsigned long long stampB,
  int level)
{
  std::copy_n(modelToEye, 16, this->ModelToEye);
  this->Stamps[0] = stampA;
  this->Stamps[1] = stampB;
  this->Level = level;
  this->Valid = true;
}
} // namespace treeremodel
