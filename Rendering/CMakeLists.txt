set(classes
  vtkTreeForestMapper
  vtkTreeLeafMapper
  vtkTreeTessellationMapper)

# The GLSL sources are developed as plain files and compiled in as C strings.
if (NOT COMMAND vtk_encode_string)
  include(vtkEncodeString)
endif ()
set(shader_files
  glsl/vtkTreeTessellationVS.glsl
  glsl/vtkTreeTessellationTCS.glsl
  glsl/vtkTreeTessellationTES.glsl)
set(shader_sources)
set(shader_headers)
foreach (file IN LISTS shader_files)
  vtk_encode_string(
    INPUT         "${file}"
    HEADER_OUTPUT header
    SOURCE_OUTPUT source)
  list(APPEND shader_sources "${source}")
  list(APPEND shader_headers "${header}")
endforeach ()

vtk_module_add_module(TreeRemodel::Rendering
  CLASSES ${classes}
  SOURCES vtkTreeTessellationProgram.cxx TreeTablePacker.cxx TreeBufferTexture.cxx
    TreePolyDataState.cxx TreeRunCulling.cxx TreeTessellationShaders.cxx ${shader_sources}
  PRIVATE_HEADERS vtkTreeTessellationProgram.h TreeTablePacker.h TreeBufferTexture.h
    TreePolyDataState.h TreeRunCulling.h TreeTessellationShaders.h
    ${shader_headers})

# The tessellation stages are compiled with direct GL calls (VTK 9.1's vtkShader
# knows no such stage).
find_package(OpenGL REQUIRED)
vtk_module_link(TreeRemodel::Rendering PRIVATE OpenGL::GL TreeRemodelCore)
