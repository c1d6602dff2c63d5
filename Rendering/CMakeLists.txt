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

# VTK 9.4 compiles tessellation stages itself (vtkShader::TessControl, TessEvaluation); before
# it, vtkTreeTessellationProgram compiles them with direct GL calls (TreeTessellationProgram.h).
if (VTK_VERSION VERSION_GREATER_EQUAL "9.4")
  set(vtk_tessellation_stages 1)
  set(tessellation_program_sources)
  set(tessellation_program_headers)
else ()
  set(vtk_tessellation_stages 0)
  set(tessellation_program_sources vtkTreeTessellationProgram.cxx)
  set(tessellation_program_headers vtkTreeTessellationProgram.h)
endif ()

vtk_module_add_module(TreeRemodel::Rendering
  CLASSES ${classes}
  SOURCES ${tessellation_program_sources} TreeTessellationProgram.cxx TreeTablePacker.cxx TreeBufferTexture.cxx
    TreeGPUTables.cxx TreePoseUpload.cxx TreePolyDataState.cxx TreeRunCulling.cxx TreeTessellationShaders.cxx ${shader_sources}
  PRIVATE_HEADERS ${tessellation_program_headers} TreeTessellationProgram.h TreeTablePacker.h TreeBufferTexture.h
    TreeGPUTables.h TreePoseUpload.h TreePolyDataState.h TreeRunCulling.h TreeTessellationShaders.h
    ${shader_headers})

vtk_module_definitions(TreeRemodel::Rendering
  PRIVATE TREEREMODEL_VTK_TESSELLATION_STAGES=${vtk_tessellation_stages})
find_package(OpenGL REQUIRED)
vtk_module_link(TreeRemodel::Rendering PRIVATE OpenGL::GL TreeRemodelCore)
