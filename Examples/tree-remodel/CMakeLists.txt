# The command-line program: grows with each stage of the remodel.
find_package(nlohmann_json 3 REQUIRED)
add_executable(tree-remodel tree-remodel.cxx)
# TreeDataValidation.h (the module's input check for a saved tree) is private to Filters.
target_include_directories(tree-remodel PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_link_libraries(tree-remodel PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering TreeRemodelCore nlohmann_json::nlohmann_json
  VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::IOXML VTK::IOParallelXML VTK::IOImage
  VTK::RenderingCore VTK::RenderingOpenGL2)
vtk_module_autoinit(TARGETS tree-remodel
  MODULES TreeRemodel::Filters TreeRemodel::Rendering VTK::IOXML VTK::IOImage
    VTK::RenderingOpenGL2)
