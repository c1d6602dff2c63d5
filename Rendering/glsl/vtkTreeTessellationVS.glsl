//VTK::System::Dec

// vtkTreeTessellationMapper, vertex stage: forwards the base mesh vertex in the
// tables' coordinates (model coordinates times treeModelScale, a power of two that
// makes the tree about unit size). Placing and projecting vertices happens after
// refinement, in the evaluation stage, because the bones are given in those coordinates.

in vec4 vertexMC;
in vec2 tcoord;
in vec4 scalarColor;

out vec3 positionMCVS;
out vec2 tcoordVS;
out vec4 colorVS;

uniform float treeModelScale;

#ifdef TREE_INSTANCED
// vtkTreeForestMapper: which instance of the source tree this vertex belongs to
// (an index into the instance table; the later stages have no gl_InstanceID).
flat out int treeInstanceVS;
uniform int treeInstanceBase;
#endif

void main()
{
  positionMCVS = vertexMC.xyz / vertexMC.w * treeModelScale;
  tcoordVS = tcoord;
  colorVS = scalarColor;
#ifdef TREE_INSTANCED
  treeInstanceVS = treeInstanceBase + gl_InstanceID;
#endif
}
