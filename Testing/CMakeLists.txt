# Tests of the VTK modules and the command-line program. The plain C++ cores
# register their own GoogleTest suite in Core/.
find_package(GTest REQUIRED)
include(GoogleTest)

set(TREEREMODEL_TEST_DATA "${CMAKE_CURRENT_SOURCE_DIR}/Data")
set(TREEREMODEL_TEST_TEMP "${CMAKE_BINARY_DIR}/Testing/Temporary")
file(MAKE_DIRECTORY "${TREEREMODEL_TEST_TEMP}")

add_executable(TreeRemodelFiltersTests
  Cxx/TestAnimationFilters.cxx
  Cxx/TestBranchWrapperFilter.cxx
  Cxx/TestSkeletonExtractor.cxx
  Cxx/TestTreeRemodeler.cxx
  Cxx/TestXfrogReader.cxx)
target_link_libraries(TreeRemodelFiltersTests PRIVATE
  TreeRemodel::Filters TreeRemodelCore GTest::gtest_main
  VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::IOXML VTK::IOGeometry)
target_compile_definitions(TreeRemodelFiltersTests PRIVATE
  TREEREMODEL_TEST_DATA="${TREEREMODEL_TEST_DATA}"
  TREEREMODEL_TEST_TEMP="${TREEREMODEL_TEST_TEMP}")
vtk_module_autoinit(TARGETS TreeRemodelFiltersTests
  MODULES TreeRemodel::Filters VTK::IOXML VTK::IOGeometry)
gtest_discover_tests(TreeRemodelFiltersTests DISCOVERY_TIMEOUT 60)

# The cores must stay free of VTK (TTK's rule): they are reused and fuzzed alone.
add_test(NAME CoreHasNoVTKInclude
  COMMAND sh -c "! grep -rnE '#include [<\"]vtk' '${PROJECT_SOURCE_DIR}/Core'")

# Command-line program.
set(sample "${TREEREMODEL_TEST_DATA}/sample-tree.obj")
add_test(NAME CLI.InfoJson COMMAND tree-remodel info "${sample}" --json)
set_tests_properties(CLI.InfoJson PROPERTIES
  PASS_REGULAR_EXPRESSION "\"branches\": [1-9][0-9]*")
add_test(NAME CLI.InfoText COMMAND tree-remodel info "${sample}")
set_tests_properties(CLI.InfoText PROPERTIES
  PASS_REGULAR_EXPRESSION "levels \\(inferred, root first\\)")
add_test(NAME CLI.MissingFileFails COMMAND tree-remodel info "${TREEREMODEL_TEST_TEMP}/no-such.obj")
set_tests_properties(CLI.MissingFileFails PROPERTIES WILL_FAIL ON)
add_test(NAME CLI.MissingFileNamesFile COMMAND tree-remodel info "${TREEREMODEL_TEST_TEMP}/no-such.obj")
set_tests_properties(CLI.MissingFileNamesFile PROPERTIES
  PASS_REGULAR_EXPRESSION "error: .*no-such.obj")
add_test(NAME CLI.UnknownCommandFails COMMAND tree-remodel frobnicate)
set_tests_properties(CLI.UnknownCommandFails PROPERTIES WILL_FAIL ON)
add_test(NAME CLI.GenerateThenInfo COMMAND sh -c
  "'$<TARGET_FILE:tree-remodel>' generate '${TREEREMODEL_TEST_TEMP}/cli-gen.obj' --branches 200 --levels 3 --leaves --truth '${TREEREMODEL_TEST_TEMP}/cli-gen.json' && '$<TARGET_FILE:tree-remodel>' info '${TREEREMODEL_TEST_TEMP}/cli-gen.obj' --json > '${TREEREMODEL_TEST_TEMP}/cli-gen-info.json' && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/compare_info_truth.py' '${TREEREMODEL_TEST_TEMP}/cli-gen-info.json' '${TREEREMODEL_TEST_TEMP}/cli-gen.json'")
