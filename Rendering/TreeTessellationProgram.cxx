// SPDX-License-Identifier: BSD-3-Clause
#include "TreeTessellationProgram.h"

#include "vtkShader.h"
#include "vtkShaderProgram.h"

#if !TREEREMODEL_VTK_TESSELLATION_STAGES
#include "vtkTreeTessellationProgram.h"
#endif

namespace treeremodel
{
#if TREEREMODEL_VTK_TESSELLATION_STAGES

bool VTKCompilesTessellationStages()
{
  return true;
}

vtkSmartPointer<vtkShaderProgram> NewTessellationProgram(const TessellationSources& sources)
{
  auto program = vtkSmartPointer<vtkShaderProgram>::New();
  program->GetVertexShader()->SetSource(sources.Vertex);
  program->GetTessControlShader()->SetSource(sources.TessControl);
  program->GetTessEvaluationShader()->SetSource(sources.TessEvaluation);
  program->GetFragmentShader()->SetSource(sources.Fragment);
  program->SetNumberOfOutputs(sources.FragmentOutputs);
  return program;
}

bool IsTessellationProgram(vtkShaderProgram* program)
{
  return program && !program->GetTessControlShader()->GetSource().empty() &&
    !program->GetTessEvaluationShader()->GetSource().empty();
}

TessellationSources TessellationSourcesOf(vtkShaderProgram* program)
{
  TessellationSources sources;
  if (program)
  {
    sources.Vertex = program->GetVertexShader()->GetSource();
    sources.TessControl = program->GetTessControlShader()->GetSource();
    sources.TessEvaluation = program->GetTessEvaluationShader()->GetSource();
    sources.Fragment = program->GetFragmentShader()->GetSource();
  }
  return sources;
}

void ReleaseTessellationProgram(vtkShaderProgram* program, vtkWindow* window)
{
  if (program)
  {
    program->ReleaseGraphicsResources(window); // detaches and frees every stage
  }
}

#else // VTK before 9.4: the stages are compiled by vtkTreeTessellationProgram

bool VTKCompilesTessellationStages()
{
  return false;
}

vtkSmartPointer<vtkShaderProgram> NewTessellationProgram(const TessellationSources& sources)
{
  auto program = vtkSmartPointer<vtkTreeTessellationProgram>::New();
  program->GetVertexShader()->SetSource(sources.Vertex);
  program->SetTessControlSource(sources.TessControl);
  program->SetTessEvaluationSource(sources.TessEvaluation);
  program->GetFragmentShader()->SetSource(sources.Fragment);
  program->SetNumberOfOutputs(sources.FragmentOutputs);
  return program;
}

bool IsTessellationProgram(vtkShaderProgram* program)
{
  return vtkTreeTessellationProgram::SafeDownCast(program) != nullptr;
}

TessellationSources TessellationSourcesOf(vtkShaderProgram* program)
{
  TessellationSources sources;
  if (program)
  {
    sources.Vertex = program->GetVertexShader()->GetSource();
    sources.Fragment = program->GetFragmentShader()->GetSource();
  }
  if (auto* tessellation = vtkTreeTessellationProgram::SafeDownCast(program))
  {
    sources.TessControl = tessellation->GetTessControlSource();
    sources.TessEvaluation = tessellation->GetTessEvaluationSource();
  }
  return sources;
}

void ReleaseTessellationProgram(vtkShaderProgram* program, vtkWindow* window)
{
  // vtkShaderProgram::ReleaseGraphicsResources is not virtual: the subclass's own frees the
  // two stages it compiled.
  if (auto* tessellation = vtkTreeTessellationProgram::SafeDownCast(program))
  {
    tessellation->ReleaseGraphicsResources(window);
  }
  else if (program)
  {
    program->ReleaseGraphicsResources(window);
  }
}

#endif

bool HoldsTessellationSources(vtkShaderProgram* program, const TessellationSources& sources)
{
  if (!IsTessellationProgram(program))
  {
    return false;
  }
  // Stage by stage, stopping at the first that differs: vtkShader::GetSource returns a copy.
  // Called only where VTK asks for the shaders again, not per frame.
#if TREEREMODEL_VTK_TESSELLATION_STAGES
  return program->GetTessEvaluationShader()->GetSource() == sources.TessEvaluation &&
    program->GetTessControlShader()->GetSource() == sources.TessControl &&
#else
  auto* tessellation = static_cast<vtkTreeTessellationProgram*>(program);
  return tessellation->GetTessEvaluationSource() == sources.TessEvaluation &&
    tessellation->GetTessControlSource() == sources.TessControl &&
#endif
    program->GetVertexShader()->GetSource() == sources.Vertex &&
    program->GetFragmentShader()->GetSource() == sources.Fragment;
}
} // namespace treeremodel
