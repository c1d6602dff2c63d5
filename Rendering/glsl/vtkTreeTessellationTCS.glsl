//VTK::System::Dec

// vtkTreeTessellationMapper, tessellation control stage: one patch per base face.
// Chooses the face's subdivision (paper, Expression 2) and culls faces of levels
// that are too far away (tessellation level 0 drops a patch).

layout(vertices = 3) out;

in vec3 positionMCVS[];
in vec2 tcoordVS[];
in vec4 colorVS[];

out vec3 positionMCTC[];
out vec2 tcoordTC[];
out vec4 colorTC[];

// The tables' layouts (TREE_FACE_*, TREE_LEVEL_*, TREE_TEXEL, TREE_COMPONENT) are
// #defines from Core/TreeTableLayout.h, injected with the system declarations.
uniform samplerBuffer treeFaces;  // per face
uniform samplerBuffer treeLevels; // per branch level
uniform int treeNumberOfLevels;

uniform mat4 MCVCMatrix;
// Positions, areas and distances here are in model units times treeModelScale (a power
// of two that makes the tree about unit size; see the vertex stage).
uniform float treeModelScale;
uniform float treeModelScaleInverse;
uniform int treePrimitiveBase; // first face of this draw call (patches are drawn in batches)
uniform float treeMaxFaceArea;
uniform float treeMaxTessellationLevel;
uniform float treeMaxTessellationDistance;
uniform float treeTessellationStartDistance;
uniform float treeRoundingLevel;

// Model to eye of this patch: MCVCMatrix, times the instance's placement when drawn
// instanced by vtkTreeForestMapper (TREE_INSTANCED; see TREE_INSTANCE_* in the layout).
mat4 treeModelView;
#ifdef TREE_INSTANCED
flat in int treeInstanceVS[];
patch out int treeInstanceTC;
uniform samplerBuffer treeInstances;
#endif

// Level of face f. A pure function of the face's stored data and the view, so both
// faces of an edge compute the same value for each other.
float treeFaceLevel(int f)
{
  vec4 geometry = texelFetch(treeFaces, TREE_FACE_TEXELS * f + TREE_TEXEL(TREE_FACE_CENTROID));
  vec4 info = texelFetch(treeFaces, TREE_FACE_TEXELS * f + TREE_TEXEL(TREE_FACE_LEVEL));
  float distance =
    length((treeModelView * vec4(geometry.xyz * treeModelScaleInverse, 1.0)).xyz * treeModelScale);
  int level = clamp(int(info[TREE_COMPONENT(TREE_FACE_LEVEL)] + 0.5), 0, treeNumberOfLevels - 1);
  vec4 perLevel =
    texelFetch(treeLevels, TREE_LEVEL_TEXELS * level + TREE_TEXEL(TREE_LEVEL_CULL_DISTANCE));
  float cullDistance = perLevel[TREE_COMPONENT(TREE_LEVEL_CULL_DISTANCE)]; // 0: never
  if (cullDistance > 0.0 && distance > cullDistance)
  {
    return 0.0;
  }
  if (distance >= treeTessellationStartDistance)
  {
    return 1.0;
  }
  // Expression 2, weighted per branch level so that the trunk and large limbs refine first;
  // at least the rounding level without the area factor, so thin limbs are round near by.
  float area = geometry[TREE_COMPONENT(TREE_FACE_AREA)];
  float nearLevel = (1.0 - distance / treeMaxTessellationDistance) * treeMaxTessellationLevel *
    perLevel[TREE_COMPONENT(TREE_LEVEL_WEIGHT)];
  float t = max(nearLevel * (area / treeMaxFaceArea), min(nearLevel, treeRoundingLevel));
  return clamp(t, 1.0, treeMaxTessellationLevel);
}

void main()
{
  positionMCTC[gl_InvocationID] = positionMCVS[gl_InvocationID];
  tcoordTC[gl_InvocationID] = tcoordVS[gl_InvocationID];
  colorTC[gl_InvocationID] = colorVS[gl_InvocationID];
#ifdef TREE_INSTANCED
  int instanceTexel = TREE_INSTANCE_TEXELS * treeInstanceVS[0];
  treeInstanceTC = treeInstanceVS[0];
  treeModelView = MCVCMatrix *
    transpose(mat4(texelFetch(treeInstances, instanceTexel + TREE_TEXEL(TREE_INSTANCE_ROWS)),
      texelFetch(treeInstances, instanceTexel + TREE_TEXEL(TREE_INSTANCE_ROWS) + 1),
      texelFetch(treeInstances, instanceTexel + TREE_TEXEL(TREE_INSTANCE_ROWS) + 2),
      vec4(0.0, 0.0, 0.0, 1.0)));
#else
  treeModelView = MCVCMatrix;
#endif

  if (gl_InvocationID == 0)
  {
    float own = treeFaceLevel(treePrimitiveBase + gl_PrimitiveID);
    if (own <= 0.0)
    {
      gl_TessLevelOuter[0] = 0.0;
      gl_TessLevelOuter[1] = 0.0;
      gl_TessLevelOuter[2] = 0.0;
      gl_TessLevelInner[0] = 0.0;
    }
    else
    {
      // An edge takes the larger level of its two faces: both sides then split it
      // identically and the refined surface has no cracks.
      vec4 neighbours = texelFetch(treeFaces,
        TREE_FACE_TEXELS * (treePrimitiveBase + gl_PrimitiveID) + TREE_TEXEL(TREE_FACE_NEIGHBOURS));
      for (int i = 0; i < 3; ++i)
      {
        // across the edge opposite vertex i; -1 on a boundary
        float across = neighbours[TREE_COMPONENT(TREE_FACE_NEIGHBOURS) + i];
        int n = int(across + (across < 0.0 ? -0.5 : 0.5));
        gl_TessLevelOuter[i] = n >= 0 ? max(own, treeFaceLevel(n)) : own;
      }
      gl_TessLevelInner[0] = own;
    }
  }
}
