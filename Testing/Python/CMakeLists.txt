# ParaView plugin tests, run with pvbatch (the suite runs under Xvfb where the
# VTK build needs an X server; see scripts/run-headless.sh).
find_program(PVBATCH_EXECUTABLE pvbatch REQUIRED)
set(sample "${PROJECT_SOURCE_DIR}/Testing/Data/sample-tree.obj")
add_test(NAME ParaView.PluginReadsSampleTree
  COMMAND "${PVBATCH_EXECUTABLE}" --force-offscreen-rendering
    "${CMAKE_CURRENT_SOURCE_DIR}/test_plugin.py" "$<TARGET_FILE:TreeRemodel>" "${sample}")
set_tests_properties(ParaView.PluginReadsSampleTree PROPERTIES
  PASS_REGULAR_EXPRESSION "PLUGIN TEST PASSED" TIMEOUT 300)
