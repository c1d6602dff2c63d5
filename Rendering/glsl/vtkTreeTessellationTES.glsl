//VTK::System::Dec

// vtkTreeTessellationMapper, tessellation evaluation stage: places every vertex of
// the refined face around the face's bones (paper 3.3, Expression 3), adds the
// displacement map, and hands VTK's fragment stage the varyings it expects.

layout(triangles, fractional_odd_spacing, ccw) in;

in vec3 positionMCTC[];
in vec2 tcoordTC[];
in vec4 colorTC[];

// The tables' layouts (TREE_FACE_*, TREE_FACE_BONE_*, TREE_BONE_*, TREE_POSE_*,
// TREE_TEXEL, TREE_COMPONENT) are #defines from Core/TreeTableLayout.h, injected
// with the system declarations.
uniform samplerBuffer treeFaces;     // per face
uniform samplerBuffer treeFaceBones; // per (face, bone) entry
uniform samplerBuffer treeBones;     // per bone
uniform sampler2D treeDisplacement;
uniform samplerBuffer treeLevels; // per branch level: its weight, for the displacement's fade
uniform int treeNumberOfLevels;
// per bone, the rows of its rest-to-posed transform [R | t]; read only when treePosed
// is 1 (the input or the mapper has bone poses).
uniform samplerBuffer treeBonePoses;
uniform int treePosed;

uniform mat4 MCDCMatrix;
uniform mat4 MCVCMatrix;
uniform int treePrimitiveBase; // first face of this draw call (patches are drawn in batches)
uniform mat3 normalMatrix;
// Positions and lengths here are in model units times treeModelScale (a power of two
// that makes the tree about unit size; see the vertex stage); VTK's matrices take
// model coordinates.
uniform float treeModelScale;
uniform float treeModelScaleInverse;

uniform int treeWidthMode; // 0: Expression 1, 1: interpolated from the base mesh
uniform float treeMinimumWidthFraction;
uniform float treeJunctionFalloff;
uniform float treeChildWeightExponent;
uniform float treeDisplacementScale;
uniform float treeMaxTessellationLevel;
uniform float treeMaxTessellationDistance;
uniform float treeTessellationStartDistance;
uniform float treeMaxFaceArea;
uniform float treeRoundingLevel;
uniform float treeDisplacementLevel;
uniform float treeDisplacementBandLimit;

// Model to eye: MCVCMatrix, times the instance's placement when drawn instanced by
// vtkTreeForestMapper (TREE_INSTANCED); bone poses of the instance start at treePoseBase.
mat4 treeModelView;
int treePoseBase;
#ifdef TREE_INSTANCED
patch in int treeInstanceTC;
uniform samplerBuffer treeInstances;
mat4 treeInstanceMatrix;
#endif

//TREE::Output::Dec

int treeBoneOffset;
int treeBoneCount;
// per corner, 1 where the displacement map may show: 0 at both ends of an edge whose
// two faces unwrap u differently, so the map fades out along it from both sides alike
vec3 treeDisplacementCorners;
vec2 treeUV[3];
float treeDisplacementWidth; // the map's level-0 width in texels

// Expression 1: width at normalised arc length x of a branch with the given root width.
float treeExpression1(float x, float rootWidth)
{
  return ((1.0 / (3.0 * x + 1.0)) - 0.25) / 0.75 * rootWidth;
}

// p's foot on the bone's line, not clamped to the bone: past a joint the next bone's tube
// continues straight instead of closing into a sphere around the end, which would pull a
// blend of the two towards the axis and crease it. t: the foot clamped to the bone.
vec3 treeOnBoneLine(vec3 p, vec3 s, vec3 e, out float t)
{
  vec3 axis = e - s;
  float len2 = dot(axis, axis);
  float along = len2 > 0.0 ? dot(p - s, axis) / len2 : 0.0;
  t = clamp(along, 0.0, 1.0);
  return s + along * axis;
}

// The level the control stage gives a typical face of a bone at eye distance
// `distance` (its mean face area and its branch level's weight), 0 beyond the start
// distance. The displacement is faded and band-limited by it: a function of the point
// and the bone, so shared edges and vertices agree.
float treeBoneFaceLevel(float distance, float faceArea, float weight)
{
  if (distance >= treeTessellationStartDistance)
  {
    return 0.0;
  }
  float nearLevel =
    (1.0 - distance / treeMaxTessellationDistance) * treeMaxTessellationLevel * weight;
  return clamp(max(nearLevel * (faceArea / treeMaxFaceArea), min(nearLevel, treeRoundingLevel)),
    1.0, treeMaxTessellationLevel);
}