add_test(NAME CLI.RemodelSkeleton COMMAND sh -c
  "rm -f '${TREEREMODEL_TEST_TEMP}/cli-skel.vtp' && '$<TARGET_FILE:tree-remodel>' remodel '${sample}' --skeleton '${TREEREMODEL_TEST_TEMP}/cli-skel.vtp' && test -s '${TREEREMODEL_TEST_TEMP}/cli-skel.vtp' && grep -q BranchParent '${TREEREMODEL_TEST_TEMP}/cli-skel.vtp'")
add_test(NAME CLI.RemodelMesh COMMAND sh -c
  "rm -f '${TREEREMODEL_TEST_TEMP}/cli-mesh.vtp' && '$<TARGET_FILE:tree-remodel>' remodel '${sample}' --mesh '${TREEREMODEL_TEST_TEMP}/cli-mesh.vtp' && grep -q FaceBoneWeights '${TREEREMODEL_TEST_TEMP}/cli-mesh.vtp' && grep -q BoneBranchRootWidth '${TREEREMODEL_TEST_TEMP}/cli-mesh.vtp'")
add_test(NAME CLI.RemodelBadInputWritesNothing COMMAND sh -c
  "printf 'v 1 2\\nf 1 2 3\\n' > '${TREEREMODEL_TEST_TEMP}/bad.obj'; rm -f '${TREEREMODEL_TEST_TEMP}/bad-skel.vtp'; if '$<TARGET_FILE:tree-remodel>' remodel '${TREEREMODEL_TEST_TEMP}/bad.obj' --skeleton '${TREEREMODEL_TEST_TEMP}/bad-skel.vtp'; then exit 1; fi; test ! -e '${TREEREMODEL_TEST_TEMP}/bad-skel.vtp' && test ! -e '${TREEREMODEL_TEST_TEMP}/bad-skel.vtp.tmp'")

# Degenerate input (issue #7): a failed remodel exits non-zero, names the file on stderr and
# leaves neither the output nor its temporary behind; a one-branch tree works.
set(fuzz_regressions "${TREEREMODEL_TEST_DATA}/fuzz-regressions")
foreach (bad IN ITEMS nan-coordinate all-points-coincident float-overflow)
  set(out "${TREEREMODEL_TEST_TEMP}/cli-degenerate-${bad}")
  add_test(NAME CLI.RemodelDegenerate.${bad} COMMAND sh -c
    "rm -f '${out}.vtp' '${out}.vtp.tmp' '${out}-skel.vtp' '${out}-skel.vtp.tmp'; if '$<TARGET_FILE:tree-remodel>' remodel '${fuzz_regressions}/${bad}.obj' --skeleton '${out}-skel.vtp' --mesh '${out}.vtp' 2> '${out}.err'; then exit 1; fi; grep -q 'error: .*${bad}.obj' '${out}.err' && for f in '${out}.vtp' '${out}.vtp.tmp' '${out}-skel.vtp' '${out}-skel.vtp.tmp'; do test ! -e \"\$f\" || exit 1; done")
endforeach ()
# Past the reader: a trunk of one point and no width fails in the wrapper, naming the branch.
set(point "${TREEREMODEL_TEST_TEMP}/cli-one-point")
add_test(NAME CLI.RemodelDegenerate.one-point COMMAND sh -c
  "printf 'g Trunk1\\nv 1 1 1\\nv 1 1 1\\nv 1 1 1\\nv 1 1 1\\nf 1 2 3 4\\n' > '${point}.obj' && rm -f '${point}.vtp' '${point}.vtp.tmp'; if '$<TARGET_FILE:tree-remodel>' remodel '${point}.obj' --mesh '${point}.vtp' 2> '${point}.err'; then exit 1; fi; grep -q \"error: .*'Trunk1'.*no surface\" '${point}.err' && test ! -e '${point}.vtp' && test ! -e '${point}.vtp.tmp'")
