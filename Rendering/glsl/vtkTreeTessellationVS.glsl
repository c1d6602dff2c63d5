//VTK::System::Dec

// vtkTreeTessellationMapper, vertex stage: forwards the base mesh vertex in model
// coordinates. Placing and projecting vertices happens after refinement, in the
// evaluation stage, because the bones are given in model coordinates.

in vec4 vertexMC;
in vec2 tcoord;
in vec4 scalarColor;

out vec3 positionMCVS;
out vec2 tcoordVS;
out vec4 colorVS;

void main()
{
  positionMCVS = vertexMC.xyz / vertexMC.w;
  tcoordVS = tcoord;
  colorVS = scalarColor;
}