// How much of the map shows around a bone whose faces get `level`: it fades in between a
// quarter of treeDisplacementLevel and treeDisplacementLevel.
float treeDisplacementFade(float level)
{
  if (level <= 0.0)
  {
    return 0.0;
  }
  return clamp(
    (level - 0.25 * treeDisplacementLevel) / (0.75 * treeDisplacementLevel), 0.0, 1.0);
}

// The mipmap level that faces at `level` can carry: a ring side spans a quarter of the
// map's width in `level` segments; log2(texels per segment) holds wavelengths down to two
// segments, and treeDisplacementBandLimit octaves more keep the relief and drop what
// would only alias into creases.
float treeDisplacementLod(float level)
{
  float texelsPerSegment = 0.25 * treeDisplacementWidth / max(level, 1.0);
  return max(log2(max(texelsPerSegment, 1e-6)) + treeDisplacementBandLimit, 0.0);
}

// One surface sample: barycentric coordinates, the interpolated (unrefined) point,
// the displacement there, and the running sums of Expression 3 and of the skin.
struct TreeSample
{
  vec3 b;
  vec3 p;
  vec2 uv;
  float bumpScale; // the displacement's amplitude there, before the map and the fade
  float distance;  // of p from the eye
  // the bones' weighted, faded directions for the displacement and their mean mipmap level
  // (treeRestPoint reads the map once)
  vec3 bumpSum;
  float lodSum;
  float lodWeight;
  vec3 sum;
  float weightSum;
  vec3 skinSum;
  float skinWeightSum;
};

TreeSample treeStartSample(vec3 b)
{
  TreeSample q;
  q.b = b;
  q.p = b.x * positionMCTC[0] + b.y * positionMCTC[1] + b.z * positionMCTC[2];
  q.uv = b.x * treeUV[0] + b.y * treeUV[1] + b.z * treeUV[2];
  q.bumpScale = 0.0;
  q.distance = 0.0;
  if (treeDisplacementScale != 0.0)
  {
    // the map is sampled per bone, band-limited by the bone's level (treeAddBone)
    q.bumpScale = treeDisplacementScale * dot(b, treeDisplacementCorners);
    q.distance =
      length((treeModelView * vec4(q.p * treeModelScaleInverse, 1.0)).xyz * treeModelScale);
  }
  q.sum = vec3(0.0);
  q.weightSum = 0.0;
  q.bumpSum = vec3(0.0);
  q.lodSum = 0.0;
  q.lodWeight = 0.0;
  return q;
}

