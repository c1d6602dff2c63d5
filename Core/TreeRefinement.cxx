// SPDX-License-Identifier: BSD-3-Clause
#include "TreeRefinement.h"
#include "ParallelFor.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <string>
#include <unordered_map>

namespace treeremodel
{
namespace refine
{
namespace
{
// Deterministic, tileable value noise on a period x period lattice.
class PeriodicNoise
{
public:
  PeriodicNoise(int period, std::uint32_t seed)
    : Period(period)
    , Values(static_cast<std::size_t>(period * period))
  {
    std::uint32_t state = seed;
    for (auto& v : this->Values)
    {
      state = state * 1664525u + 1013904223u;
      v = static_cast<double>(state >> 8) / static_cast<double>(1u << 24);
    }
  }
  // x, y in lattice units; the result repeats every Period in both.
  double operator()(double x, double y) const
  {
    const double fx = std::floor(x), fy = std::floor(y);
    const int x0 = static_cast<int>(fx), y0 = static_cast<int>(fy);
    const double tx = x - fx, ty = y - fy;
    const double sx = tx * tx * (3.0 - 2.0 * tx), sy = ty * ty * (3.0 - 2.0 * ty);
    auto at = [this](int i, int j)
    {
      i = ((i % this->Period) + this->Period) % this->Period;
      j = ((j % this->Period) + this->Period) % this->Period;
      return this->Values[static_cast<std::size_t>(j * this->Period + i)];
    };
    const double a = at(x0, y0) + sx * (at(x0 + 1, y0) - at(x0, y0));
    const double b = at(x0, y0 + 1) + sx * (at(x0 + 1, y0 + 1) - at(x0, y0 + 1));
    return a + sy * (b - a);
  }

private:
  int Period;
  std::vector<double> Values;
};
}

// Procedural bark: furrows running along the branch (v), wavering with a low
// frequency noise, plus fine roughness. Tiles in u and v, values in [0, 1].
std::vector<float> BuildBarkMap(int size)
{
  const double pi = 3.14159265358979323846;
  const PeriodicNoise warp(4, 7u), detail(32, 11u), plates(8, 23u);
  std::vector<double> h(static_cast<std::size_t>(size * size));
  const double furrows = 10.0; // around the branch
  for (int j = 0; j < size; ++j)
  {
    for (int i = 0; i < size; ++i)
    {
      const double u = static_cast<double>(i) / size, v = static_cast<double>(j) / size;
      const double phase = furrows * u + 0.8 * (warp(4.0 * u, 4.0 * v) - 0.5);
      const double ridge = 1.0 - std::pow(std::fabs(std::sin(pi * phase)), 0.6);
      const double value =
        0.6 * (1.0 - ridge) + 0.25 * plates(8.0 * u, 8.0 * v) + 0.15 * detail(32.0 * u, 32.0 * v);
      h[static_cast<std::size_t>(j * size + i)] = value;
    }
  }
  const auto range = std::minmax_element(h.begin(), h.end());
  const double lo = *range.first, span = std::max(*range.second - lo, 1e-12);
  std::vector<float> out(h.size());
  for (std::size_t k = 0; k < h.size(); ++k)
  {
    out[k] = static_cast<float>((h[k] - lo) / span);
  }
  return out;
}

void BuildMipLevels(DisplacementMap& map)
{
  map.Mips.clear();
  const DisplacementMap* from = &map;
  while (from->Width > 1 || from->Height > 1)
  {
    DisplacementMap next;
    next.Width = std::max(1, from->Width / 2);
    next.Height = std::max(1, from->Height / 2);
    next.Values.resize(static_cast<std::size_t>(next.Width) * next.Height);
    for (int j = 0; j < next.Height; ++j)
    {
      for (int i = 0; i < next.Width; ++i)
      {
        float sum = 0.0f;
        for (int dj = 0; dj < 2; ++dj)
        {
          for (int di = 0; di < 2; ++di)
          {
            const int x = (2 * i + di) % from->Width, y = (2 * j + dj) % from->Height;
            sum += from->Values[static_cast<std::size_t>(y) * from->Width + x];
          }
        }
        next.Values[static_cast<std::size_t>(j) * next.Width + i] = 0.25f * sum;
      }
    }
    map.Mips.push_back(std::move(next));
    from = &map.Mips.back();
  }
}
} // namespace refine

namespace
{
std::uint64_t EdgeKey(std::int64_t a, std::int64_t b)
{
  const auto lo = static_cast<std::uint64_t>(std::min(a, b));
  const auto hi = static_cast<std::uint64_t>(std::max(a, b));
  return lo << 32 | hi;
}

// Largest level the tessellator accepts with fractional_odd_spacing (an odd number).
float OddClampMax(int maxTessGenLevel)
{
  return static_cast<float>(maxTessGenLevel % 2 == 0 ? maxTessGenLevel - 1 : maxTessGenLevel);
}

// Vertex positions 0 = x_0 < ... < x_n = 1 along an edge of level f with
// fractional_odd_spacing: n - 2 segments of 1/f and two equal shorter ones, placed
// symmetrically beside the middle segment; x_{n-i} = 1 - x_i exactly, so both faces
// of an edge (which walk it in opposite directions) agree.
std::vector<float> OddPattern(float level, int maxTessGenLevel)
{
  const float f = level > 1.0f ? std::min(level, OddClampMax(maxTessGenLevel)) : 1.0f;
  const int n = OddSegments(level, maxTessGenLevel);
  std::vector<float> x(static_cast<std::size_t>(n) + 1, 0.0f);
  x[n] = 1.0f;
  if (n == 1)
  {
    return x;
  }
  const float full = 1.0f / f;
  const float shortSegment = 0.5f * (1.0f - static_cast<float>(n - 2) * full);
  const int shortLeft = (n - 3) / 2; // index of the left short segment; its mirror is n-1-it
  float position = 0.0f;
  for (int i = 1; 2 * i <= n; ++i)
  {
    position += (i - 1 == shortLeft) ? shortSegment : full;
    x[i] = position;
  }
  for (int i = 1; 2 * i <= n; ++i)
  {
    x[n - i] = 1.0f - x[i];
  }
  return x;
}

struct LocalVertex
{
  // kind 0: base vertex A; 1: edge point Index of edge (A, B) counted from min(A, B);
  // 2: interior point, unique
  int Kind;
  std::int64_t A, B;
  int Index;
  glm::vec3 Position, Normal;
  glm::vec3 Barycentric;
};

struct FaceOutput
{
  std::vector<LocalVertex> Vertices;
  std::vector<std::array<int, 3>> Triangles; // local indices
};

// One polyline of a ring: side j runs from vertex A = j+1 to B = j+2 (mod 3), opposite
// vertex j, with each point's parameter along the side (ring 0: the outer edge).
struct Side
{
  std::vector<int> Ids;
  std::vector<float> Parameter;
};

/// Barycentric coordinates of a point on side j: a at its start vertex, b at its end, c at the
/// opposite vertex.
glm::vec3 SideBarycentric(int j, float a, float b, float c)
{
  glm::vec3 r;
  r[(j + 1) % 3] = a;
  r[(j + 2) % 3] = b;
  r[j] = c;
  return r;
}

/// Face f's patch as the tessellation evaluation shader sees it.
refine::Patch FacePatch(std::int64_t f,
  const RefinementInput& input,
  const std::vector<glm::vec4>& entries,
  const std::vector<glm::vec4>& boneTable,
  const std::vector<glm::vec4>& poseTable,
  std::uint8_t displacementCorners)
{
  const auto& face = input.Faces[static_cast<std::size_t>(f)];
  refine::Patch patch;
  for (int k = 0; k < 3; ++k)
  {
    patch.Position[k] = input.Points[static_cast<std::size_t>(face[k])];
    patch.UV[k] =
      input.TCoords.empty() ? glm::vec2(0.0f) : input.TCoords[static_cast<std::size_t>(face[k])];
  }
  refine::FixSeam(patch.UV);
  patch.Bones = entries.data() + input.FaceBoneOffset[static_cast<std::size_t>(f)];
  patch.BoneCount = input.FaceBoneCount[static_cast<std::size_t>(f)];
  patch.BoneTable = boneTable.data();
  patch.Poses = poseTable.empty() ? nullptr : poseTable.data();
  patch.DisplacementCorners = glm::vec3(static_cast<float>(displacementCorners & 1),
    static_cast<float>((displacementCorners >> 1) & 1),
    static_cast<float>((displacementCorners >> 2) & 1));
  return patch;
}

/// Evaluates and appends one face's vertices to a FaceOutput.
template<typename EyeDistance>
struct FaceVertexAdder
{
  const refine::Patch& Patch;
  const refine::Uniforms& Uniforms;
  const refine::DisplacementMap& Displacement;
  const EyeDistance& Eye;
  FaceOutput& Out;

