# The command-line program: grows with each stage of the remodel.
find_package(nlohmann_json 3 REQUIRED)
add_executable(tree-remodel tree-remodel.cxx)
target_link_libraries(tree-remodel PRIVATE
  TreeRemodel::Filters TreeRemodelCore nlohmann_json::nlohmann_json
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
vtk_module_autoinit(TARGETS tree-remodel MODULES TreeRemodel::Filters VTK::IOXML)