// One bone's term of Expression 3 at sample q. The bone's data (entry: id and
// weights, the weights as .yzw; radii: the corners' rest distances; s, e, m: the bone
// table's texels of the start, the end and the branch) is fetched once per bone for
// all samples of the vertex.
void treeAddBone(inout TreeSample q, vec4 entry, vec3 radii, vec4 s, vec4 e, vec4 m, float falloff,
  float exponent, float levelWeight)
{
  float w = max(dot(q.b, entry.yzw), 0.0);
  if (w <= 0.0)
  {
    return;
  }
  float t;
  vec3 c = treeOnBoneLine(q.p, s.xyz, e.xyz, t);
  vec3 offset = q.p - c;
  float r = length(offset);
  if (r <= 1e-12)
  {
    // on the bone itself: no direction to push along
    q.sum += w * q.p;
    q.weightSum += w;
    return;
  }
  vec3 direction = offset / r;

  // each corner's own distance from this bone, interpolated: exact at the base
  // vertices whatever width model built them, round in between
  float radius = dot(q.b, radii);
  if (treeWidthMode == 0)
  {
    // Expression 1 at the closest point, never thinner than the base mesh: the
    // wrapper keeps a simplified branch wide enough for its knuckles past the
    // point where Expression 1 runs out, and those widths are not in the bone table.
    float branchLength = m[TREE_COMPONENT(TREE_BONE_BRANCH_LENGTH)];
    float arcLength = mix(s[TREE_COMPONENT(TREE_BONE_START_ARC_LENGTH)],
      e[TREE_COMPONENT(TREE_BONE_END_ARC_LENGTH)], t);
    float x = branchLength > 0.0 ? clamp(arcLength / branchLength, 0.0, 1.0) : 0.0;
    float rootWidth = m[TREE_COMPONENT(TREE_BONE_BRANCH_ROOT_WIDTH)];
    float w1 = max(treeExpression1(x, rootWidth), treeMinimumWidthFraction * rootWidth);
    radius = max(radius, 0.5 * w1);
  }

  // Junctions: a branch's first bone sharpened (exponent, see treeEvaluate), so the
  // child's root shapes only the faces close to it and the parent stays round; then a
  // bone one level lower counts treeJunctionFalloff times more, so the trunk's influence
  // fades more slowly than the limb's. Within one level the factor cancels in the
  // normalisation.
  if (exponent != 1.0)
  {
    w = pow(w, exponent);
  }
  w *= falloff;
  q.sum += w * (c + radius * direction);
  q.weightSum += w;

  // the displacement, faded and band-limited per bone by the level its faces get
  // (treeBoneFaceLevel), relative to the branch's root radius, not the local one: a
  // knuckle vertex far from a bone would otherwise be pushed by a large amount
  if (q.bumpScale != 0.0)
  {
    float level = treeBoneFaceLevel(q.distance, m[TREE_COMPONENT(TREE_BONE_FACE_AREA)], levelWeight);
    float fade = treeDisplacementFade(level);
    q.bumpSum += (w * fade * 0.5 * m[TREE_COMPONENT(TREE_BONE_BRANCH_ROOT_WIDTH)]) * direction;
    q.lodSum += w * fade * treeDisplacementLod(level);
    q.lodWeight += w * fade;
  }
}

// The refined rest surface at the sample (Expression 3).
vec3 treeRestPoint(TreeSample q)
{
  if (q.lodWeight > 0.0)
  {
    float h = textureLod(treeDisplacement, q.uv, q.lodSum / q.lodWeight).r;
    q.sum += (q.bumpScale * (2.0 * h - 1.0)) * q.bumpSum;
  }
  return q.weightSum > 0.0 ? q.sum / q.weightSum : q.p;
}

// Linear blend skinning of the sample's rest point x by one bone, with the plain
// interpolated weights: at a base vertex these are the vertex's own weights, and on
// an edge they depend on the edge's two vertices only, so both faces of an edge move
// its points identically and no crack opens (the junction fall-off above shapes the
// rest surface; it must not enter the skin).
void treeSkinBone(inout TreeSample q, vec4 x, vec4 entry, vec4 r0, vec4 r1, vec4 r2)
{
  float w = max(dot(q.b, entry.yzw), 0.0);
  if (w > 0.0)
  {
    q.skinSum += w * vec3(dot(r0, x), dot(r1, x), dot(r2, x));
    q.skinWeightSum += w;
  }
}