  int operator()(glm::vec3 b, int kind, std::int64_t a, std::int64_t bb, int index) const
  {
    LocalVertex v{ kind, a, bb, index, glm::vec3(0.0f), glm::vec3(0.0f), b };
    refine::EvaluateVertex(
      this->Patch, b, this->Uniforms, this->Displacement, this->Eye, v.Position, v.Normal);
    this->Out.Vertices.push_back(v);
    return static_cast<int>(this->Out.Vertices.size() - 1);
  }
};

/// The three outer edges, each split by its own level. An edge point is named by its index
/// counted from the smaller base vertex, so both faces of an edge name it alike.
template<typename Add>
std::array<Side, 3> OuterSides(const Add& add,
  const std::array<std::int64_t, 3>& face,
  const int corner[3],
  const FaceTessellation& levels,
  const int outerN[3],
  int maxTessGenLevel)
{
  std::array<Side, 3> outer;
  for (int j = 0; j < 3; ++j)
  {
    const int a = (j + 1) % 3, b = (j + 2) % 3;
    const std::vector<float> x = OddPattern(levels.Outer[j], maxTessGenLevel);
    const int n = outerN[j];
    outer[j].Ids.push_back(corner[a]);
    outer[j].Parameter.push_back(0.0f);
    const bool forward = face[a] < face[b];
    for (int i = 1; i < n; ++i)
    {
      outer[j].Ids.push_back(
        add(SideBarycentric(j, 1.0f - x[i], x[i], 0.0f), 1, face[a], face[b], forward ? i : n - i));
      outer[j].Parameter.push_back(x[i]);
    }
    outer[j].Ids.push_back(corner[b]);
    outer[j].Parameter.push_back(1.0f);
  }
  return outer;
}

/// Inner ring k of an inner pattern xi with m segments (GL 4.x, 11.2.2.1): its side opposite
/// vertex j holds the pattern's points i = k .. m-k, at (1 - x_i - x_k/3, x_i - x_k/3, 2 x_k/3);
/// where m = 2k the ring is the centre point alone.
template<typename Add>
std::array<Side, 3> InnerRing(const Add& add, int k, int m, const std::vector<float>& xi)
{
  std::array<Side, 3> ring;
  const float xk = xi[static_cast<std::size_t>(k)];
  if (m - 2 * k == 0)
  {
    const int centre = add(glm::vec3(1.0f / 3.0f), 2, 0, 0, 0);
    for (int j = 0; j < 3; ++j)
    {
      ring[j].Ids = { centre };
      ring[j].Parameter = { 0.5f };
    }
    return ring;
  }
  // corners first, shared by the two sides that meet there
  int ringCorner[3];
  for (int a = 0; a < 3; ++a)
  {
    glm::vec3 b(2.0f * xk / 3.0f);
    b[a] = 1.0f - 4.0f * xk / 3.0f;
    ringCorner[a] = add(b, 2, 0, 0, 0);
  }
  const float span = 1.0f - 2.0f * xk;
  for (int j = 0; j < 3; ++j)
  {
    const int a = (j + 1) % 3, b = (j + 2) % 3;
    ring[j].Ids.push_back(ringCorner[a]);
    ring[j].Parameter.push_back(0.0f);
    for (int i = k + 1; i < m - k; ++i)
    {
      const float x = xi[static_cast<std::size_t>(i)];
      ring[j].Ids.push_back(
        add(SideBarycentric(j, 1.0f - x - xk / 3.0f, x - xk / 3.0f, 2.0f * xk / 3.0f), 2, 0, 0, 0));
      ring[j].Parameter.push_back((x - xk) / span);
    }
    ring[j].Ids.push_back(ringCorner[b]);
    ring[j].Parameter.push_back(1.0f);
  }
  return ring;
}

/// Triangulates the band between two polylines of neighbouring rings, advancing along
/// whichever has the nearer next parameter.
void Strip(const Side& p, const Side& q, FaceOutput& out)
{
  std::size_t i = 0, j = 0;
  while (i + 1 < p.Ids.size() || j + 1 < q.Ids.size())
  {
    const bool advanceP =
      j + 1 >= q.Ids.size() || (i + 1 < p.Ids.size() && p.Parameter[i + 1] <= q.Parameter[j + 1]);
    if (advanceP)
    {
      out.Triangles.push_back({ { p.Ids[i], p.Ids[i + 1], q.Ids[j] } });
      ++i;
    }
    else
    {
      out.Triangles.push_back({ { p.Ids[i], q.Ids[j + 1], q.Ids[j] } });
      ++j;
    }
  }
}

// Fills `out` with face f's refined triangles (OpenGL's triangle tessellation layout).
template<typename EyeDistance>
void RefineFace(std::int64_t f,
  const RefinementInput& input,
  const refine::Uniforms& uniforms,
  const refine::DisplacementMap& displacement,
  const EyeDistance& eye,
  const std::vector<glm::vec4>& entries,
  const std::vector<glm::vec4>& boneTable,
  const std::vector<glm::vec4>& poseTable,
  std::uint8_t displacementCorners,
  const std::vector<refine::LevelEntry>& levelTable,
  const FaceTessellation& levels,
  int maxTessGenLevel,
  FaceOutput& out)
{
  out.Vertices.clear();
  out.Triangles.clear();
  if (levels.Inner <= 0.0f)
  {
    return;
  }
  const auto& face = input.Faces[static_cast<std::size_t>(f)];
  refine::Patch patch = FacePatch(f, input, entries, boneTable, poseTable, displacementCorners);
  patch.Levels = levelTable.data();
  patch.NumberOfLevels = static_cast<int>(levelTable.size());
  const FaceVertexAdder<EyeDistance> add{ patch, uniforms, displacement, eye, out };
  int corner[3];
  const glm::vec3 unit[3] = { glm::vec3(1, 0, 0), glm::vec3(0, 1, 0), glm::vec3(0, 0, 1) };
  for (int k = 0; k < 3; ++k)
  {
    corner[k] = add(unit[k], 0, face[k], face[k], 0);
  }

  int outerN[3];
  for (int k = 0; k < 3; ++k)
  {
    outerN[k] = OddSegments(levels.Outer[k], maxTessGenLevel);
  }
  int m = OddSegments(levels.Inner, maxTessGenLevel);
  float innerLevel = levels.Inner;
  if (m == 1 && outerN[0] == 1 && outerN[1] == 1 && outerN[2] == 1)
  {
    out.Triangles.push_back({ { corner[0], corner[1], corner[2] } });
    return;
  }
  if (m == 1)
  {
    // GL: "treated as though it were originally specified as 1 + epsilon"
    innerLevel = std::nextafter(1.0f, 2.0f);
    m = 3;
  }
  const std::vector<float> xi = OddPattern(innerLevel, maxTessGenLevel);

  // Concentric rings inwards, each stitched to the one outside it.
  std::array<Side, 3> previous = OuterSides(add, face, corner, levels, outerN, maxTessGenLevel);
  for (int k = 1; m - 2 * k >= 0; ++k)
  {
    std::array<Side, 3> ring = InnerRing(add, k, m, xi);
    for (int j = 0; j < 3; ++j)
    {
      Strip(previous[j], ring[j], out);
    }
    if (m - 2 * k == 1)
    {
      out.Triangles.push_back({ { ring[0].Ids[0], ring[1].Ids[0], ring[2].Ids[0] } });
    }
    if (m - 2 * k <= 1)
    {
      break;
    }
    previous = ring;
  }
}
} // namespace

//------------------------------------------------------------------------------
std::vector<std::array<std::int64_t, 3>> FaceNeighbours(
  const std::vector<std::array<std::int64_t, 3>>& faces)
{
  std::vector<std::array<std::int64_t, 3>> neighbours(faces.size(), { { -1, -1, -1 } });
  std::unordered_map<std::uint64_t, std::pair<std::int64_t, int>> open;
  open.reserve(2 * faces.size());
  for (std::size_t f = 0; f < faces.size(); ++f)
  {
    // edge k is opposite vertex k; as the mapper pairs them: first with the next
    for (int k = 0; k < 3; ++k)
    {
      const std::uint64_t key = EdgeKey(faces[f][(k + 1) % 3], faces[f][(k + 2) % 3]);
      const auto found = open.find(key);
      if (found == open.end())
      {
        open.emplace(key, std::make_pair(static_cast<std::int64_t>(f), k));
      }
      else
      {
        neighbours[f][k] = found->second.first;
        neighbours[static_cast<std::size_t>(found->second.first)][found->second.second] =
          static_cast<std::int64_t>(f);
        open.erase(found);
      }
    }
  }
  return neighbours;
}

std::vector<std::uint8_t> DisplacementCorners(const std::vector<std::array<std::int64_t, 3>>& faces,
  const std::vector<glm::vec2>& tcoords,
  const std::vector<std::array<std::int64_t, 3>>& neighbours)
{
  std::vector<std::uint8_t> corners(faces.size(), 7);
  if (tcoords.empty())
  {
    return corners; // u = 0 everywhere: nothing to unwrap
  }
  auto unwrapped = [&](std::size_t f)
  {
    glm::vec2 uv[3];
    for (int k = 0; k < 3; ++k)
    {
      uv[k] = tcoords[static_cast<std::size_t>(faces[f][k])];
    }
    refine::FixSeam(uv);
    return std::array<float, 3>{ { uv[0].x, uv[1].x, uv[2].x } };
  };
  std::vector<std::uint8_t> plain(tcoords.size(), 1);
  for (std::size_t f = 0; f < faces.size(); ++f)
  {
    const std::array<float, 3> uf = unwrapped(f);
    for (int k = 0; k < 3; ++k)
    {
      const std::int64_t g = neighbours[f][k];
      if (g < 0 || static_cast<std::size_t>(g) < f)
      {
        continue;
      }
      const std::int64_t a = faces[f][(k + 1) % 3], b = faces[f][(k + 2) % 3];
      const std::array<float, 3> ug = unwrapped(static_cast<std::size_t>(g));
      float gA = 0.0f, gB = 0.0f;
      for (int j = 0; j < 3; ++j)
      {
        gA = faces[static_cast<std::size_t>(g)][j] == a ? ug[j] : gA;
        gB = faces[static_cast<std::size_t>(g)][j] == b ? ug[j] : gB;
      }
      // the same path from a to b on both faces, up to a whole turn in u
      if (std::fabs((uf[(k + 1) % 3] - uf[(k + 2) % 3]) - (gA - gB)) > 1e-4f)
      {
        plain[static_cast<std::size_t>(a)] = 0;
        plain[static_cast<std::size_t>(b)] = 0;
      }
    }
  }
  for (std::size_t f = 0; f < faces.size(); ++f)
  {
    std::uint8_t bits = 0;
    for (int k = 0; k < 3; ++k)
    {
      bits |= static_cast<std::uint8_t>(plain[static_cast<std::size_t>(faces[f][k])] << k);
    }
    corners[f] = bits;
  }
  return corners;
}

int OddSegments(float level, int maxTessGenLevel)
{
  // a NaN level counts as 1 (std::max would keep it, and casting it to int is undefined)
  const float f = level > 1.0f ? std::min(level, OddClampMax(maxTessGenLevel)) : 1.0f;
  int n = static_cast<int>(std::ceil(f));
  return n % 2 == 1 ? n : n + 1;
}

std::int64_t PatchTriangleCount(const FaceTessellation& levels, int maxTessGenLevel)
{
  if (levels.Inner <= 0.0f || levels.Outer[0] <= 0.0f || levels.Outer[1] <= 0.0f ||
    levels.Outer[2] <= 0.0f)
  {
    return 0;
  }
  std::int64_t outer = 0;
  for (float o : levels.Outer)
  {
    outer += OddSegments(o, maxTessGenLevel);
  }
  int m = OddSegments(levels.Inner, maxTessGenLevel);
  if (m == 1 && outer == 3)
  {
    return 1;
  }
  m = std::max(m, 3);
  const std::int64_t k = (m - 1) / 2;
  return outer + 6 * k * k - 2;
}

namespace
{
// The bounding diagonal the mapper resolves the 0 distances against (its InputDiagonal).
double InputDiagonal(const std::vector<glm::vec3>& points)
{
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const auto& p : points)
  {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  return std::max(glm::length(hi - lo), 1e-12);
}

// Core callers set the field directly, past the VTK setters' clamping.
double ClampedMaxTessellationLevel(const refine::Parameters& parameters)
{
  const refine::Range range = refine::Parameters::MaxTessellationLevelRange;
  return std::min(std::max(parameters.MaxTessellationLevel, range.Min), range.Max);
}

double MaxFaceArea(const RefinementInput& input)
{
  double maxArea = 0.0;
  for (const float a : input.FaceArea)
  {
    maxArea = std::max(maxArea, static_cast<double>(a));
  }
  return maxArea;
}

/// treeLevels: per branch level its cull distance and weight.
std::vector<refine::LevelEntry> LevelTable(const RefinementInput& input,
  const refine::Parameters& parameters)
{
  int maxLevel = 0;
  for (const int level : input.FaceLevel)
  {
    maxLevel = std::max(maxLevel, std::max(0, level));
  }
  std::vector<refine::LevelEntry> levels(static_cast<std::size_t>(maxLevel + 1));
  for (int l = 0; l <= maxLevel; ++l)
  {
    const double cull = std::max(parameters.GetLevelCullDistance(l), 0.0);
    levels[static_cast<std::size_t>(l)].CullDistance = static_cast<float>(cull);
    levels[static_cast<std::size_t>(l)].Weight = static_cast<float>(parameters.LevelWeight(l));
  }
  return levels;
}

float RoundingLevel(const refine::Parameters& parameters)
{
  const refine::Range range = refine::Parameters::RoundingLevelRange;
  return static_cast<float>(std::min(std::max(parameters.RoundingLevel, range.Min), range.Max));
}
} // namespace

std::vector<FaceTessellation> ComputeFaceLevels(const RefinementInput& input,
  const RefinementParameters& parameters,
  std::string& error)
{
  const std::size_t numFaces = input.Faces.size();
  std::vector<FaceTessellation> result;
  if (numFaces == 0 || input.FaceArea.size() != numFaces || input.FaceLevel.size() != numFaces)
  {
    error = "the input needs one FaceArea and Level per triangle";
    return result;
  }
  // The uniforms, as the mapper computes and uploads them.
  const double maxArea = MaxFaceArea(input);
  if (maxArea <= 0.0)
  {
    error = "FaceArea is zero everywhere (a mesh too small for float areas?)";
    return result;
  }
  const double diagonal = InputDiagonal(input.Points);
  refine::Uniforms u;
  u.MaxFaceArea = static_cast<float>(maxArea);
  u.MaxTessellationLevel = static_cast<float>(ClampedMaxTessellationLevel(parameters));
  u.MaxTessellationDistance = static_cast<float>(parameters.MaxDistance(diagonal));
  u.TessellationStartDistance = static_cast<float>(parameters.StartDistance(diagonal));
  u.RoundingLevel = static_cast<float>(RoundingLevel(parameters));

  const std::vector<refine::LevelEntry> levels = LevelTable(input, parameters);
  const int numLevels = static_cast<int>(levels.size());

  const glm::vec3 eye(parameters.CameraPosition);
  std::vector<float> own(numFaces);
  for (std::size_t f = 0; f < numFaces; ++f)
  {
    // centroid in double, stored as float (the face texture)
    glm::dvec3 c(0.0);
    for (int k = 0; k < 3; ++k)
    {
      c += glm::dvec3(input.Points[static_cast<std::size_t>(input.Faces[f][k])]) / 3.0;
    }
    const float distance = glm::length(glm::vec3(c) - eye);
    const int level = std::min(std::max(input.FaceLevel[f], 0), numLevels - 1);
    own[f] = refine::FaceLevel(distance, input.FaceArea[f], levels[level], u);
  }

  const auto neighbours = FaceNeighbours(input.Faces);
  result.resize(numFaces);
  for (std::size_t f = 0; f < numFaces; ++f)
  {
    FaceTessellation& t = result[f];
    if (own[f] <= 0.0f)
    {
      t.Inner = 0.0f;
      t.Outer = { { 0.0f, 0.0f, 0.0f } };
      continue;
    }
    // an edge takes the larger level of its two faces (no cracks)
    for (int k = 0; k < 3; ++k)
    {
      const std::int64_t n = neighbours[f][k];
      t.Outer[k] = n >= 0 ? std::max(own[f], own[static_cast<std::size_t>(n)]) : own[f];
    }
    t.Inner = own[f];
  }
  return result;
}

namespace
{
/// The input's table sizes and index ranges (ComputeFaceLevels checked the rest).
bool CheckTables(const RefinementInput& input, std::string& error)
{
  const std::size_t numFaces = input.Faces.size();
  const std::size_t numBones = input.BoneStart.size();
  const std::size_t numEntries = input.FaceBones.size();
  if (input.FaceBoneOffset.size() != numFaces || input.FaceBoneCount.size() != numFaces ||
    input.FaceBoneWeights.size() != numEntries || input.BoneEnd.size() != numBones ||
    input.BoneArcLength.size() != numBones || input.BoneLevel.size() != numBones ||
    input.BoneBranchLength.size() != numBones || input.BoneBranchRootWidth.size() != numBones ||
    (!input.TCoords.empty() && input.TCoords.size() != input.Points.size()) ||
    (!input.BonePoses.empty() && input.BonePoses.size() != numBones))
  {
    error = "the face, bone or face-bone tables have inconsistent sizes";
    return false;
  }
  for (std::size_t f = 0; f < numFaces; ++f)
  {
    const int o = input.FaceBoneOffset[f], n = input.FaceBoneCount[f];
    if (o < 0 || n < 0 || static_cast<std::size_t>(o) + static_cast<std::size_t>(n) > numEntries)
    {
      error = "a face's bone range lies outside FaceBones";
      return false;
    }
    for (int k = 0; k < 3; ++k)
    {
      if (input.Faces[f][k] < 0 ||
        static_cast<std::size_t>(input.Faces[f][k]) >= input.Points.size())
      {
        error = "a triangle names a point that does not exist";
        return false;
      }
    }
  }
  for (const std::int32_t bone : input.FaceBones)
  {
    if (bone < 0 || static_cast<std::size_t>(bone) >= numBones)
    {
      error = "FaceBones names a bone that is not in the bone table";
      return false;
    }
  }
  return true;
}

/// The texture tables, as the mapper uploads them.
struct PackedTables
{
  std::vector<glm::vec4> Entries;
  std::vector<glm::vec4> Bones;
  std::vector<glm::vec4> Poses; ///< treeBonePoses: the rows of each pose
};

PackedTables PackTables(const RefinementInput& input)
{
  const std::size_t numFaces = input.Faces.size();
  const std::size_t numBones = input.BoneStart.size();
  const std::size_t numEntries = input.FaceBones.size();
  PackedTables tables;
  tables.Entries.resize(numEntries);
  for (std::size_t e = 0; e < numEntries; ++e)
  {
    tables.Entries[e] = glm::vec4(static_cast<float>(input.FaceBones[e]), input.FaceBoneWeights[e]);
  }
  // Each bone's mean face area, weighted by its summed corner weights (the packer's).
  std::vector<double> areaSum(numBones, 0.0), weightSum(numBones, 0.0);
  for (std::size_t f = 0; f < numFaces; ++f)
  {
    for (int e = input.FaceBoneOffset[f]; e < input.FaceBoneOffset[f] + input.FaceBoneCount[f]; ++e)
    {
      const glm::vec3& w = input.FaceBoneWeights[static_cast<std::size_t>(e)];
      const double sum = static_cast<double>(w.x) + w.y + w.z;
      areaSum[static_cast<std::size_t>(input.FaceBones[static_cast<std::size_t>(e)])] +=
        sum * input.FaceArea[f];
      weightSum[static_cast<std::size_t>(input.FaceBones[static_cast<std::size_t>(e)])] += sum;
    }
  }
  tables.Bones.resize(3 * numBones);
  for (std::size_t b = 0; b < numBones; ++b)
  {
    tables.Bones[3 * b] = glm::vec4(input.BoneStart[b], input.BoneArcLength[b].x);
    tables.Bones[3 * b + 1] = glm::vec4(input.BoneEnd[b], input.BoneArcLength[b].y);
    tables.Bones[3 * b + 2] = glm::vec4(input.BoneBranchLength[b],
      input.BoneBranchRootWidth[b],
      input.BoneLevel[b],
      static_cast<float>(weightSum[b] > 0.0 ? areaSum[b] / weightSum[b] : 0.0));
  }
  tables.Poses.resize(3 * input.BonePoses.size());
  for (std::size_t b = 0; b < input.BonePoses.size(); ++b)
  {
    const BonePose& m = input.BonePoses[b];
    for (int row = 0; row < 3; ++row)
    {
      tables.Poses[3 * b + row] =
        glm::vec4(m[4 * row], m[4 * row + 1], m[4 * row + 2], m[4 * row + 3]);
    }
  }
  return tables;
}

/// Uniforms of the evaluation stage (ComputeFaceLevels resolved the distances).
refine::Uniforms EvaluationUniforms(const RefinementInput& input,
  const RefinementParameters& parameters)
{
  refine::Uniforms u;
  const double diagonal = InputDiagonal(input.Points);
  u.MaxTessellationLevel = static_cast<float>(ClampedMaxTessellationLevel(parameters));
  u.MaxTessellationDistance = static_cast<float>(parameters.MaxDistance(diagonal));
  u.TessellationStartDistance = static_cast<float>(parameters.StartDistance(diagonal));
  u.WidthMode = parameters.WidthMode;
  u.MinimumWidthFraction = static_cast<float>(parameters.MinimumWidthFraction);
  u.JunctionFalloff = static_cast<float>(parameters.JunctionFalloff);
  u.ChildWeightExponent = static_cast<float>(parameters.ClampedChildWeightExponent());
  u.DisplacementScale = static_cast<float>(parameters.DisplacementScale);
  u.DisplacementLevel = static_cast<float>(
    std::min(std::max(parameters.DisplacementLevel, refine::Parameters::DisplacementLevelRange.Min),
      refine::Parameters::DisplacementLevelRange.Max));
  u.DisplacementBandLimit = static_cast<float>(std::min(
    std::max(parameters.DisplacementBandLimit, refine::Parameters::DisplacementBandLimitRange.Min),
    refine::Parameters::DisplacementBandLimitRange.Max));
  u.RoundingLevel = RoundingLevel(parameters);
  u.MaxFaceArea = static_cast<float>(MaxFaceArea(input));
  return u;
}

/// Refines every face on its own, over the threads. The caller's chunk (the first, of the
/// same size as the others) reports for all and stops them all when told to abort. False
/// when aborted.
bool RefineFaces(const RefinementInput& input,
  const RefinementParameters& parameters,
  unsigned threads,
  const RefinementResult& result,
  std::vector<FaceOutput>& outputs,
  const WorkRange& work)
{
  const std::size_t numFaces = input.Faces.size();
  const PackedTables tables = PackTables(input);
  const refine::Uniforms u = EvaluationUniforms(input, parameters);
  const std::vector<refine::LevelEntry> levelTable = LevelTable(input, parameters);
  refine::DisplacementMap builtIn;
  if (parameters.Displacement.Values.empty())
  {
    builtIn.Width = builtIn.Height = 256;
    builtIn.Values = refine::BuildBarkMap(256);
  }
  else
  {
    builtIn = parameters.Displacement;
  }
  refine::BuildMipLevels(builtIn);
  const refine::DisplacementMap* displacement = &builtIn;
  const glm::vec3 eye(parameters.CameraPosition);
  const auto eyeDistance = [eye](glm::vec3 p) { return glm::length(p - eye); };

  if (threads == 0)
  {
    threads = ResolveThreadCount(0);
  }
  threads =
    static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(numFaces / 64, 1)));
  outputs.assign(numFaces, FaceOutput());
  std::atomic<bool> stop{ false };
  ParallelChunks(numFaces,
    threads,
    [&](std::size_t begin, std::size_t end, std::size_t chunk)
    {
      for (std::size_t f = begin; f < end && !stop.load(std::memory_order_relaxed); ++f)
      {
        RefineFace(static_cast<std::int64_t>(f),
          input,
          u,
          *displacement,
          eyeDistance,
          tables.Entries,
          tables.Bones,
          tables.Poses,
          result.DisplacementCorners[f],
          levelTable,
          result.Levels[f],
          parameters.MaxTessGenLevel,
          outputs[f]);
        if (chunk == 0 && !work.Step(f + 1 - begin, end - begin, 1024))
        {
          stop = true;
        }
      }
    });
  return !stop;
}

