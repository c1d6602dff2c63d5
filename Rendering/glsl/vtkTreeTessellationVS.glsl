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

void main()
{
  positionMCVS = vertexMC.xyz / vertexMC.w * treeModelScale;
  tcoordVS = tcoord;
  colorVS = scalarColor;
}