// The refined surface in the current pose at three samples at once: one pass over
// the face's bones for the surface and, when posed, one for the skin. (Three passes
// of one sample each cost llvmpipe, which runs this stage on one CPU core, a third
// more per frame; local arrays of bone data cost it more still.)
void treeEvaluate(inout TreeSample q0, inout TreeSample q1, inout TreeSample q2,
  out vec3 p0, out vec3 p1, out vec3 p2)
{
  for (int k = 0; k < treeBoneCount; ++k)
  {
    int entryTexel = TREE_FACE_BONE_TEXELS * (treeBoneOffset + k);
    vec4 entry = texelFetch(treeFaceBones, entryTexel + TREE_TEXEL(TREE_FACE_BONE_BONE));
    vec3 radii =
      texelFetch(treeFaceBones, entryTexel + TREE_TEXEL(TREE_FACE_BONE_CORNER_DISTANCES)).xyz;
    int bone = int(entry[TREE_COMPONENT(TREE_FACE_BONE_BONE)] + 0.5);
    int boneTexel = TREE_BONE_TEXELS * bone;
    vec4 s = texelFetch(treeBones, boneTexel + TREE_TEXEL(TREE_BONE_START));
    vec4 e = texelFetch(treeBones, boneTexel + TREE_TEXEL(TREE_BONE_END));
    vec4 m = texelFetch(treeBones, boneTexel + TREE_TEXEL(TREE_BONE_BRANCH_LENGTH));
    float falloff = pow(treeJunctionFalloff, -m[TREE_COMPONENT(TREE_BONE_LEVEL)]);
    // treeChildWeightExponent for a branch's first bone (above level 0, from arc length 0)
    float exponent = m[TREE_COMPONENT(TREE_BONE_LEVEL)] > 0.5 &&
        s[TREE_COMPONENT(TREE_BONE_START_ARC_LENGTH)] <= 0.0
      ? treeChildWeightExponent
      : 1.0;
    int level =
      clamp(int(m[TREE_COMPONENT(TREE_BONE_LEVEL)] + 0.5), 0, max(treeNumberOfLevels - 1, 0));
    float levelWeight = texelFetch(treeLevels, TREE_LEVEL_TEXELS * level +
      TREE_TEXEL(TREE_LEVEL_WEIGHT))[TREE_COMPONENT(TREE_LEVEL_WEIGHT)];
    treeAddBone(q0, entry, radii, s, e, m, falloff, exponent, levelWeight);
    treeAddBone(q1, entry, radii, s, e, m, falloff, exponent, levelWeight);
    treeAddBone(q2, entry, radii, s, e, m, falloff, exponent, levelWeight);
  }
  p0 = treeRestPoint(q0);
  p1 = treeRestPoint(q1);
  p2 = treeRestPoint(q2);
  if (treePosed == 0)
  {
    return;
  }
  vec4 x0 = vec4(p0, 1.0), x1 = vec4(p1, 1.0), x2 = vec4(p2, 1.0);
  q0.skinSum = q1.skinSum = q2.skinSum = vec3(0.0);
  q0.skinWeightSum = q1.skinWeightSum = q2.skinWeightSum = 0.0;
  for (int k = 0; k < treeBoneCount; ++k)
  {
    vec4 entry = texelFetch(treeFaceBones,
      TREE_FACE_BONE_TEXELS * (treeBoneOffset + k) + TREE_TEXEL(TREE_FACE_BONE_BONE));
    int bone = int(entry[TREE_COMPONENT(TREE_FACE_BONE_BONE)] + 0.5);
    int poseTexel = TREE_POSE_TEXELS * (treePoseBase + bone) + TREE_TEXEL(TREE_POSE_ROWS);
    vec4 r0 = texelFetch(treeBonePoses, poseTexel);
    vec4 r1 = texelFetch(treeBonePoses, poseTexel + 1);
    vec4 r2 = texelFetch(treeBonePoses, poseTexel + 2);
    treeSkinBone(q0, x0, entry, r0, r1, r2);
    treeSkinBone(q1, x1, entry, r0, r1, r2);
    treeSkinBone(q2, x2, entry, r0, r1, r2);
  }
  p0 = q0.skinWeightSum > 0.0 ? q0.skinSum / q0.skinWeightSum : p0;
  p1 = q1.skinWeightSum > 0.0 ? q1.skinSum / q1.skinWeightSum : p1;
  p2 = q2.skinWeightSum > 0.0 ? q2.skinSum / q2.skinWeightSum : p2;
}

// Corner point x of the base face (barycentric b) in the current pose.
vec3 treeSkinCorner(vec3 b, vec3 x)
{
  if (treePosed == 0)
  {
    return x;
  }
  TreeSample q;
  q.b = b;
  q.skinSum = vec3(0.0);
  q.skinWeightSum = 0.0;
  for (int k = 0; k < treeBoneCount; ++k)
  {
    vec4 entry = texelFetch(treeFaceBones,
      TREE_FACE_BONE_TEXELS * (treeBoneOffset + k) + TREE_TEXEL(TREE_FACE_BONE_BONE));
    int bone = int(entry[TREE_COMPONENT(TREE_FACE_BONE_BONE)] + 0.5);
    int poseTexel = TREE_POSE_TEXELS * (treePoseBase + bone) + TREE_TEXEL(TREE_POSE_ROWS);
    treeSkinBone(q, vec4(x, 1.0), entry, texelFetch(treeBonePoses, poseTexel),
      texelFetch(treeBonePoses, poseTexel + 1), texelFetch(treeBonePoses, poseTexel + 2));
  }
  return q.skinWeightSum > 0.0 ? q.skinSum / q.skinWeightSum : x;
}