/// Welds the faces' vertices (corners by point, edge points by edge and index) in face order
/// into `result`, freeing each face's output as it goes. False when aborted.
bool MergeFaces(std::vector<FaceOutput>& outputs, RefinementResult& result, const WorkRange& work)
{
  std::unordered_map<std::int64_t, std::int64_t> baseIds;
  struct EdgePointHash
  {
    std::size_t operator()(const std::pair<std::uint64_t, int>& k) const
    {
      return std::hash<std::uint64_t>()(k.first * 131u + static_cast<std::uint64_t>(k.second));
    }
  };
  std::unordered_map<std::pair<std::uint64_t, int>, std::int64_t, EdgePointHash> edgeIds;
  std::vector<std::int64_t> global;
  const std::size_t numFaces = outputs.size();
  for (std::size_t f = 0; f < numFaces; ++f)
  {
    const FaceOutput& o = outputs[f];
    global.resize(o.Vertices.size());
    for (std::size_t v = 0; v < o.Vertices.size(); ++v)
    {
      const LocalVertex& lv = o.Vertices[v];
      const auto next = static_cast<std::int64_t>(result.Points.size());
      std::int64_t id = next;
      if (lv.Kind == 0)
      {
        id = baseIds.emplace(lv.A, next).first->second;
      }
      else if (lv.Kind == 1)
      {
        id = edgeIds.emplace(std::make_pair(EdgeKey(lv.A, lv.B), lv.Index), next).first->second;
      }
      if (id == next)
      {
        result.Points.push_back(lv.Position);
        result.Normals.push_back(lv.Normal);
        result.VertexFace.push_back(static_cast<std::int64_t>(f));
        result.VertexBarycentric.push_back(lv.Barycentric);
      }
      global[v] = id;
    }
    for (const auto& t : o.Triangles)
    {
      result.Triangles.push_back({ { global[t[0]], global[t[1]], global[t[2]] } });
      result.SourceFace.push_back(static_cast<std::int64_t>(f));
    }
    outputs[f] = FaceOutput(); // free as we go
    if (!work.Step(f + 1, numFaces, 4096))
    {
      return false;
    }
  }
  return true;
}