set(one "${TREEREMODEL_TEST_TEMP}/cli-one-branch")
add_test(NAME CLI.RemodelOneBranchTree COMMAND sh -c
  "printf 'g Trunk1\\nv 0 0 0\\nv 1 0 0\\nv 1 0 1\\nv 0 0 1\\nf 1 2 3 4\\nv 0 3 0\\nv 0.5 3 0\\nv 0.5 3 0.5\\nv 0 3 0.5\\nf 5 6 7 8\\n' > '${one}.obj' && rm -f '${one}.vtp' && '$<TARGET_FILE:tree-remodel>' remodel '${one}.obj' --mesh '${one}.vtp' && grep -q FaceBoneWeights '${one}.vtp' && test ! -e '${one}.vtp.tmp'")
set(single "${TREEREMODEL_TEST_TEMP}/cli-one-square")
add_test(NAME CLI.RemodelOneSquareTree COMMAND sh -c
  "printf 'g Trunk1\\nv 0 0 0\\nv 1 0 0\\nv 1 0 1\\nv 0 0 1\\nf 1 2 3 4\\n' > '${single}.obj' && rm -f '${single}.vtp' && '$<TARGET_FILE:tree-remodel>' remodel '${single}.obj' --mesh '${single}.vtp' && grep -q FaceBoneWeights '${single}.vtp'")

# render draws offscreen: these need the suite's X server (scripts/run-headless.sh).
set(render_small "--size 120x150 --frames 2")
set(check_render "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_render_json.py")
add_test(NAME CLI.RenderJson COMMAND sh -c
  "'$<TARGET_FILE:tree-remodel>' render '${sample}' ${render_small} --json > '${TREEREMODEL_TEST_TEMP}/cli-render.json' && python3 '${check_render}' '${TREEREMODEL_TEST_TEMP}/cli-render.json' tessellated")
add_test(NAME CLI.RenderStaticCountsFileTriangles COMMAND sh -c
  "'$<TARGET_FILE:tree-remodel>' render '${sample}' --static ${render_small} --json > '${TREEREMODEL_TEST_TEMP}/cli-render-static.json' && python3 '${check_render}' '${TREEREMODEL_TEST_TEMP}/cli-render-static.json' static '${sample}'")
add_test(NAME CLI.RenderVtpImage COMMAND sh -c
  "rm -f '${TREEREMODEL_TEST_TEMP}/cli-render.png' && '$<TARGET_FILE:tree-remodel>' remodel '${sample}' --mesh '${TREEREMODEL_TEST_TEMP}/cli-render-mesh.vtp' && '$<TARGET_FILE:tree-remodel>' render '${TREEREMODEL_TEST_TEMP}/cli-render-mesh.vtp' ${render_small} --distance 10 --image '${TREEREMODEL_TEST_TEMP}/cli-render.png' --json > '${TREEREMODEL_TEST_TEMP}/cli-render-vtp.json' && python3 '${check_render}' '${TREEREMODEL_TEST_TEMP}/cli-render-vtp.json' tessellated && test -s '${TREEREMODEL_TEST_TEMP}/cli-render.png' && test ! -e '${TREEREMODEL_TEST_TEMP}/cli-render.png.tmp'")
add_test(NAME CLI.RenderBadFileFails COMMAND sh -c
  "printf 'v 1 2\\nf 1 2 3\\n' > '${TREEREMODEL_TEST_TEMP}/bad-render.obj'; rm -f '${TREEREMODEL_TEST_TEMP}/bad-render.png'; if '$<TARGET_FILE:tree-remodel>' render '${TREEREMODEL_TEST_TEMP}/bad-render.obj' --image '${TREEREMODEL_TEST_TEMP}/bad-render.png' 2> '${TREEREMODEL_TEST_TEMP}/bad-render.err'; then exit 1; fi; grep -q 'error: .*bad-render.obj' '${TREEREMODEL_TEST_TEMP}/bad-render.err' && test ! -e '${TREEREMODEL_TEST_TEMP}/bad-render.png'")