// Where the one-sided difference along barycentric direction d samples: forward
// while that stays inside the face, else backward (sign -1).
vec3 treeDifferenceSample(vec3 b, vec3 d, float h, out float sign)
{
  vec3 q = b + h * d;
  sign = min(q.x, min(q.y, q.z)) >= 0.0 ? 1.0 : -1.0;
  return b + sign * h * d;
}

void main()
{
  vec3 b = gl_TessCoord.xyz;
#ifdef TREE_INSTANCED
  int instanceTexel = TREE_INSTANCE_TEXELS * treeInstanceTC;
  treeInstanceMatrix =
    transpose(mat4(texelFetch(treeInstances, instanceTexel + TREE_TEXEL(TREE_INSTANCE_ROWS)),
      texelFetch(treeInstances, instanceTexel + TREE_TEXEL(TREE_INSTANCE_ROWS) + 1),
      texelFetch(treeInstances, instanceTexel + TREE_TEXEL(TREE_INSTANCE_ROWS) + 2),
      vec4(0.0, 0.0, 0.0, 1.0)));
  treeModelView = MCVCMatrix * treeInstanceMatrix;
  vec4 instanceInfo = texelFetch(treeInstances, instanceTexel + TREE_TEXEL(TREE_INSTANCE_POSE_BASE));
  treePoseBase = int(instanceInfo[TREE_COMPONENT(TREE_INSTANCE_POSE_BASE)] + 0.5);
#else
  treeModelView = MCVCMatrix;
  treePoseBase = 0;
#endif
  int faceTexel = TREE_FACE_TEXELS * (treePrimitiveBase + gl_PrimitiveID);
  vec4 info = texelFetch(treeFaces, faceTexel + TREE_TEXEL(TREE_FACE_ENTRY_OFFSET_LOW));
  vec4 lastTexel = texelFetch(treeFaces, faceTexel + TREE_TEXEL(TREE_FACE_ENTRY_OFFSET_HIGH));
  float offsetHigh = lastTexel[TREE_COMPONENT(TREE_FACE_ENTRY_OFFSET_HIGH)];
  treeBoneOffset =
    int(info[TREE_COMPONENT(TREE_FACE_ENTRY_OFFSET_LOW)] + 0.5) + (int(offsetHigh + 0.5) << 24);
  treeBoneCount = int(info[TREE_COMPONENT(TREE_FACE_BONE_COUNT)] + 0.5);
  int corners = int(info[TREE_COMPONENT(TREE_FACE_DISPLACEMENT_CORNERS)] + 0.5);
  treeDisplacementCorners = vec3(float(corners & 1), float((corners >> 1) & 1), float((corners >> 2) & 1));
  treeDisplacementWidth = float(textureSize(treeDisplacement, 0).x);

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

  // The point and two one-sided differences for the tangents, in one pass.
  const float h = 0.02;
  float su, sv;
  vec3 bu = treeDifferenceSample(b, vec3(-1.0, 1.0, 0.0), h, su);
  vec3 bv = treeDifferenceSample(b, vec3(-1.0, 0.0, 1.0), h, sv);
  TreeSample q0 = treeStartSample(b);
  TreeSample q1 = treeStartSample(bu);
  TreeSample q2 = treeStartSample(bv);
  vec3 p, pu, pv;
  treeEvaluate(q0, q1, q2, p, pu, pv);
  vec3 du = su * (pu - p) / h;
  vec3 dv = sv * (pv - p) / h;
  vec3 n = cross(du, dv);
  float nl = length(n);
  if (nl <= 0.0)
  {
    // the base face's corners in the current pose
    vec3 q0p = treeSkinCorner(vec3(1.0, 0.0, 0.0), positionMCTC[0]);
    vec3 q1p = treeSkinCorner(vec3(0.0, 1.0, 0.0), positionMCTC[1]);
    vec3 q2p = treeSkinCorner(vec3(0.0, 0.0, 1.0), positionMCTC[2]);
    n = cross(q1p - q0p, q2p - q0p);
    nl = max(length(n), 1e-30);
  }
  n /= nl;

  vec4 position = vec4(p * treeModelScaleInverse, 1.0); // model coordinates
#ifdef TREE_INSTANCED
  // into the forest's model coordinates (uniform scale and rotation: the normal
  // turns with the linear part and is normalised by the fragment stage)
  position = treeInstanceMatrix * position;
  n = mat3(treeInstanceMatrix) * n;
#endif
  gl_Position = MCDCMatrix * position;
  //TREE::Output::Impl
}
