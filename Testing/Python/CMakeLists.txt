# ParaView plugin tests, run with pvbatch (the suite runs under Xvfb where the
# VTK build needs an X server; see scripts/run-headless.sh).
find_program(PVBATCH_EXECUTABLE pvbatch REQUIRED)
set(sample "${PROJECT_SOURCE_DIR}/Testing/Data/sample-tree.obj")
add_test(NAME ParaView.PluginReadsSampleTree
  COMMAND "${PVBATCH_EXECUTABLE}" --force-offscreen-rendering
    "${CMAKE_CURRENT_SOURCE_DIR}/test_plugin.py" "$<TARGET_FILE:TreeRemodel>" "${sample}")
set_tests_properties(ParaView.PluginReadsSampleTree PROPERTIES
  PASS_REGULAR_EXPRESSION "PLUGIN TEST PASSED" TIMEOUT 300)
# The "Tree Tessellation" representation in a render view (offscreen, under Xvfb).
set(treeremodel_test_temp "${CMAKE_BINARY_DIR}/Testing/Temporary")
add_test(NAME ParaView.TreeTessellationRepresentation
  COMMAND "${PVBATCH_EXECUTABLE}" --force-offscreen-rendering
    "${CMAKE_CURRENT_SOURCE_DIR}/test_representation.py" "$<TARGET_FILE:TreeRemodel>" "${sample}"
    "${treeremodel_test_temp}")
set_tests_properties(ParaView.TreeTessellationRepresentation PROPERTIES
  PASS_REGULAR_EXPRESSION "REPRESENTATION TEST PASSED" TIMEOUT 300)
