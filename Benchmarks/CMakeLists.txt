# Benchmarks beside their baselines (see docs/benchmarks.md for figures).
add_executable(treeremodel-bench treeremodel-bench.cxx surface-bench.cxx SurfaceQuality.cxx)
target_include_directories(treeremodel-bench PRIVATE
  "${PROJECT_SOURCE_DIR}/Examples/tree-remodel") # TreeRenderTiming.h, TreeWindowImage.h: the CLI's
target_compile_definitions(treeremodel-bench PRIVATE
  TREEREMODEL_SAMPLE_TREE="${PROJECT_SOURCE_DIR}/Testing/Data/sample-tree.obj")
target_link_libraries(treeremodel-bench PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering TreeRemodelCore VTK::CommonCore
  VTK::CommonDataModel VTK::IOGeometry VTK::IOImage VTK::RenderingCore VTK::RenderingOpenGL2
  VTK::ChartsCore VTK::ViewsContext2D VTK::RenderingContextOpenGL2 VTK::IOInfovis)
vtk_module_autoinit(TARGETS treeremodel-bench
  MODULES TreeRemodel::Filters TreeRemodel::Rendering VTK::IOGeometry VTK::IOImage
    VTK::RenderingOpenGL2 VTK::RenderingContextOpenGL2)
# Forests (issue 18): vtkTreeForestMapper against one vtkTreeTessellationMapper per tree.
add_executable(treeremodel-forest-bench forest-bench.cxx)
target_include_directories(treeremodel-forest-bench PRIVATE
  "${PROJECT_SOURCE_DIR}/Examples/tree-remodel" # TreeRenderTiming.h
  "${PROJECT_SOURCE_DIR}/Testing/Rendering")    # TreeForestTestHelpers.h
target_compile_definitions(treeremodel-forest-bench PRIVATE
  TREEREMODEL_SAMPLE_TREE="${PROJECT_SOURCE_DIR}/Testing/Data/sample-tree.obj")
target_link_libraries(treeremodel-forest-bench PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering TreeRemodelCore VTK::CommonCore
  VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS treeremodel-forest-bench
  MODULES TreeRemodel::Filters TreeRemodel::Rendering VTK::RenderingOpenGL2)
# The forest's leaves: drawn by vtkTreeForestMapper against one vtkTreeLeafMapper per tree.
add_executable(treeremodel-forest-leaves-bench forest-leaves-bench.cxx)
target_include_directories(treeremodel-forest-leaves-bench PRIVATE
  "${PROJECT_SOURCE_DIR}/Examples/tree-remodel" # TreeRenderTiming.h
  "${PROJECT_SOURCE_DIR}/Testing/Rendering")    # TreeForestTestHelpers.h
target_compile_definitions(treeremodel-forest-leaves-bench PRIVATE
  TREEREMODEL_SAMPLE_TREE="${PROJECT_SOURCE_DIR}/Testing/Data/sample-tree.obj")
target_link_libraries(treeremodel-forest-leaves-bench PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering TreeRemodelCore VTK::CommonCore
  VTK::CommonDataModel VTK::RenderingCore VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS treeremodel-forest-leaves-bench
  MODULES TreeRemodel::Filters TreeRemodel::Rendering VTK::RenderingOpenGL2)
# glTF export (issue 17): vtkTreeGLTFWriter beside VTK's vtkGLTFExporter on the same mesh.
add_executable(treeremodel-gltf-bench gltf-bench.cxx)
target_link_libraries(treeremodel-gltf-bench PRIVATE
  TreeRemodel::Filters VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOExport
  VTK::RenderingCore VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS treeremodel-gltf-bench
  MODULES TreeRemodel::Filters VTK::IOXML VTK::IOExport VTK::RenderingOpenGL2)
# Forests (issue 18): vtkTreeRemodeler on a forest, trees/s with 1 and 2 threads, memory per tree.
add_executable(treeremodel-forest-remodel-bench forest-remodel-bench.cxx)
target_link_libraries(treeremodel-forest-remodel-bench PRIVATE
  TreeRemodel::Filters TreeRemodelCore VTK::CommonCore VTK::CommonDataModel)
vtk_module_autoinit(TARGETS treeremodel-forest-remodel-bench MODULES TreeRemodel::Filters)
# Forests (issue 18): the reader's split of a file of several trees, against one block a file.
add_executable(treeremodel-forest-split-bench forest-split-bench.cxx)
target_link_libraries(treeremodel-forest-split-bench PRIVATE
  TreeRemodel::Filters TreeRemodelCore VTK::CommonCore VTK::CommonDataModel)
vtk_module_autoinit(TARGETS treeremodel-forest-split-bench MODULES TreeRemodel::Filters)
# One forest reader serving several pieces in turn, and the leafless stand's leaf blocks
# (issue 18): docs/benchmarks.md, "a reader serving several pieces".
add_executable(treeremodel-forest-pieces-bench forest-pieces-bench.cxx)
target_link_libraries(treeremodel-forest-pieces-bench PRIVATE
  TreeRemodel::Filters TreeRemodelCore VTK::CommonCore VTK::CommonDataModel)
vtk_module_autoinit(TARGETS treeremodel-forest-pieces-bench MODULES TreeRemodel::Filters)
# The reader, or the wrapper and weights, in a loop (issue 15's before/after): the Filters
# library only, so that LD_LIBRARY_PATH picks the build measured.
add_executable(treeremodel-stage-loop stage-loop.cxx)
target_link_libraries(treeremodel-stage-loop PRIVATE
  TreeRemodel::Filters VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel
  VTK::IOXML)
vtk_module_autoinit(TARGETS treeremodel-stage-loop MODULES TreeRemodel::Filters)
# Group-less files (issue 12): the hierarchy against the generator's truth, with and without
# the reader's parents.
add_executable(treeremodel-hierarchy-bench hierarchy-bench.cxx)
target_link_libraries(treeremodel-hierarchy-bench PRIVATE TreeRemodelCore)
