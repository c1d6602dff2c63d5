//VTK::System::Dec

// vtkTreeTessellationMapper, tessellation evaluation stage: places every vertex of
// the refined face around the face's bones (paper 3.3, Expression 3), adds the
// displacement map, and hands VTK's fragment stage the varyings it expects.

layout(triangles, fractional_odd_spacing, ccw) in;

in vec3 positionMCTC[];
in vec2 tcoordTC[];
in vec4 colorTC[];

uniform samplerBuffer treeFaces;     // see the control stage
uniform samplerBuffer treeFaceBones; // per entry: (bone id, weight at v0, v1, v2)
// 3 texels per bone: (start xyz, arc length at start), (end xyz, arc length at end),
// (branch length, branch root width, bone level, 0).
uniform samplerBuffer treeBones;
uniform sampler2D treeDisplacement;
// 3 texels per bone: the rows of its rest-to-posed transform [R | t]; read only
// when treePosed is 1 (the input or the mapper has bone poses).
uniform samplerBuffer treeBonePoses;
uniform int treePosed;

uniform mat4 MCDCMatrix;
uniform mat4 MCVCMatrix;
uniform int treePrimitiveBase; // first face of this draw call (patches are drawn in batches)
uniform mat3 normalMatrix;

uniform int treeWidthMode; // 0: Expression 1, 1: interpolated from the base mesh
uniform float treeMinimumWidthFraction;
uniform float treeJunctionFalloff;
uniform float treeDisplacementScale;
uniform float treeMaxTessellationLevel;
uniform float treeMaxTessellationDistance;
uniform float treeTessellationStartDistance;

//TREE::Output::Dec

int treeBoneOffset;
int treeBoneCount;
// per corner, 1 where the displacement map may show: 0 at both ends of an edge whose
// two faces unwrap u differently, so the map fades out along it from both sides alike
vec3 treeDisplacementCorners;
vec2 treeUV[3];

// Expression 1: width at normalised arc length x of a branch with the given root width.
float treeExpression1(float x, float rootWidth)
{
  return ((1.0 / (3.0 * x + 1.0)) - 0.25) / 0.75 * rootWidth;
}

vec3 treeClosestOnBone(vec3 p, vec3 s, vec3 e, out float t)
{
  vec3 axis = e - s;
  float len2 = dot(axis, axis);
  t = len2 > 0.0 ? clamp(dot(p - s, axis) / len2, 0.0, 1.0) : 0.0;
  return s + t * axis;
}

// How much of the displacement map shows at model point p: none beyond the distance
// where tessellation starts, rising with the level the largest faces get there.
// A function of position only, so shared edges and vertices agree.
float treeDisplacementFade(vec3 p)
{
  float distance = length((MCVCMatrix * vec4(p, 1.0)).xyz);
  if (distance >= treeTessellationStartDistance)
  {
    return 0.0;
  }
  float level = (1.0 - distance / treeMaxTessellationDistance) * treeMaxTessellationLevel;
  return clamp((level - 2.0) / 4.0, 0.0, 1.0);
}

// The refined surface at barycentric coordinates b (Expression 3).
vec3 treeEvaluate(vec3 b)
{
  vec3 p = b.x * positionMCTC[0] + b.y * positionMCTC[1] + b.z * positionMCTC[2];
  vec2 uv = b.x * treeUV[0] + b.y * treeUV[1] + b.z * treeUV[2];
  float bump = 0.0;
  if (treeDisplacementScale != 0.0)
  {
    float h = textureLod(treeDisplacement, uv, 0.0).r;
    bump = treeDisplacementScale * treeDisplacementFade(p) * dot(b, treeDisplacementCorners) *
      (2.0 * h - 1.0);
  }

  vec3 sum = vec3(0.0);
  float weightSum = 0.0;
  for (int k = 0; k < treeBoneCount; ++k)
  {
    vec4 entry = texelFetch(treeFaceBones, treeBoneOffset + k);
    float w = max(dot(b, entry.yzw), 0.0);
    if (w <= 0.0)
    {
      continue;
    }
    int bone = int(entry.x + 0.5);
    vec4 s = texelFetch(treeBones, 3 * bone);
    vec4 e = texelFetch(treeBones, 3 * bone + 1);
    vec4 m = texelFetch(treeBones, 3 * bone + 2);

    float t;
    vec3 c = treeClosestOnBone(p, s.xyz, e.xyz, t);
    vec3 offset = p - c;
    float r = length(offset);
    if (r <= 1e-12)
    {
      // on the bone itself: no direction to push along
      sum += w * p;
      weightSum += w;
      continue;
    }
    vec3 direction = offset / r;

    // each corner's own distance from this bone, interpolated: exact at the base
    // vertices whatever width model built them, round in between
    float t0, t1, t2;
    float r0 = length(positionMCTC[0] - treeClosestOnBone(positionMCTC[0], s.xyz, e.xyz, t0));
    float r1 = length(positionMCTC[1] - treeClosestOnBone(positionMCTC[1], s.xyz, e.xyz, t1));
    float r2 = length(positionMCTC[2] - treeClosestOnBone(positionMCTC[2], s.xyz, e.xyz, t2));
    float radius = dot(b, vec3(r0, r1, r2));
    if (treeWidthMode == 0)
    {
      // Expression 1 at the closest point, never thinner than the base mesh: the
      // wrapper keeps a simplified branch wide enough for its knuckles past the
      // point where Expression 1 runs out, and those widths are not in the bone table.
      float x = m.x > 0.0 ? clamp(mix(s.w, e.w, t) / m.x, 0.0, 1.0) : 0.0;
      float w1 = max(treeExpression1(x, m.y), treeMinimumWidthFraction * m.y);
      radius = max(radius, 0.5 * w1);
    }
    // relative to the branch's root radius, not the local one: a knuckle vertex far
    // from a bone would otherwise be pushed by a large amount
    radius += bump * 0.5 * m.y;

    // Junctions: a bone one level lower counts treeJunctionFalloff times more, so the
    // trunk's influence fades more slowly than the limb's. Within one level the factor
    // cancels in the normalisation.
    w *= pow(treeJunctionFalloff, -m.z);
    sum += w * (c + radius * direction);
    weightSum += w;
  }
  return weightSum > 0.0 ? sum / weightSum : p;
}

