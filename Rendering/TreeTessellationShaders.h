// SPDX-License-Identifier: BSD-3-Clause
// vtkTreeTessellationMapper's shader assembly, as string work only (no GL): VTK's fragment
// stage and the mapper's GLSL files (glsl/*.glsl) in, the five-stage program's sources out
// (private to the module). The mapper compiles them with vtkTreeTessellationProgram.
//
// VTK 9.1 internals relied on (re-check them on a VTK upgrade):
// - the fragment source that vtkOpenGLPolyDataMapper::BuildShaders leaves (ReplaceShaderValues
//   done, in its order, with ReplaceShaderNormal's result): it still holds //VTK::System::Dec
//   and //VTK::Output::Dec and writes gl_FragData[i], which vtkOpenGLShaderCache's string
//   overload of ReadyShaderProgram would replace; the mapper hands a built program to the
//   cache, which replaces nothing, so they are replaced here as the cache does for a core
//   profile (fragOutput<i>);
// - its inputs are declared one a line as "in TYPE NAME;" with the varying names of
//   vtkPolyDataVS (vertexVCVSOutput, normalVCVSOutput, vertexColorVSOutput,
//   tcoordVCVSOutput): the evaluation stage feeds exactly those it reads, anything else
//   fails (the mapper then draws the base mesh);
// - the template tags //VTK::Normal::Dec and //VTK::Normal::Impl of vtkPolyDataFS;
// - vtkShaderProgram::Substitute (replaces every occurrence).
#ifndef TreeRemodel_TreeTessellationShaders_h
#define TreeRemodel_TreeTessellationShaders_h

#include "TreeRemodelRenderingModule.h" // for export macro

#include <string>

namespace treeremodel
{
/// The four sources of the tessellation program (no geometry stage) and the number of
/// fragment outputs (fragOutput0 ...).
struct TessellationSources
{
  std::string Vertex, TessControl, TessEvaluation, Fragment;
  unsigned int FragmentOutputs = 0;
};

/// The GLSL version line of every stage (tessellation needs 4.00; all stages use it to link).
TREEREMODELRENDERING_EXPORT const char* TessellationGLSLVersion();

/**
 * Builds the program's sources from VTK's geometry and fragment sources for the mapper's
 * triangles (after BuildShaders) and `defines` (#define lines for every stage, e.g.
 * vtkTreeForestMapper's TREE_INSTANCED). The vertex and tessellation stages are the GLSL
 * files; the control and evaluation stages also get the table layout
 * (tables::TableLayoutGLSLDefines); the evaluation stage declares and writes the varyings the
 * fragment stage reads; a fragment stage that reads gl_PrimitiveID gets the patch id
 * (treePrimitiveBase + gl_PrimitiveID) instead. False, with `why`, where VTK asked for a
 * geometry stage or the fragment stage reads an input the evaluation stage cannot feed.
 */
TREEREMODELRENDERING_EXPORT bool AssembleTessellationSources(const std::string& vtkGeometry,
  const std::string& vtkFragment,
  const std::string& defines,
  TessellationSources& sources,
  std::string& why);

/// ReplaceShaderNormal's change to VTK's fragment source for a lit tessellated draw: the
/// normal comes from the evaluation stage (normalVCVSOutput), flipped for back faces; the
/// base mesh's normals describe the unrefined facets and are not used.
TREEREMODELRENDERING_EXPORT void ReplaceFragmentNormal(std::string& fragment);
} // namespace treeremodel

#endif
