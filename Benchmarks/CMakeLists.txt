# Benchmarks beside their baselines (see docs/benchmarks.md for figures).
add_executable(treeremodel-bench treeremodel-bench.cxx)
target_link_libraries(treeremodel-bench PRIVATE
  TreeRemodel::Filters TreeRemodelCore VTK::CommonCore VTK::CommonDataModel VTK::IOGeometry)
vtk_module_autoinit(TARGETS treeremodel-bench MODULES TreeRemodel::Filters VTK::IOGeometry)
