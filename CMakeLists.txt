cmake_minimum_required(VERSION 3.16)
# C is enabled because Debian's VTK config looks for MPI::MPI_C.
project(TreeRemodel VERSION 0.1.0 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()

option(TREEREMODEL_PARAVIEW_PLUGIN
  "Build the ParaView 5.11 plugin (against paraview-dev) instead of the VTK 9.1 module suite" OFF)
option(TREEREMODEL_BENCHMARKS "Build the benchmark programs" ON)
option(BUILD_SHARED_LIBS "Build the VTK modules as shared libraries" ON)
include(CTest)
include(GNUInstallDirs)

set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/bin")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/lib")

# Plain C++ algorithm cores, shared by both builds; their unit tests run in the
# VTK build only.
if (TREEREMODEL_PARAVIEW_PLUGIN)
  set(TREEREMODEL_CORE_TESTS OFF)
else ()
  set(TREEREMODEL_CORE_TESTS ${BUILD_TESTING})
endif ()
add_subdirectory(Core)

set(treeremodel_module_files
  "${CMAKE_CURRENT_SOURCE_DIR}/Filters/vtk.module"
  "${CMAKE_CURRENT_SOURCE_DIR}/Rendering/vtk.module")

if (TREEREMODEL_PARAVIEW_PLUGIN)
  find_package(ParaView 5.11 REQUIRED)
  list(APPEND treeremodel_module_files
    "${CMAKE_CURRENT_SOURCE_DIR}/ParaView/Representation/vtk.module")
  paraview_plugin_scan(
    PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/ParaView/paraview.plugin"
    PROVIDES_PLUGINS treeremodel_plugins
    ENABLE_BY_DEFAULT ON)
  paraview_plugin_build(
    PLUGINS ${treeremodel_plugins}
    AUTOLOAD ${treeremodel_plugins}
    RUNTIME_DESTINATION bin
    LIBRARY_DESTINATION lib
    LIBRARY_SUBDIRECTORY "paraview-plugins")
  if (BUILD_TESTING)
    add_subdirectory(Testing/Python)
  endif ()
  return()
endif ()

find_package(MPI COMPONENTS C)
find_package(VTK 9.1 REQUIRED COMPONENTS
  CommonCore CommonDataModel CommonExecutionModel CommonSystem
  IOCore IOXML IOXMLParser IOParallelXML IOGeometry IOImage IOImport IOExport IOInfovis FiltersCore
  RenderingCore RenderingOpenGL2 RenderingFreeType RenderingUI InteractionStyle TestingRendering
  ChartsCore ViewsContext2D RenderingContextOpenGL2)

vtk_module_scan(
  MODULE_FILES ${treeremodel_module_files}
  REQUEST_MODULES TreeRemodel::Filters TreeRemodel::Rendering
  PROVIDES_MODULES treeremodel_modules
  ENABLE_TESTS OFF)
vtk_module_build(
  MODULES ${treeremodel_modules}
  INSTALL_HEADERS OFF
  CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/TreeRemodel"
  TEST_DIRECTORY_NAME NONE)

add_subdirectory(Examples)
if (TREEREMODEL_BENCHMARKS)
  add_subdirectory(Benchmarks)
endif ()
if (BUILD_TESTING)
  add_subdirectory(Testing)
endif ()
