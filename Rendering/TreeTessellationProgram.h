// SPDX-License-Identifier: BSD-3-Clause
// The tessellation program, built the way the VTK in use allows (private to the module).
//
// VTK 9.4 added the tessellation stages to vtkShader (TessControl, TessEvaluation), and its
// vtkShaderProgram compiles and attaches them itself: there the mapper gets a plain
// vtkShaderProgram. Older VTK (Debian 12 ships 9.1) knows only vertex, geometry and fragment
// stages: there it gets vtkTreeTessellationProgram, which compiles the two tessellation stages
// in its CompileShader. Rendering/CMakeLists.txt sets TREEREMODEL_VTK_TESSELLATION_STAGES from
// VTK_VERSION; the mapper does not depend on which one it got.
//
// VTK internals relied on: vtkOpenGLShaderCache::ReadyShaderProgram(vtkShaderProgram*)
// compiles through the virtual CompileShader and replaces no template tags (9.1 and 9.4), and
// in 9.4 CompileShader attaches a tessellation stage whose source is not empty.
#ifndef TreeRemodel_TreeTessellationProgram_h
#define TreeRemodel_TreeTessellationProgram_h

#include "TreeRemodelRenderingModule.h" // for export macro
#include "TreeTessellationShaders.h"    // for TessellationSources
#include "vtkSmartPointer.h"            // for the returned program

class vtkShaderProgram;
class vtkWindow;

namespace treeremodel
{
/// True where VTK compiles the tessellation stages itself (VTK 9.4 and later).
TREEREMODELRENDERING_EXPORT bool VTKCompilesTessellationStages();

/// A new, not yet compiled program holding `sources`; the shader cache compiles it when it
/// readies it.
TREEREMODELRENDERING_EXPORT vtkSmartPointer<vtkShaderProgram> NewTessellationProgram(
  const TessellationSources& sources);

/// Whether `program` holds tessellation stages (one made by NewTessellationProgram).
TREEREMODELRENDERING_EXPORT bool IsTessellationProgram(vtkShaderProgram* program);

/// The four sources `program` holds (empty tessellation sources where it has none; the
/// fragment output count is not read back).
TREEREMODELRENDERING_EXPORT TessellationSources TessellationSourcesOf(vtkShaderProgram* program);

/// Whether `program` holds exactly these four sources (a rebuilt program is needed otherwise).
TREEREMODELRENDERING_EXPORT bool HoldsTessellationSources(vtkShaderProgram* program,
  const TessellationSources& sources);

/// Frees the program's GL objects, its tessellation stages included. The caller makes the
/// context current, as for VTK's own programs.
TREEREMODELRENDERING_EXPORT void ReleaseTessellationProgram(vtkShaderProgram* program,
  vtkWindow* window);
} // namespace treeremodel

#endif
