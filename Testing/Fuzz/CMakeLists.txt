# libFuzzer targets: the plain C++ cores (no VTK, no GL) and, with VTK found, the .vtp
# path (fuzz_vtp, fuzz_vtp_xml: the filters compiled here again, instrumented, against
# Debian's gcc-built VTK; libstdc++ on both sides). Not part of the main build: configure
# it on its own with clang (Debian: clang + libclang-rt-14-dev):
#   cmake -S Testing/Fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz -j2
#   build-fuzz/fuzz_reader -max_len=65536 Testing/Fuzz/corpus/reader
# scripts/fuzz.sh runs them on the committed corpus for a bounded time (CI).
cmake_minimum_required(VERSION 3.16)
project(TreeRemodelFuzz CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
if (NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif ()
if (NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "libFuzzer needs clang: -DCMAKE_CXX_COMPILER=clang++")
endif ()

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(OpenMesh REQUIRED)

set(core "${CMAKE_CURRENT_SOURCE_DIR}/../../Core")
set(sanitize -fsanitize=fuzzer-no-link,address,undefined -fno-sanitize-recover=undefined
  -fno-omit-frame-pointer)

# Every core, instrumented for coverage and checked by ASan/UBSan (a static library: each
# fuzzer links only what it reaches); but the glTF skin export (tinygltf), which no fuzzer
# reads through and which is the slowest to compile.
find_package(nlohmann_json 3 REQUIRED) # the QSM generator's ground truth
file(GLOB core_sources CONFIGURE_DEPENDS "${core}/*.cxx")
list(FILTER core_sources EXCLUDE REGEX "/SkinExport\\.cxx$")
add_library(FuzzCore STATIC ${core_sources})
target_include_directories(FuzzCore PUBLIC "${core}")
target_compile_options(FuzzCore PUBLIC ${sanitize})
target_link_options(FuzzCore PUBLIC -fsanitize=address,undefined)
# TreeQSM's .mat files (Core/QSMMatFile.cxx) through Debian's libmatio.
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
find_package(ZLIB REQUIRED)
target_link_libraries(FuzzCore PUBLIC glm::glm Threads::Threads
  PRIVATE OpenMeshCore nlohmann_json::nlohmann_json PkgConfig::MATIO ZLIB::ZLIB)

foreach (target IN ITEMS fuzz_reader fuzz_chain fuzz_qsm fuzz_mat)
  add_executable(${target} ${target}.cxx)
  target_link_libraries(${target} PRIVATE FuzzCore)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach ()

# Writes the seed corpus (small generated trees in every layout); not instrumented.
add_executable(make_fuzz_seeds make_fuzz_seeds.cxx ${core}/TreeGenerator.cxx
  ${core}/QSMGenerator.cxx)
target_include_directories(make_fuzz_seeds PRIVATE "${core}")
target_link_libraries(make_fuzz_seeds PRIVATE glm::glm nlohmann_json::nlohmann_json)

# The .vtp fuzzers (FuzzTreeVtp.h): the filters and the mapper's module, instrumented.
option(TREEREMODEL_FUZZ_VTK "Build the .vtp fuzzers (needs libvtk9-dev)" ON)
if (TREEREMODEL_FUZZ_VTK)
  enable_language(C) # Debian's VTK config looks for MPI::MPI_C
  find_package(MPI COMPONENTS C)
  find_package(VTK 9.1 REQUIRED COMPONENTS CommonCore CommonDataModel CommonExecutionModel
    CommonSystem IOCore IOXML IOXMLParser RenderingCore RenderingOpenGL2)
  find_package(OpenGL REQUIRED)
  set(filters "${CMAKE_CURRENT_SOURCE_DIR}/../../Filters")
  set(rendering "${CMAKE_CURRENT_SOURCE_DIR}/../../Rendering")
  # What vtk_module_add_module would generate: static here, nothing to export.
  set(generated "${CMAKE_CURRENT_BINARY_DIR}/generated")
  foreach (module IN ITEMS Filters Rendering)
    string(TOUPPER "TREEREMODEL${module}" macro)
    file(WRITE "${generated}/TreeRemodel${module}Module.h.in"
      "#pragma once\n#define ${macro}_EXPORT\n#define ${macro}_NO_EXPORT\n")
    configure_file("${generated}/TreeRemodel${module}Module.h.in"
      "${generated}/TreeRemodel${module}Module.h" COPYONLY)
  endforeach ()
  if (NOT COMMAND vtk_encode_string)
    include(vtkEncodeString)
  endif ()
  set(shader_sources)
  foreach (stage IN ITEMS VS TCS TES)
    vtk_encode_string(INPUT "${rendering}/glsl/vtkTreeTessellation${stage}.glsl"
      HEADER_OUTPUT header SOURCE_OUTPUT source)
    list(APPEND shader_sources "${source}")
  endforeach ()
  # Every filter and rendering source (they change often; a static library links only what
  # the fuzzers reach), but the glTF writer (tinygltf, on Core/SkinExport) and the forest and
  # leaf mappers: they read no .vtp of their own and are the slowest to compile.
  file(GLOB filter_sources CONFIGURE_DEPENDS "${filters}/*.cxx")
  list(FILTER filter_sources EXCLUDE REGEX "/vtkTreeGLTFWriter\\.cxx$")
  file(GLOB rendering_sources CONFIGURE_DEPENDS "${rendering}/*.cxx")
  list(FILTER rendering_sources EXCLUDE REGEX "/vtkTree(Forest|Leaf)Mapper\\.cxx$")
  add_library(FuzzFilters STATIC ${filter_sources} ${rendering_sources} ${shader_sources})
  target_include_directories(FuzzFilters PUBLIC "${filters}" "${rendering}" "${generated}"
    "${CMAKE_CURRENT_BINARY_DIR}")
  target_link_libraries(FuzzFilters PUBLIC FuzzCore VTK::CommonCore VTK::CommonDataModel
    VTK::CommonExecutionModel VTK::CommonSystem VTK::IOCore VTK::IOXML VTK::IOXMLParser VTK::RenderingCore
    VTK::RenderingOpenGL2 VTK::glew OpenGL::GL)
  target_compile_definitions(FuzzFilters PUBLIC TREEREMODEL_FUZZ_MAPPER=1)
  foreach (target IN ITEMS fuzz_vtp fuzz_vtp_xml)
    add_executable(${target} ${target}.cxx)
    target_link_libraries(${target} PRIVATE FuzzFilters)
    target_link_options(${target} PRIVATE -fsanitize=fuzzer)
  endforeach ()
  add_executable(make_vtp_seeds make_vtp_seeds.cxx)
  target_link_libraries(make_vtp_seeds PRIVATE FuzzFilters)
endif ()
