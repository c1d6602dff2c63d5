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

// 3 texels per face: (centroid xyz, area), (level, face-bone entry offset mod 2^24, bone
// count, displacement corner bits: see TreeRefinement.h, DisplacementCorners),
// (neighbour across edge v1v2, across v2v0, across v0v1, entry offset / 2^24); a
// neighbour is -1 on a boundary.
uniform samplerBuffer treeFaces;
// 1 texel per branch level: (cull distance, 0 = never; level weight; 0; 0).
uniform samplerBuffer treeLevels;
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

// Level of face f. A pure function of the face's stored data and the view, so both
// faces of an edge compute the same value for each other.
float treeFaceLevel(int f)
{
  vec4 geometry = texelFetch(treeFaces, 3 * f);
  vec4 info = texelFetch(treeFaces, 3 * f + 1);
  float distance =
    length((MCVCMatrix * vec4(geometry.xyz * treeModelScaleInverse, 1.0)).xyz * treeModelScale);
  int level = clamp(int(info.x + 0.5), 0, treeNumberOfLevels - 1);
  vec4 perLevel = texelFetch(treeLevels, level);
  if (perLevel.x > 0.0 && distance > perLevel.x)
  {
    return 0.0;
  }
  if (distance >= treeTessellationStartDistance)
  {
    return 1.0;
  }
  // Expression 2, weighted per branch level so that the trunk and large limbs refine first.
  float t = (1.0 - distance / treeMaxTessellationDistance) * (geometry.w / treeMaxFaceArea) *
    treeMaxTessellationLevel * perLevel.y;
  return clamp(t, 1.0, treeMaxTessellationLevel);
}

void main()
{
  positionMCTC[gl_InvocationID] = positionMCVS[gl_InvocationID];
  tcoordTC[gl_InvocationID] = tcoordVS[gl_InvocationID];
  colorTC[gl_InvocationID] = colorVS[gl_InvocationID];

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
      vec4 neighbours = texelFetch(treeFaces, 3 * (treePrimitiveBase + gl_PrimitiveID) + 2);
      for (int i = 0; i < 3; ++i)
      {
        int n = int(neighbours[i] + (neighbours[i] < 0.0 ? -0.5 : 0.5));
        gl_TessLevelOuter[i] = n >= 0 ? max(own, treeFaceLevel(n)) : own;
      }
      gl_TessLevelInner[0] = own;
    }
  }
}
