// SPDX-License-Identifier: BSD-3-Clause
/**
 * @file TreeRefinementMath.h
 * @brief The tessellation mapper's shader formulas in GLM (float), for the CPU refinement.
 *
 * KEEP IN SYNC with Rendering/glsl/vtkTreeTessellationTCS.glsl (FaceLevel) and
 * Rendering/glsl/vtkTreeTessellationTES.glsl (Expression1 .. EvaluateNormal): each function
 * below is the GLSL function of the same name (without the `tree` prefix), line by line,
 * in the same float precision and the same order of operations, so that vtkTreeRefinement
 * and vtkTreeTessellationMapper compute the same levels and place the same vertices.
 * Testing/Rendering/TestTreeRefinementMatchesGPU fails when they drift apart.
 */
#ifndef treeremodel_TreeRefinementMath_h
#define treeremodel_TreeRefinementMath_h

#include <glm/glm.hpp>

#include <algorithm>
#include <cmath>
#include <vector>

namespace treeremodel
{
namespace refine
{

/// The shader uniforms (all float or int on the GPU).
struct Uniforms
{
  float MaxFaceArea = 1.0f;
  float MaxTessellationLevel = 16.0f;
  float RoundingLevel = 1.0f;
  float MaxTessellationDistance = 1.0f;
  float TessellationStartDistance = 1.0f;
  int WidthMode = 1; // 0: Expression 1, 1: interpolated from the base mesh
  float MinimumWidthFraction = 0.05f;
  float JunctionFalloff = 2.0f;
  float ChildWeightExponent = 3.0f;
  float DisplacementScale = 0.0f;
  float DisplacementLevel = 8.0f;
  float DisplacementBandLimit = 1.0f;
};

/// treeLevels texel: (cull distance, 0 = never; level weight).
struct LevelEntry
{
  float CullDistance = 0.0f;
  float Weight = 1.0f;
};

/// Single-channel map sampled like a GL_LINEAR / GL_REPEAT texture (Sample: level 0).
struct DisplacementMap
{
  int Width = 0;
  int Height = 0;
  std::vector<float> Values; ///< row-major, Width * Height

  float Sample(glm::vec2 uv) const
  {
    if (this->Width <= 0 || this->Height <= 0)
    {
      return 0.5f;
    }
    const float x = uv.x * static_cast<float>(this->Width) - 0.5f;
    const float y = uv.y * static_cast<float>(this->Height) - 0.5f;
    if (!std::isfinite(x) || !std::isfinite(y))
    {
      return 0.5f;
    }
    const float fx = std::floor(x), fy = std::floor(y);
    const float tx = x - fx, ty = y - fy;
    // Wrapped in float first (the texture repeats): a huge coordinate must not overflow the
    // int cast. Exact for whole numbers below 2^24, the same texels as wrapping the int.
    auto wrap = [](float i, int n)
    {
      const float m = static_cast<float>(n);
      const int k = static_cast<int>(i - m * std::floor(i / m));
      return std::min(std::max(k, 0), n - 1);
    };
    const int x0 = wrap(fx, this->Width);
    const int x1 = (x0 + 1) % this->Width;
    const int y0 = wrap(fy, this->Height);
    const int y1 = (y0 + 1) % this->Height;
    auto at = [this](int i, int j)
    { return this->Values[static_cast<std::size_t>(j) * this->Width + i]; };
    const float a = at(x0, y0) + tx * (at(x1, y0) - at(x0, y0));
    const float b = at(x0, y1) + tx * (at(x1, y1) - at(x0, y1));
    return a + ty * (b - a);
  }

  /// Coarser copies, each half the size of the one before down to 1 x 1 (BuildMipLevels):
  /// the mipmap levels 1, 2, ... that the mapper uploads beside this level 0.
  std::vector<DisplacementMap> Mips;