add_test(NAME CLI.RenderBadOptionFails COMMAND tree-remodel render "${sample}" --size 12by3)
set_tests_properties(CLI.RenderBadOptionFails PROPERTIES WILL_FAIL ON)

# Animation (issue 6): the wind animator between the weighter and the mapper.
set(check_frames "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_frames.py")
set(cli "$<TARGET_FILE:tree-remodel>")
set(tmp "${TREEREMODEL_TEST_TEMP}")
# The mapper skinned the draw, at the time the pipeline was asked for.
add_test(NAME CLI.RenderTimeWindJson COMMAND sh -c
  "'${cli}' render '${sample}' ${render_small} --time 1.25 --wind 2 --json > '${tmp}/cli-render-time.json' && python3 '${check_render}' '${tmp}/cli-render-time.json' posed 1.25 2")
add_test(NAME CLI.RenderStaticTimeJson COMMAND sh -c
  "'${cli}' render '${sample}' --static ${render_small} --time 1.25 --json > '${tmp}/cli-render-static-time.json' && python3 '${check_render}' '${tmp}/cli-render-static-time.json' static-posed 1.25 1")
# Wind 0 is the rest pose: with wind the picture must change, on the GPU and on the CPU path.
foreach (mode IN ITEMS tessellated static)
  set(flag "")
  if (mode STREQUAL "static")
    set(flag "--static")
  endif ()
  add_test(NAME CLI.RenderWindMovesTree.${mode} COMMAND sh -c
    "'${cli}' render '${sample}' ${flag} ${render_small} --time 2 --wind 0 --image '${tmp}/cli-wind0-${mode}.png' && '${cli}' render '${sample}' ${flag} ${render_small} --time 2 --wind 3 --image '${tmp}/cli-wind3-${mode}.png' && python3 '${check_frames}' differ '${tmp}/cli-wind0-${mode}.png' '${tmp}/cli-wind3-${mode}.png'")
endforeach ()
add_test(NAME CLI.RenderBadWindFails COMMAND tree-remodel render "${sample}" --time 1 --wind -1)
set_tests_properties(CLI.RenderBadWindFails PROPERTIES WILL_FAIL ON)
# N frames into a folder animate creates (two levels deep), progress on stderr.
add_test(NAME CLI.AnimateWritesFrames COMMAND sh -c
  "rm -rf '${tmp}/cli-anim' && '${cli}' animate '${sample}' --frames 5 --fps 12 --wind 2 --size 120x150 --out '${tmp}/cli-anim/frames' 2> '${tmp}/cli-anim.err' && grep -q 'frame 5/5' '${tmp}/cli-anim.err' && python3 '${check_frames}' frames '${tmp}/cli-anim/frames' 5")
add_test(NAME CLI.AnimateBadFileWritesNothing COMMAND sh -c
  "printf 'v 1 2\\nf 1 2 3\\n' > '${tmp}/bad-anim.obj'; rm -rf '${tmp}/bad-anim'; if '${cli}' animate '${tmp}/bad-anim.obj' --frames 3 --out '${tmp}/bad-anim' 2> '${tmp}/bad-anim.err'; then exit 1; fi; grep -q 'error: .*bad-anim.obj' '${tmp}/bad-anim.err' && test ! -e '${tmp}/bad-anim'")
add_test(NAME CLI.AnimateNeedsOut COMMAND tree-remodel animate "${sample}" --frames 3)
set_tests_properties(CLI.AnimateNeedsOut PROPERTIES WILL_FAIL ON)

# The interactive viewer, headless: N timer steps through the X interactor (Xvfb), keys
# pressed through the interactor's key events, then the same without a window.
set(check_viewer "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_viewer.py")
add_test(NAME Viewer.TimerAndKeys COMMAND sh -c
  "'$<TARGET_FILE:tree-viewer>' --frames 12 --size 200x250 --keys Up,Up,plus,minus,minus,t,t,t --json > '${tmp}/viewer-keys.json' && python3 '${check_viewer}' '${tmp}/viewer-keys.json' 12 1.5 15 off")