// Linear blend skinning of the rest-pose point p by the face's bones, with the
// plain interpolated weights: at a base vertex these are the vertex's own weights,
// and on an edge they depend on the edge's two vertices only, so both faces of an
// edge move its points identically and no crack opens (the junction fall-off above
// shapes the rest surface; it must not enter the skin).
vec3 treeSkin(vec3 b, vec3 p)
{
  if (treePosed == 0)
  {
    return p;
  }
  vec3 sum = vec3(0.0);
  float weightSum = 0.0;
  vec4 q = vec4(p, 1.0);
  for (int k = 0; k < treeBoneCount; ++k)
  {
    vec4 entry = texelFetch(treeFaceBones, treeBoneOffset + k);
    float w = max(dot(b, entry.yzw), 0.0);
    if (w <= 0.0)
    {
      continue;
    }
    int bone = int(entry.x + 0.5);
    sum += w *
      vec3(dot(texelFetch(treeBonePoses, 3 * bone), q),
        dot(texelFetch(treeBonePoses, 3 * bone + 1), q),
        dot(texelFetch(treeBonePoses, 3 * bone + 2), q));
    weightSum += w;
  }
  return weightSum > 0.0 ? sum / weightSum : p;
}

// The refined surface in the current pose.
vec3 treePosedEvaluate(vec3 b)
{
  return treeSkin(b, treeEvaluate(b));
}

// Tangent of the surface along barycentric direction d, by a one-sided difference
// that stays inside the face.
vec3 treeTangent(vec3 b, vec3 p, vec3 d, float h)
{
  vec3 q = b + h * d;
  if (min(q.x, min(q.y, q.z)) >= 0.0)
  {
    return (treePosedEvaluate(q) - p) / h;
  }
  return (p - treePosedEvaluate(b - h * d)) / h;
}

void main()
{
  vec3 b = gl_TessCoord.xyz;
  vec4 info = texelFetch(treeFaces, 3 * (treePrimitiveBase + gl_PrimitiveID) + 1);
  treeBoneOffset = int(info.y + 0.5);
  treeBoneCount = int(info.z + 0.5);
  int corners = int(info.w + 0.5);
  treeDisplacementCorners = vec3(float(corners & 1), float((corners >> 1) & 1), float((corners >> 2) & 1));

  // u runs around the branch; a face across the u seam (0.75 .. 0) would otherwise
  // squeeze the whole map into one face. The map repeats in u, so 1.0 matches 0.0.
  treeUV[0] = tcoordTC[0];
  treeUV[1] = tcoordTC[1];
  treeUV[2] = tcoordTC[2];
  float uMin = min(treeUV[0].x, min(treeUV[1].x, treeUV[2].x));
  float uMax = max(treeUV[0].x, max(treeUV[1].x, treeUV[2].x));
  if (uMax - uMin > 0.5)
  {
    for (int i = 0; i < 3; ++i)
    {
      treeUV[i].x += treeUV[i].x < 0.5 ? 1.0 : 0.0;
    }
  }

  vec3 p = treePosedEvaluate(b);
  const float h = 0.02;
  vec3 du = treeTangent(b, p, vec3(-1.0, 1.0, 0.0), h);
  vec3 dv = treeTangent(b, p, vec3(-1.0, 0.0, 1.0), h);
  vec3 n = cross(du, dv);
  float nl = length(n);
  if (nl <= 0.0)
  {
    vec3 q0 = treeSkin(vec3(1.0, 0.0, 0.0), positionMCTC[0]);
    vec3 q1 = treeSkin(vec3(0.0, 1.0, 0.0), positionMCTC[1]);
    vec3 q2 = treeSkin(vec3(0.0, 0.0, 1.0), positionMCTC[2]);
    n = cross(q1 - q0, q2 - q0);
    nl = max(length(n), 1e-30);
  }
  n /= nl;

  vec4 position = vec4(p, 1.0);
  gl_Position = MCDCMatrix * position;
  //TREE::Output::Impl
}