  /// Sampled like a GL_LINEAR_MIPMAP_LINEAR texture with textureLod(uv, lod): bilinear on
  /// the two levels around `lod`, mixed by its fraction. Level 0 alone without Mips.
  float SampleLod(glm::vec2 uv, float lod) const
  {
    const int last = static_cast<int>(this->Mips.size());
    lod = std::min(std::max(lod, 0.0f), static_cast<float>(last));
    const int l0 = static_cast<int>(std::floor(lod));
    const float f = lod - static_cast<float>(l0);
    auto level = [this](int l) -> const DisplacementMap&
    { return l == 0 ? *this : this->Mips[static_cast<std::size_t>(l - 1)]; };
    const float a = level(l0).Sample(uv);
    if (f <= 0.0f || l0 >= last)
    {
      return a;
    }
    return a + f * (level(l0 + 1).Sample(uv) - a);
  }
};

/// Fills map.Mips: each level the 2 x 2 box average of the one before (wrapping, as the
/// texture repeats), max(1, size / 2) on each side, down to 1 x 1.
void BuildMipLevels(DisplacementMap& map);

/// The built-in procedural bark map (furrows along v, noise), size x size, in [0, 1].
/// The mapper uploads this very array when it has no DisplacementMap.
std::vector<float> BuildBarkMap(int size);

// --- vtkTreeTessellationTCS.glsl -------------------------------------------------

/// treeFaceLevel: `distance` is the length of the face centroid in eye coordinates.
inline float FaceLevel(float distance, float area, const LevelEntry& perLevel, const Uniforms& u)
{
  if (perLevel.CullDistance > 0.0f && distance > perLevel.CullDistance)
  {
    return 0.0f;
  }
  if (distance >= u.TessellationStartDistance)
  {
    return 1.0f;
  }
  // Expression 2, weighted per branch level, and the rounding floor
  const float near =
    (1.0f - distance / u.MaxTessellationDistance) * u.MaxTessellationLevel * perLevel.Weight;
  const float t = std::max(near * (area / u.MaxFaceArea), std::min(near, u.RoundingLevel));
  return glm::clamp(t, 1.0f, u.MaxTessellationLevel);
}

// --- vtkTreeTessellationTES.glsl -------------------------------------------------

/// One patch: what the evaluation stage reads for gl_PrimitiveID.
struct Patch
{
  glm::vec3 Position[3];  ///< positionMCTC
  glm::vec2 UV[3];        ///< treeUV (after the seam fix, see FixSeam)
  const glm::vec4* Bones; ///< treeFaceBones from the face's offset: (bone id, weight v0, v1, v2)
  int BoneCount;
  const glm::vec4* BoneTable;            ///< treeBones: 3 texels per bone
  const glm::vec4* Poses = nullptr;      ///< treeBonePoses: 3 texels (rows) per bone; nullptr: rest
  glm::vec3 DisplacementCorners{ 1.0f }; ///< treeDisplacementCorners (TreeRefinement.h)
  const LevelEntry* Levels = nullptr;    ///< treeLevels, for the displacement's fade
  int NumberOfLevels = 0;
};

inline float Expression1(float x, float rootWidth)
{
  return ((1.0f / (3.0f * x + 1.0f)) - 0.25f) / 0.75f * rootWidth;
}

/// treeOnBoneLine: p's foot on the bone's line (not clamped to the bone: past a joint the
/// next bone's tube continues straight instead of closing into a sphere around the end,
/// which would pull a blend of the two towards the axis and crease it); `t` is the foot's
/// parameter clamped to the bone, for the arc length.
inline glm::vec3 OnBoneLine(glm::vec3 p, glm::vec3 s, glm::vec3 e, float& t)
{
  const glm::vec3 axis = e - s;
  const float len2 = glm::dot(axis, axis);
  const float along = len2 > 0.0f ? glm::dot(p - s, axis) / len2 : 0.0f;
  t = glm::clamp(along, 0.0f, 1.0f);
  return s + along * axis;
}

/// Each corner's rest distance from the bone s..e. Constant per face and bone, so
/// vtkTreeTessellationMapper computes it once, on upload, into the face-bone table
/// (the evaluation stage reads it as the second texel of an entry).
inline glm::vec3 CornerDistances(const glm::vec3 corner[3], glm::vec3 s, glm::vec3 e)
{
  glm::vec3 r;
  for (int k = 0; k < 3; ++k)
  {
    float t;
    r[k] = glm::length(corner[k] - OnBoneLine(corner[k], s, e, t));
  }
  return r;
}

/// treeBoneFaceLevel: the level the control stage gives a typical face of a bone at eye
/// distance `distance` (`faceArea`: the bone's mean face area, `weight`: its branch
/// level's), 0 beyond the start distance. The displacement is faded and band-limited by it,
/// a function of the point and the bone, so the two faces of an edge agree.
inline float BoneFaceLevel(float distance, float faceArea, float weight, const Uniforms& u)
{
  if (distance >= u.TessellationStartDistance)
  {
    return 0.0f;
  }
  const float near =
    (1.0f - distance / u.MaxTessellationDistance) * u.MaxTessellationLevel * weight;
  return glm::clamp(std::max(near * (faceArea / u.MaxFaceArea), std::min(near, u.RoundingLevel)),
    1.0f,
    u.MaxTessellationLevel);
}

/// treeDisplacementFade: how much of the map shows around a bone whose faces get `level`
/// (BoneFaceLevel): it fades in between a quarter of DisplacementLevel and DisplacementLevel.
inline float DisplacementFade(float level, const Uniforms& u)
{
  if (level <= 0.0f)
  {
    return 0.0f;
  }
  return glm::clamp(
    (level - 0.25f * u.DisplacementLevel) / (0.75f * u.DisplacementLevel), 0.0f, 1.0f);
}

/// treeDisplacementLod: the mipmap level of a map `width` texels around the branch that
/// faces at `level` can carry. A ring side spans a quarter of the map's width in `level`
/// segments; level log2(texels per segment) holds wavelengths down to two segments (the
/// samples' Nyquist limit), and DisplacementBandLimit octaves more keep the bark's relief
/// and drop what would only alias into creases (docs/benchmarks.md, issue 20).
inline float DisplacementLod(float level, float width, const Uniforms& u)
{
  const float texelsPerSegment = 0.25f * width / std::max(level, 1.0f);
  return std::max(std::log2(std::max(texelsPerSegment, 1e-6f)) + u.DisplacementBandLimit, 0.0f);
}

/// The seam fix of the evaluation stage's main (u wraps around the branch).
inline void FixSeam(glm::vec2 uv[3])
{
  const float uMin = std::min(uv[0].x, std::min(uv[1].x, uv[2].x));
  const float uMax = std::max(uv[0].x, std::max(uv[1].x, uv[2].x));
  if (uMax - uMin > 0.5f)
  {
    for (int i = 0; i < 3; ++i)
    {
      uv[i].x += uv[i].x < 0.5f ? 1.0f : 0.0f;
    }
  }
}

/// treeEvaluate (Expression 3). `eye` maps a model point to its eye-space distance.
template<typename EyeDistance>
glm::vec3 Evaluate(const Patch& patch,
  glm::vec3 b,
  const Uniforms& u,
  const DisplacementMap& displacement,
  const EyeDistance& eye)
{
  const glm::vec3 p = b.x * patch.Position[0] + b.y * patch.Position[1] + b.z * patch.Position[2];
  const glm::vec2 uv = b.x * patch.UV[0] + b.y * patch.UV[1] + b.z * patch.UV[2];
  // The map is read once, after the bones: at the mean of their mipmap levels
  // (DisplacementLod), weighted by how much of the bark each carries here, and added along
  // their weighted, faded directions. A function of the point, as the weights are.
  float bumpScale = 0.0f;
  float distance = 0.0f;
  if (u.DisplacementScale != 0.0f)
  {
    bumpScale = u.DisplacementScale * glm::dot(b, patch.DisplacementCorners);
    distance = eye(p);
  }

  glm::vec3 sum(0.0f);
  float weightSum = 0.0f;
  glm::vec3 bumpSum(0.0f);
  float lodSum = 0.0f, lodWeight = 0.0f;
  for (int k = 0; k < patch.BoneCount; ++k)
  {
    const glm::vec4 entry = patch.Bones[k];
    float w = std::max(glm::dot(b, glm::vec3(entry.y, entry.z, entry.w)), 0.0f);
    if (w <= 0.0f)
    {
      continue;
    }
    const int bone = static_cast<int>(entry.x + 0.5f);
    const glm::vec4 s = patch.BoneTable[3 * bone];
    const glm::vec4 e = patch.BoneTable[3 * bone + 1];
    const glm::vec4 m = patch.BoneTable[3 * bone + 2];

    float t;
    const glm::vec3 c = OnBoneLine(p, glm::vec3(s), glm::vec3(e), t);
    const glm::vec3 offset = p - c;
    const float r = glm::length(offset);
    if (r <= 1e-12f)
    {
      sum += w * p;
      weightSum += w;
      continue;
    }
    const glm::vec3 direction = offset / r;

    float radius = glm::dot(b, CornerDistances(patch.Position, glm::vec3(s), glm::vec3(e)));
    if (u.WidthMode == 0)
    {
      const float x = m.x > 0.0f ? glm::clamp(glm::mix(s.w, e.w, t) / m.x, 0.0f, 1.0f) : 0.0f;
      const float w1 = std::max(Expression1(x, m.y), u.MinimumWidthFraction * m.y);
      radius = std::max(radius, 0.5f * w1);
    }

    // a branch's first bone (level above 0, starting at arc length 0) sharpened, so the
    // child's root shapes only the faces close to it (Parameters::ChildWeightExponent)
    if (m.z > 0.5f && s.w <= 0.0f && u.ChildWeightExponent != 1.0f)
    {
      w = std::pow(w, u.ChildWeightExponent);
    }
    w *= std::pow(u.JunctionFalloff, -m.z);
    sum += w * (c + radius * direction);
    weightSum += w;

    if (bumpScale != 0.0f)
    {
      const int level =
        std::min(std::max(static_cast<int>(m.z + 0.5f), 0), std::max(patch.NumberOfLevels - 1, 0));
      const float weight = patch.Levels ? patch.Levels[level].Weight : 1.0f;
      const float faceLevel = BoneFaceLevel(distance, m.w, weight, u);
      const float fade = DisplacementFade(faceLevel, u);
      // relative to the branch's root radius, not the local one: a knuckle vertex far from
      // a bone would otherwise be pushed by a large amount
      bumpSum += (w * fade * 0.5f * m.y) * direction;
      lodSum += w * fade * DisplacementLod(faceLevel, static_cast<float>(displacement.Width), u);
      lodWeight += w * fade;
    }
  }
  if (lodWeight > 0.0f)
  {
    const float h = displacement.SampleLod(uv, lodSum / lodWeight);
    sum += (bumpScale * (2.0f * h - 1.0f)) * bumpSum;
  }
  return weightSum > 0.0f ? sum / weightSum : p;
}

/// treeSkin: linear blend skinning of the rest-pose point p by the face's bones, with
/// the plain interpolated weights (no junction fall-off: that shapes the surface,
/// while the skin must move shared edge points identically from both faces).
inline glm::vec3 Skin(const Patch& patch, glm::vec3 b, glm::vec3 p)
{
  if (patch.Poses == nullptr)
  {
    return p;
  }
  glm::vec3 sum(0.0f);
  float weightSum = 0.0f;
  const glm::vec4 q(p, 1.0f);
  for (int k = 0; k < patch.BoneCount; ++k)
  {
    const glm::vec4 entry = patch.Bones[k];
    const float w = std::max(glm::dot(b, glm::vec3(entry.y, entry.z, entry.w)), 0.0f);
    if (w <= 0.0f)
    {
      continue;
    }
    const int bone = static_cast<int>(entry.x + 0.5f);
    const glm::vec4* m = patch.Poses + 3 * bone;
    sum += w * glm::vec3(glm::dot(m[0], q), glm::dot(m[1], q), glm::dot(m[2], q));
    weightSum += w;
  }
  return weightSum > 0.0f ? sum / weightSum : p;
}

/// treePosedEvaluate: the refined surface, then skinned.
template<typename EyeDistance>
glm::vec3 PosedEvaluate(const Patch& patch,
  glm::vec3 b,
  const Uniforms& u,
  const DisplacementMap& displacement,
  const EyeDistance& eye)
{
  return Skin(patch, b, Evaluate(patch, b, u, displacement, eye));
}

/// treeTangent: one-sided difference along barycentric direction d, inside the face.
template<typename EyeDistance>
glm::vec3 Tangent(const Patch& patch,
  glm::vec3 b,
  glm::vec3 p,
  glm::vec3 d,
  float h,
  const Uniforms& u,
  const DisplacementMap& displacement,
  const EyeDistance& eye)
{
  const glm::vec3 q = b + h * d;
  if (std::min(q.x, std::min(q.y, q.z)) >= 0.0f)
  {
    return (PosedEvaluate(patch, q, u, displacement, eye) - p) / h;
  }
  return (p - PosedEvaluate(patch, b - h * d, u, displacement, eye)) / h;
}

/// The position and model-space normal of the evaluation stage's main.
template<typename EyeDistance>
void EvaluateVertex(const Patch& patch,
  glm::vec3 b,
  const Uniforms& u,
  const DisplacementMap& displacement,
  const EyeDistance& eye,
  glm::vec3& p,
  glm::vec3& n)
{
  p = PosedEvaluate(patch, b, u, displacement, eye);
  const float h = 0.02f;
  const glm::vec3 du = Tangent(patch, b, p, glm::vec3(-1.0f, 1.0f, 0.0f), h, u, displacement, eye);
  const glm::vec3 dv = Tangent(patch, b, p, glm::vec3(-1.0f, 0.0f, 1.0f), h, u, displacement, eye);
  n = glm::cross(du, dv);
  float nl = glm::length(n);
  if (nl <= 0.0f)
  {
    const glm::vec3 q0 = Skin(patch, glm::vec3(1.0f, 0.0f, 0.0f), patch.Position[0]);
    const glm::vec3 q1 = Skin(patch, glm::vec3(0.0f, 1.0f, 0.0f), patch.Position[1]);
    const glm::vec3 q2 = Skin(patch, glm::vec3(0.0f, 0.0f, 1.0f), patch.Position[2]);
    n = glm::cross(q1 - q0, q2 - q0);
    nl = std::max(glm::length(n), 1e-30f);
  }
  n /= nl;
}

} // namespace refine
} // namespace treeremodel

#endif