add_test(NAME Viewer.Offscreen COMMAND sh -c
  "'$<TARGET_FILE:tree-viewer>' '${sample}' --offscreen --frames 10 --size 200x250 --keys s,plus,plus --json > '${tmp}/viewer-offscreen.json' && python3 '${check_viewer}' '${tmp}/viewer-offscreen.json' 10 0.75 18 on")
set_tests_properties(Viewer.TimerAndKeys Viewer.Offscreen PROPERTIES TIMEOUT 120)
add_test(NAME Viewer.BadFileFails COMMAND tree-viewer "${tmp}/no-such.obj" --offscreen --frames 2)
set_tests_properties(Viewer.BadFileFails PROPERTIES WILL_FAIL ON)

# Rendering regression tests: vtkRegressionTestImage against Testing/Data/Baseline.
# They need an OpenGL context: the suite runs under scripts/run-headless.sh.
set(rendering_tests
  TestBaseMeshRendering.cxx
  TestTreeAnimationMatchesCPU.cxx
  TestTreeAnimationPosed.cxx
  TestTreeAnimationRestPose.cxx
  TestTreeAnimationUploads.cxx
  TestTreeTessellationFallback.cxx
  TestTreeTessellationFar.cxx
  TestTreeTessellationJunction.cxx
  TestTreeTessellationMiddle.cxx
  TestTreeTessellationNear.cxx
  TestTreeTessellationPrimitives.cxx
  TestTreeRefinementMatchesGPU.cxx)
create_test_sourcelist(rendering_sources TreeRemodelRenderingTests.cxx ${rendering_tests})
list(TRANSFORM rendering_tests PREPEND "Rendering/")
add_executable(TreeRemodelRenderingTests TreeRemodelRenderingTests.cxx ${rendering_tests})
target_include_directories(TreeRemodelRenderingTests PRIVATE
  "${PROJECT_SOURCE_DIR}/Examples/tree-remodel") # TreeRenderTiming.h, shared with the CLI
target_link_libraries(TreeRemodelRenderingTests PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering VTK::CommonCore VTK::RenderingCore
  VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::TestingRendering)
vtk_module_autoinit(TARGETS TreeRemodelRenderingTests
  MODULES TreeRemodel::Filters TreeRemodel::Rendering VTK::RenderingOpenGL2
    VTK::InteractionStyle)
foreach (test IN ITEMS TestBaseMeshRendering TestTreeTessellationFar TestTreeTessellationMiddle
    TestTreeTessellationNear TestTreeTessellationJunction TestTreeAnimationPosed)
  add_test(NAME Rendering.${test}
    COMMAND TreeRemodelRenderingTests ${test}
      -D "${TREEREMODEL_TEST_DATA}"
      -V "${TREEREMODEL_TEST_DATA}/Baseline/${test}.png"
      -T "${TREEREMODEL_TEST_TEMP}")
endforeach ()
# The rest pose must draw the unanimated tree's image.
add_test(NAME Rendering.TestTreeAnimationRestPose
  COMMAND TreeRemodelRenderingTests TestTreeAnimationRestPose
    -D "${TREEREMODEL_TEST_DATA}"
    -V "${TREEREMODEL_TEST_DATA}/Baseline/TestTreeTessellationMiddle.png"
    -T "${TREEREMODEL_TEST_TEMP}")
# Counting tests: no image.
foreach (test IN ITEMS TestTreeTessellationFallback TestTreeTessellationPrimitives
    TestTreeRefinementMatchesGPU TestTreeAnimationMatchesCPU TestTreeAnimationUploads)
  add_test(NAME Rendering.${test}
    COMMAND TreeRemodelRenderingTests ${test} -D "${TREEREMODEL_TEST_DATA}")
endforeach ()
