// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file MeshVolume.h
 * @brief The volume a remodelled tree's surface encloses (no VTK).
 *
 * The wrapped and refined meshes are closed except for the open ring at the trunk base.
 * The volume is the divergence-theorem sum of signed tetrahedra from `apex` to every
 * triangle; with the apex on the base ring's plane, the missing cap over the base would add
 * (close to) nothing, so the figure is that of the closed tree. Compares with a QSM's
 * cylinder volume (sum of pi r^2 l).
 */
#ifndef treeremodel_MeshVolume_h
#define treeremodel_MeshVolume_h

#include <glm/vec3.hpp>

#include <cstddef>
#include <vector>

namespace treeremodel
{

/// `Points` and `Triangles` are arrays (std::vector, LargeVector); a point converts to
/// glm::dvec3, a triangle indexes with [0..2].
template<typename Points, typename Triangles>
double EnclosedVolume(const Points& points, const Triangles& triangles, const glm::dvec3& apex)
{
  double six = 0.0;
  for (const auto& t : triangles)
  {
    const glm::dvec3 a = glm::dvec3(points[static_cast<std::size_t>(t[0])]) - apex;
    const glm::dvec3 b = glm::dvec3(points[static_cast<std::size_t>(t[1])]) - apex;
    const glm::dvec3 c = glm::dvec3(points[static_cast<std::size_t>(t[2])]) - apex;
    six +=
      a.x * (b.y * c.z - b.z * c.y) - a.y * (b.x * c.z - b.z * c.x) + a.z * (b.x * c.y - b.y * c.x);
  }
  return six / 6.0;
}

} // namespace treeremodel
#endif