RefinementResult RefineTreeAtScale(const RefinementInput& input,
  const RefinementParameters& parameters,
  unsigned threads,
  WorkControl* control)
{
  const WorkRange work(control);
  RefinementResult result;
  const auto aborted = [&result]
  {
    result = RefinementResult();
    result.Error = std::string("refinement: ") + WorkAbortedMessage;
    return result;
  };
  if (!work.Report(0.0))
  {
    return aborted();
  }
  result.Levels = ComputeFaceLevels(input, parameters, result.Error);
  if (!result.Error.empty() || !CheckTables(input, result.Error))
  {
    return result;
  }
  result.DisplacementCorners =
    DisplacementCorners(input.Faces, input.TCoords, FaceNeighbours(input.Faces));
  // Faces refine independently; shared vertices are merged afterwards, in face order.
  std::vector<FaceOutput> outputs;
  if (!work.Report(0.1) ||
    !RefineFaces(input, parameters, threads, result, outputs, work.Part(0.1, 0.8)) ||
    !MergeFaces(outputs, result, work.Part(0.8, 1.0)))
  {
    return aborted();
  }
  return result;
}

bool AllFinite(const float* v, std::size_t n)
{
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!std::isfinite(v[i]))
    {
      return false;
    }
  }
  return true;
}
template<typename T>
bool AllFinite(const std::vector<T>& v)
{
  return AllFinite(reinterpret_cast<const float*>(v.data()), v.size() * sizeof(T) / sizeof(float));
}
} // namespace

