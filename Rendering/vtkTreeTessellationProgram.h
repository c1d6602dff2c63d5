// SPDX-License-Identifier: BSD-3-Clause
/**
 * @class   vtkTreeTessellationProgram
 * @brief   A vtkShaderProgram with tessellation control and evaluation stages.
 *
 * VTK 9.1's vtkShader knows only vertex, geometry and fragment shaders. This
 * program keeps the two tessellation sources itself and compiles and attaches
 * them in CompileShader(), the virtual step that vtkOpenGLShaderCache calls when
 * it readies a program (ReadyShaderProgram(vtkShaderProgram*)). Binding, uniform
 * and attribute handling stay VTK's, so the mapper's usual Set*ShaderParameters
 * work unchanged.
 *
 * Internal to TreeRemodel::Rendering, used by vtkTreeTessellationMapper.
 */
#ifndef vtkTreeTessellationProgram_h
#define vtkTreeTessellationProgram_h

#include "vtkShaderProgram.h"

#include <string>

class vtkTreeTessellationProgram : public vtkShaderProgram
{
public:
  static vtkTreeTessellationProgram* New();
  vtkTypeMacro(vtkTreeTessellationProgram, vtkShaderProgram);
  void PrintSelf(ostream& os, vtkIndent indent) override;

  ///@{
  /// Tessellation control and evaluation sources (complete GLSL, #version included).
  void SetTessControlSource(const std::string& source) { this->TessControlSource = source; }
  const std::string& GetTessControlSource() const { return this->TessControlSource; }
  void SetTessEvaluationSource(const std::string& source) { this->TessEvaluationSource = source; }
  const std::string& GetTessEvaluationSource() const { return this->TessEvaluationSource; }
  ///@}

  /// Frees the GL program and all its shader objects. vtkShaderProgram's version is
  /// not virtual: the owner (the mapper) calls this one on its own pointer.
  void ReleaseGraphicsResources(vtkWindow* win);

protected:
  vtkTreeTessellationProgram();
  ~vtkTreeTessellationProgram() override;

  /// Compiles all stages, attaches them and links; 0 (with errors reported) on failure.
  int CompileShader() override;

private:
  vtkTreeTessellationProgram(const vtkTreeTessellationProgram&) = delete;
  void operator=(const vtkTreeTessellationProgram&) = delete;

  bool CompileStage(unsigned int type,
    const std::string& source,
    unsigned int& handle,
    const char* stageName);
  void DeleteStages();

  std::string TessControlSource;
  std::string TessEvaluationSource;
  unsigned int TessControlHandle = 0;
  unsigned int TessEvaluationHandle = 0;
};

#endif
