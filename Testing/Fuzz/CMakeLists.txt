# libFuzzer targets for the plain C++ cores (no VTK, no GL). Not part of the main
# build: configure it on its own with clang (Debian: clang + libclang-rt-14-dev):
#   cmake -S Testing/Fuzz -B build-fuzz -DCMAKE_CXX_COMPILER=clang++
#   cmake --build build-fuzz -j2
#   build-fuzz/fuzz_reader -max_len=65536 Testing/Fuzz/corpus/reader
# scripts/fuzz.sh runs all three on the committed corpus for a bounded time (CI).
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

# The cores, instrumented for coverage and checked by ASan/UBSan.
add_library(FuzzCore STATIC
  ${core}/ObjParser.cxx ${core}/XfrogTree.cxx ${core}/Skeleton.cxx
  ${core}/BranchWrapper.cxx ${core}/SkinWeights.cxx ${core}/BoneAnimation.cxx
  ${core}/QSMTable.cxx ${core}/QSMSkeleton.cxx)
target_include_directories(FuzzCore PUBLIC "${core}")
target_compile_options(FuzzCore PUBLIC ${sanitize})
target_link_options(FuzzCore PUBLIC -fsanitize=address,undefined)
target_link_libraries(FuzzCore PUBLIC glm::glm Threads::Threads PRIVATE OpenMeshCore)

foreach (target IN ITEMS fuzz_reader fuzz_chain fuzz_qsm)
  add_executable(${target} ${target}.cxx)
  target_link_libraries(${target} PRIVATE FuzzCore)
  target_link_options(${target} PRIVATE -fsanitize=fuzzer)
endforeach ()

# Writes the seed corpus (small generated trees in every layout); not instrumented.
find_package(nlohmann_json 3 REQUIRED) # the QSM generator's ground truth
add_executable(make_fuzz_seeds make_fuzz_seeds.cxx ${core}/TreeGenerator.cxx
  ${core}/QSMGenerator.cxx)
target_include_directories(make_fuzz_seeds PRIVATE "${core}")
target_link_libraries(make_fuzz_seeds PRIVATE glm::glm nlohmann_json::nlohmann_json)