RefinementResult RefineTree(const RefinementInput& input,
  const RefinementParameters& parameters,
  unsigned threads,
  WorkControl* control)
{
  RefinementResult result;
  if (!AllFinite(input.Points) || !AllFinite(input.FaceArea) || !AllFinite(input.BoneStart) ||
    !AllFinite(input.BoneEnd) || !AllFinite(input.BoneArcLength) ||
    !AllFinite(input.BoneBranchLength) || !AllFinite(input.BoneBranchRootWidth) ||
    !AllFinite(input.FaceBoneWeights) || !AllFinite(input.BonePoses))
  {
    result.Error = "the input holds values that are not finite in float (a coordinate or face "
                   "area beyond float range?)";
    return result;
  }
  // The float formulas square lengths (and the normals' finite differences square them
  // again), so a tree far from unit size overflows or underflows: beyond ~1e10 units its
  // normals vanish, beyond ~1e19 its points turn to NaN. Scaling by a power of two is exact
  // in float, so such a tree is refined at unit size and scaled back: the same result, in
  // every bit, as the same tree refined at a sane size. Within the range nothing changes
  // (the GPU comparison holds there).
  glm::dvec3 lo(std::numeric_limits<double>::max()), hi(-std::numeric_limits<double>::max());
  for (const auto& p : input.Points)
  {
    lo = glm::min(lo, glm::dvec3(p));
    hi = glm::max(hi, glm::dvec3(p));
  }
  const double diagonal = input.Points.empty() ? 0.0 : glm::length(hi - lo);
  if (!(diagonal > 0.0))
  {
    return RefineTreeAtScale(input, parameters, threads, control);
  }
  const int k = diagonal >= 0x1p-16 && diagonal <= 0x1p16 ? 0 : -std::ilogb(diagonal);
  if (k == 0)
  {
    return RefineTreeAtScale(input, parameters, threads, control);
  }
  RefinementInput moved = input;
  auto scaleAll = [k](auto& values, int times)
  {
    float* v = reinterpret_cast<float*>(values.data());
    const std::size_t n = values.size() * sizeof(values[0]) / sizeof(float);
    for (std::size_t i = 0; i < n; ++i)
    {
      v[i] = std::ldexp(v[i], times * k);
    }
  };
  scaleAll(moved.Points, 1);
  scaleAll(moved.BoneStart, 1);
  scaleAll(moved.BoneEnd, 1);
  scaleAll(moved.FaceArea, 2);
  scaleAll(moved.BoneArcLength, 1);
  scaleAll(moved.BoneBranchLength, 1);
  scaleAll(moved.BoneBranchRootWidth, 1);
  for (BonePose& pose : moved.BonePoses)
  {
    // a rigid pose at the new scale: the same rotation, the translation scaled
    for (const int t : { 3, 7, 11 })
    {
      pose[static_cast<std::size_t>(t)] = std::ldexp(pose[static_cast<std::size_t>(t)], k);
    }
  }
  RefinementParameters p = parameters;
  const double factor = std::ldexp(1.0, k);
  p.CameraPosition *= factor;
  p.MaxTessellationDistance *= factor;
  p.TessellationStartDistance *= factor;
  for (auto& cull : p.LevelCullDistances)
  {
    cull.second *= factor;
  }
  // Points and the other sizes come from separate arrays: scaled with the points, an area or
  // a bone of another size (a corrupt file) can leave float range.
  if (!AllFinite(moved.FaceArea) || !AllFinite(moved.BoneStart) || !AllFinite(moved.BoneEnd) ||
    !AllFinite(moved.BoneArcLength) || !AllFinite(moved.BoneBranchLength) ||
    !AllFinite(moved.BoneBranchRootWidth) || !AllFinite(moved.BonePoses))
  {
    char size[32];
    std::snprintf(size, sizeof size, "%.3g", diagonal);
    result.Error = std::string("the face areas or bone sizes do not fit the points' size: "
                               "scaled with the points (bounding diagonal ") +
      size + ") to unit size, they leave float range";
    return result;
  }
  result = RefineTreeAtScale(moved, p, threads, control);
  for (glm::vec3& q : result.Points)
  {
    for (int c = 0; c < 3; ++c)
    {
      q[c] = std::ldexp(q[c], -k);
    }
  }
  return result;
}

} // namespace treeremodel
