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
# The leaves in the "Tree Tessellation" representation (Tree Remodel's Leaves grouped with
# its Mesh), the Leaves switch and thinning.
add_test(NAME ParaView.TreeTessellationLeaves
  COMMAND "${PVBATCH_EXECUTABLE}" --force-offscreen-rendering
    "${CMAKE_CURRENT_SOURCE_DIR}/test_leaves_representation.py" "$<TARGET_FILE:TreeRemodel>"
    "${sample}" "${treeremodel_test_temp}/pv-leaves")
set_tests_properties(ParaView.TreeTessellationLeaves PROPERTIES
  PASS_REGULAR_EXPRESSION "LEAVES REPRESENTATION TEST PASSED" TIMEOUT 300)
# The QSM Reader on a QSM the generator writes (the ParaView build has no tree-remodel).
add_executable(generate_qsm generate_qsm.cxx)
target_link_libraries(generate_qsm PRIVATE TreeRemodelCore)
set(qsm "${treeremodel_test_temp}/pv-qsm")
add_test(NAME ParaView.QSMReader
  COMMAND sh -c "mkdir -p '${treeremodel_test_temp}' && '$<TARGET_FILE:generate_qsm>' '${qsm}.csv' simpleforest 120 '${qsm}.json' && printf 'ID,parentID,startX,startY,startZ,endX,endY,endZ,radius\\n0,-1,0,0,0,0,0,1,0.1\\n1,9,0,0,1,0,0,2,0.1\\n' > '${qsm}-bad.csv' && '${PVBATCH_EXECUTABLE}' --symmetric --force-offscreen-rendering '${CMAKE_CURRENT_SOURCE_DIR}/test_qsm_reader.py' '$<TARGET_FILE:TreeRemodel>' '${qsm}.csv' '${qsm}.json' '${qsm}-bad.csv'")
set_tests_properties(ParaView.QSMReader PROPERTIES
  PASS_REGULAR_EXPRESSION "QSM READER TEST PASSED" TIMEOUT 300)
# The Tree glTF 2.0 writer through SaveData: a .glb with its skin and wind clip.
add_test(NAME ParaView.GLTFWriter
  COMMAND "${PVBATCH_EXECUTABLE}" --force-offscreen-rendering
    "${CMAKE_CURRENT_SOURCE_DIR}/test_gltf_writer.py" "$<TARGET_FILE:TreeRemodel>" "${sample}"
    "${treeremodel_test_temp}/pv-gltf")
set_tests_properties(ParaView.GLTFWriter PROPERTIES
  PASS_REGULAR_EXPRESSION "GLTF WRITER TEST PASSED" TIMEOUT 300)
# Forests under MPI (issue 18): a 100-tree forest read and remodelled by pvbatch under
# `mpiexec -np 2` against `-np 1`: each tree once across the ranks, the same trees, the same
# composited image, drawn as "Tree Tessellation" (each rank its own trees, tessellated; the
# ranks' primitives add up to the one-rank count: compare_forest_draws.py).
# OpenMPI runs as root only when told (docs: /work/shared/PLATFORM.md).
find_program(MPIEXEC_FOR_PVBATCH NAMES mpiexec mpirun)
add_executable(generate_forest generate_forest.cxx)
target_link_libraries(generate_forest PRIVATE TreeRemodelCore)
# A forest (9 trees of 2 sources) shown as "Tree Tessellation": every tree drawn by the
# forest mapper at its placement, tessellated with its own distance, culled, with its leaves.
set(fr "${treeremodel_test_temp}/pv-forest-rep")
add_test(NAME ParaView.TreeTessellationForest
  COMMAND sh -c "rm -rf '${fr}' && mkdir -p '${fr}' && '$<TARGET_FILE:generate_forest>' '${fr}' 2 9 && '${PVBATCH_EXECUTABLE}' --force-offscreen-rendering '${CMAKE_CURRENT_SOURCE_DIR}/test_forest_representation.py' '$<TARGET_FILE:TreeRemodel>' '${fr}/forest.csv' '${fr}/out'")
set_tests_properties(ParaView.TreeTessellationForest PROPERTIES
  PASS_REGULAR_EXPRESSION "FOREST REPRESENTATION TEST PASSED"
  FAIL_REGULAR_EXPRESSION "not one polydata;Traceback" TIMEOUT 300)
if (MPIEXEC_FOR_PVBATCH)
  set(fm "${treeremodel_test_temp}/pv-forest")
  add_test(NAME ParaView.ForestUnderMPI
    COMMAND sh -c "rm -rf '${fm}' && mkdir -p '${fm}' && '$<TARGET_FILE:generate_forest>' '${fm}' 10 100 && export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 && '${MPIEXEC_FOR_PVBATCH}' -np 1 '${PVBATCH_EXECUTABLE}' --symmetric --force-offscreen-rendering '${CMAKE_CURRENT_SOURCE_DIR}/test_forest_mpi.py' '$<TARGET_FILE:TreeRemodel>' '${fm}/forest.csv' '${fm}/np1' 'Tree Tessellation' && '${MPIEXEC_FOR_PVBATCH}' -np 2 '${PVBATCH_EXECUTABLE}' --symmetric --force-offscreen-rendering '${CMAKE_CURRENT_SOURCE_DIR}/test_forest_mpi.py' '$<TARGET_FILE:TreeRemodel>' '${fm}/forest.csv' '${fm}/np2' 'Tree Tessellation' && '${PVBATCH_EXECUTABLE}' '${CMAKE_CURRENT_SOURCE_DIR}/compare_forest_mpi.py' '${fm}/np1' '${fm}/np2' 100 && python3 '${CMAKE_CURRENT_SOURCE_DIR}/compare_forest_draws.py' '${fm}/np1' '${fm}/np2' 100")
  set_tests_properties(ParaView.ForestUnderMPI PROPERTIES
    PASS_REGULAR_EXPRESSION "FOREST DRAWS MATCH" TIMEOUT 600)
endif ()
