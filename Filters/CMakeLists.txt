set(classes
  vtkBranchWrapper
  vtkLeafAttacher
  vtkLeafFlutter
  vtkQSMReader
  vtkSkeletonExtractor
  vtkSkinDeformer
  vtkSkinWeighter
  vtkTreeForestReader
  vtkTreeGLTFWriter
  vtkTreeRefinement
  vtkTreeRemodeler
  vtkWindAnimator
  vtkXfrogReader)

vtk_module_add_module(TreeRemodel::Filters
  CLASSES ${classes}
  SOURCES SkeletonArrays.cxx TreeDataValidation.cxx TreeFaceBones.cxx TreeFilterMessages.cxx
    TreeForestOutputs.cxx TreeRefinementParameters.cxx
  PRIVATE_HEADERS SkeletonArrays.h TreeArrayNames.h TreeDataValidation.h TreeFaceBones.h
    TreeFilterMessages.h TreeForestOutputs.h TreeRefinementParameters.h)
vtk_module_link(TreeRemodel::Filters PRIVATE TreeRemodelCore)
# vtkTreeGLTFWriter: tinygltf (header-only, Debian's libtinygltf-dev) on nlohmann-json.
find_package(nlohmann_json 3 REQUIRED)
vtk_module_link(TreeRemodel::Filters PRIVATE nlohmann_json::nlohmann_json)
# vtkTreeRefinement.h and vtkTreeTessellationMapper.h hold a
# treeremodel::refine::Parameters (Core/RefinementParameters.h: no VTK, no GLM), so
# their users need that folder; the Core library itself stays private.
vtk_module_include(TreeRemodel::Filters
  INTERFACE "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/../Core>")
