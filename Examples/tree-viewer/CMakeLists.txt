# The interactive viewer: the remodelled tree animated in the wind.
find_package(nlohmann_json 3 REQUIRED)
add_executable(tree-viewer tree-viewer.cxx)
target_include_directories(tree-viewer PRIVATE
  "${PROJECT_SOURCE_DIR}/Examples/tree-remodel" # TreeRenderTiming.h, TreeWindowImage.h: the CLI's
  "${PROJECT_SOURCE_DIR}/Filters") # TreeDataValidation.h: the saved tree's input check
target_compile_definitions(tree-viewer PRIVATE
  TREEVIEWER_SAMPLE_TREE="${PROJECT_SOURCE_DIR}/Testing/Data/sample-tree.obj")
target_link_libraries(tree-viewer PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering nlohmann_json::nlohmann_json
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML VTK::IOImage VTK::RenderingCore VTK::RenderingOpenGL2
  VTK::RenderingFreeType VTK::RenderingUI VTK::InteractionStyle)
vtk_module_autoinit(TARGETS tree-viewer
  MODULES TreeRemodel::Filters TreeRemodel::Rendering VTK::IOXML VTK::RenderingOpenGL2
    VTK::RenderingFreeType VTK::RenderingUI VTK::InteractionStyle)
