# Plain C++ algorithm cores (no VTK), unit-tested on their own and wrapped by
# the VTK modules in Filters/ and Rendering/.
if (CMAKE_SOURCE_DIR STREQUAL CMAKE_CURRENT_SOURCE_DIR)
  # Standalone build of the cores and their tests (quick iteration).
  cmake_minimum_required(VERSION 3.16)
  project(TreeRemodelCore CXX)
  set(CMAKE_CXX_STANDARD 17)
  set(CMAKE_CXX_STANDARD_REQUIRED ON)
  set(CMAKE_POSITION_INDEPENDENT_CODE ON)
  enable_testing()
  set(TREEREMODEL_CORE_TESTS ON)
endif ()

find_package(Threads REQUIRED)
find_package(glm REQUIRED)
find_package(OpenMesh REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(TreeRemodelCore STATIC
  ObjParser.cxx
  XfrogTree.cxx
  TreeGenerator.cxx
  Skeleton.cxx
  BranchWrapper.cxx
  SkinWeights.cxx
  TreeRefinement.cxx
  QSMGenerator.cxx
  BoneAnimation.cxx
  QSMTable.cxx
  QSMMatFile.cxx
  QSMSkeleton.cxx
  SkinExport.cxx
  LeafAttachment.cxx
  ThreadCount.cxx)
target_include_directories(TreeRemodelCore PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(TreeRemodelCore PUBLIC glm::glm Threads::Threads)
# OpenMesh stays an implementation detail of the mesh builder (no OpenMesh in headers).
target_link_libraries(TreeRemodelCore PRIVATE OpenMeshCore)
# The QSM generator's ground truth is JSON (header-only).
target_link_libraries(TreeRemodelCore PRIVATE nlohmann_json::nlohmann_json)
# TreeQSM's .mat files (QSMMatFile.cxx): Debian's libmatio (MAT 5, 7 and, through HDF5, 7.3).
find_package(PkgConfig REQUIRED)
pkg_check_modules(MATIO REQUIRED IMPORTED_TARGET GLOBAL matio)
find_package(ZLIB REQUIRED) # the .mat structure check inflates compressed variables
target_link_libraries(TreeRemodelCore PRIVATE PkgConfig::MATIO ZLIB::ZLIB)
set_target_properties(TreeRemodelCore PROPERTIES POSITION_INDEPENDENT_CODE ON)

if (TREEREMODEL_CORE_TESTS)
  find_package(GTest REQUIRED)
  include(GoogleTest)
  add_executable(TreeRemodelCoreTests
    Testing/TestObjParser.cxx
    Testing/TestXfrogTree.cxx
    Testing/TestTreeGenerator.cxx
    Testing/TestQSMGenerator.cxx
    Testing/TestQSMTable.cxx
    Testing/TestQSMMatFile.cxx
    Testing/TestQSMSkeleton.cxx
    Testing/TestSkeleton.cxx
    Testing/TestBranchWrapper.cxx
    Testing/TestSkinWeights.cxx
    Testing/TestTreeRefinement.cxx
    Testing/TestBoneAnimation.cxx
    Testing/TestSkinExport.cxx
    Testing/TestFuzzRegressions.cxx
    Testing/TestDegenerateChain.cxx
    Testing/TestLeafAttachment.cxx
    Testing/TestThreadCount.cxx
    Testing/TestParallelFor.cxx)
  target_link_libraries(TreeRemodelCoreTests PRIVATE TreeRemodelCore GTest::gtest_main
    nlohmann_json::nlohmann_json PkgConfig::MATIO)
  # The fuzzers' bodies (Testing/Fuzz/FuzzTargets.h) replay the fuzz corpus and regressions.
  get_filename_component(treeremodel_source "${CMAKE_CURRENT_SOURCE_DIR}/.." ABSOLUTE)
  target_include_directories(TreeRemodelCoreTests PRIVATE "${treeremodel_source}/Testing/Fuzz")
  target_compile_definitions(TreeRemodelCoreTests PRIVATE
    TREEREMODEL_SOURCE_DIR="${treeremodel_source}")
  if (CMAKE_CXX_FLAGS MATCHES "-fsanitize")
    # The million-branch test scales itself down there (see TestDegenerateChain.cxx).
    target_compile_definitions(TreeRemodelCoreTests PRIVATE TREEREMODEL_SANITIZED=1)
  endif ()
  gtest_discover_tests(TreeRemodelCoreTests DISCOVERY_TIMEOUT 60
    TEST_FILTER "-DegenerateChain.MillionBranchLevel")
  # Long: its own label and timeout (ctest -LE long skips it).
  gtest_discover_tests(TreeRemodelCoreTests DISCOVERY_TIMEOUT 60
    TEST_FILTER "DegenerateChain.MillionBranchLevel"
    PROPERTIES LABELS long TIMEOUT 900)
endif ()
