// SPDX-License-Identifier: BSD-3-Clause
#include "vtkTreeTessellationProgram.h"

#include "vtkObjectFactory.h"
#include "vtkShader.h"
#include "vtk_glew.h"

#include <sstream>
#include <vector>

vtkStandardNewMacro(vtkTreeTessellationProgram);

namespace
{
// Source with line numbers, so that driver messages ("0:42(3): error") can be read.
std::string NumberedSource(const std::string& source)
{
  std::istringstream in(source);
  std::ostringstream out;
  std::string line;
  for (int n = 1; std::getline(in, line); ++n)
  {
    out << n << ": " << line << "\n";
  }
  return out.str();
}
}

vtkTreeTessellationProgram::vtkTreeTessellationProgram() = default;

vtkTreeTessellationProgram::~vtkTreeTessellationProgram()
{
  // GL objects need the context: ReleaseGraphicsResources is the place to free them.
  // Here only the bookkeeping is dropped if the owner forgot.
  this->TessControlHandle = 0;
  this->TessEvaluationHandle = 0;
}

bool vtkTreeTessellationProgram::CompileStage(unsigned int type,
  const std::string& source,
  unsigned int& handle,
  const char* stageName)
{
  if (handle == 0)
  {
    handle = glCreateShader(type);
  }
  if (handle == 0)
  {
    vtkErrorMacro(<< "Could not create the " << stageName << " shader.");
    return false;
  }
  const char* text = source.c_str();
  glShaderSource(handle, 1, &text, nullptr);
  glCompileShader(handle);
  GLint ok = 0;
  glGetShaderiv(handle, GL_COMPILE_STATUS, &ok);
  if (!ok)
  {
    GLint length = 0;
    glGetShaderiv(handle, GL_INFO_LOG_LENGTH, &length);
    std::vector<char> log(static_cast<std::size_t>(std::max(length, 1)), '\0');
    glGetShaderInfoLog(handle, length, nullptr, log.data());
    vtkErrorMacro(<< NumberedSource(source));
    vtkErrorMacro(<< stageName << " shader failed to compile: " << log.data());
    return false;
  }
  return true;
}

int vtkTreeTessellationProgram::CompileShader()
{
  vtkShader* stages[2] = { this->GetVertexShader(), this->GetFragmentShader() };
  for (vtkShader* stage : stages)
  {
    if (!stage->Compile())
    {
      vtkErrorMacro(<< NumberedSource(stage->GetSource()));
      vtkErrorMacro(<< stage->GetError());
      return 0;
    }
  }
  if (!this->CompileStage(GL_TESS_CONTROL_SHADER,
        this->TessControlSource,
        this->TessControlHandle,
        "tessellation control") ||
    !this->CompileStage(GL_TESS_EVALUATION_SHADER,
      this->TessEvaluationSource,
      this->TessEvaluationHandle,
      "tessellation evaluation"))
  {
    return 0;
  }
  // AttachShader creates the program object on first use.
  if (!this->AttachShader(this->GetVertexShader()) ||
    !this->AttachShader(this->GetFragmentShader()))
  {
    vtkErrorMacro(<< this->GetError());
    return 0;
  }
  const GLuint program = static_cast<GLuint>(this->Handle);
  glAttachShader(program, this->TessControlHandle);
  glAttachShader(program, this->TessEvaluationHandle);
  this->Linked = false;
  if (!this->Link())
  {
    vtkErrorMacro(<< "Links failed: " << this->GetError());
    return 0;
  }
  this->Compiled = true;
  return 1;
}

void vtkTreeTessellationProgram::DeleteStages()
{
  const GLuint program = static_cast<GLuint>(this->Handle);
  for (unsigned int* handle : { &this->TessControlHandle, &this->TessEvaluationHandle })
  {
    if (*handle != 0)
    {
      if (program != 0)
      {
        glDetachShader(program, *handle);
      }
      glDeleteShader(*handle);
      *handle = 0;
    }
  }
}

void vtkTreeTessellationProgram::ReleaseGraphicsResources(vtkWindow* win)
{
  // As for VTK's own stages, the caller makes the context current (the shader cache
  // passes no window when it only resets a program).
  this->DeleteStages();
  this->Superclass::ReleaseGraphicsResources(win);
}

void vtkTreeTessellationProgram::PrintSelf(ostream& os, vtkIndent indent)
{
  this->Superclass::PrintSelf(os, indent);
  os << indent << "TessControlSource: " << this->TessControlSource.size() << " characters\n";
  os << indent << "TessEvaluationSource: " << this->TessEvaluationSource.size() << " characters\n";
}
