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
  Cxx/TestLeafAttacher.cxx
  Cxx/TestSkeletonExtractor.cxx
  Cxx/TestSkinWeighter.cxx
  Cxx/TestTreeDataValidation.cxx
  Cxx/TestTreeForest.cxx
  Cxx/TestTreeRemodeler.cxx
  Cxx/TestQSMReader.cxx
  Cxx/TestXfrogReader.cxx
  Cxx/TestFilterProgress.cxx)
target_link_libraries(TreeRemodelFiltersTests PRIVATE
  TreeRemodel::Filters TreeRemodelCore GTest::gtest_main
  VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::IOXML VTK::IOParallelXML
  VTK::IOGeometry)
target_compile_definitions(TreeRemodelFiltersTests PRIVATE
  TREEREMODEL_TEST_DATA="${TREEREMODEL_TEST_DATA}"
  TREEREMODEL_TEST_TEMP="${TREEREMODEL_TEST_TEMP}")
vtk_module_autoinit(TARGETS TreeRemodelFiltersTests
  MODULES TreeRemodel::Filters VTK::IOXML VTK::IOGeometry)
gtest_discover_tests(TreeRemodelFiltersTests DISCOVERY_TIMEOUT 60)

# glTF export (issue 17): the file read back with tinygltf and skinned from its own joints,
# against vtkSkinDeformer; VTK's vtkGLTFImporter (needs the suite's X server).
find_package(nlohmann_json 3 REQUIRED)
add_executable(TreeRemodelGLTFTests Cxx/TestTreeGLTF.cxx)
target_link_libraries(TreeRemodelGLTFTests PRIVATE
  TreeRemodel::Filters TreeRemodelCore GTest::gtest_main nlohmann_json::nlohmann_json
  VTK::CommonCore VTK::CommonDataModel VTK::FiltersCore VTK::IOImage VTK::IOImport
  VTK::RenderingCore VTK::RenderingOpenGL2)
target_compile_definitions(TreeRemodelGLTFTests PRIVATE
  TREEREMODEL_TEST_DATA="${TREEREMODEL_TEST_DATA}"
  TREEREMODEL_TEST_TEMP="${TREEREMODEL_TEST_TEMP}")
vtk_module_autoinit(TARGETS TreeRemodelGLTFTests
  MODULES TreeRemodel::Filters VTK::IOImport VTK::RenderingOpenGL2)
gtest_discover_tests(TreeRemodelGLTFTests DISCOVERY_TIMEOUT 60)

# The .vtp fuzzers' bodies (Testing/Fuzz/FuzzTreeVtp.h) replay Testing/Data/fuzz-regressions
# and their corpus, with the mapper's bounds (no GL context needed).
add_executable(TreeRemodelFuzzVtpTests Cxx/TestFuzzVtpRegressions.cxx)
target_include_directories(TreeRemodelFuzzVtpTests PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}/Fuzz")
target_link_libraries(TreeRemodelFuzzVtpTests PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering TreeRemodelCore GTest::gtest_main
  VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_definitions(TreeRemodelFuzzVtpTests PRIVATE
  TREEREMODEL_FUZZ_MAPPER=1 TREEREMODEL_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(TreeRemodelFuzzVtpTests DISCOVERY_TIMEOUT 60)

# The tessellation mapper's tables packed on the CPU (no GL context needed).
add_executable(TreeRemodelTablePackerTests Cxx/TestTreeTablePacker.cxx)
target_include_directories(TreeRemodelTablePackerTests PRIVATE "${PROJECT_SOURCE_DIR}/Rendering")
target_link_libraries(TreeRemodelTablePackerTests PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering GTest::gtest_main
  VTK::CommonCore VTK::CommonDataModel)
target_compile_definitions(TreeRemodelTablePackerTests PRIVATE
  TREEREMODEL_TEST_DATA="${TREEREMODEL_TEST_DATA}")
vtk_module_autoinit(TARGETS TreeRemodelTablePackerTests MODULES TreeRemodel::Filters)
gtest_discover_tests(TreeRemodelTablePackerTests DISCOVERY_TIMEOUT 60)

# The mapper's GL-free parts (issue 15): the CPU culling decisions and the shader assembly.
add_executable(TreeRemodelMapperPartsTests Cxx/TestTreeMapperParts.cxx)
target_include_directories(TreeRemodelMapperPartsTests PRIVATE "${PROJECT_SOURCE_DIR}/Rendering")
target_link_libraries(TreeRemodelMapperPartsTests PRIVATE
  TreeRemodel::Rendering TreeRemodelCore GTest::gtest_main VTK::CommonCore)
gtest_discover_tests(TreeRemodelMapperPartsTests DISCOVERY_TIMEOUT 60)

# Close-up surface quality (issue 20): the bench's measure (Benchmarks/SurfaceQuality.cxx) of
# the CPU refinement near by, against thresholds the defaults meet and the old code fails.
add_executable(TreeRemodelSurfaceTests Cxx/TestSurfaceQuality.cxx
  "${PROJECT_SOURCE_DIR}/Benchmarks/SurfaceQuality.cxx")
target_include_directories(TreeRemodelSurfaceTests PRIVATE "${PROJECT_SOURCE_DIR}/Benchmarks")
target_link_libraries(TreeRemodelSurfaceTests PRIVATE
  TreeRemodel::Filters TreeRemodelCore GTest::gtest_main
  VTK::CommonCore VTK::CommonDataModel)
target_compile_definitions(TreeRemodelSurfaceTests PRIVATE
  TREEREMODEL_TEST_TEMP="${TREEREMODEL_TEST_TEMP}")
vtk_module_autoinit(TARGETS TreeRemodelSurfaceTests MODULES TreeRemodel::Filters)
gtest_discover_tests(TreeRemodelSurfaceTests DISCOVERY_TIMEOUT 60)

# The cores must stay free of VTK (TTK's rule): they are reused and fuzzed alone.
add_test(NAME CoreHasNoVTKInclude
  COMMAND sh -c "! grep -rnE '#include [<\"]vtk' '${PROJECT_SOURCE_DIR}/Core'")

# No function of the libraries over 120 lines (issue 15): long ones are split along their steps.
set(check_function_length "${CMAKE_CURRENT_SOURCE_DIR}/Tools/check_function_length.py")
add_test(NAME Style.FunctionLength
  COMMAND python3 "${check_function_length}" --root "${PROJECT_SOURCE_DIR}"
    --allow-file "${CMAKE_CURRENT_SOURCE_DIR}/Tools/function-length-allow.txt"
    Core Filters Rendering)
add_test(NAME Style.FunctionLengthSelfTest
  COMMAND python3 "${check_function_length}" --self-test)

# The array contract written once (issue 15): no name of Filters/TreeArrayNames.h spelled out
# in the code, no test looking up a name the header lacks, every name described in docs/.
set(check_array_names "${CMAKE_CURRENT_SOURCE_DIR}/Tools/check_array_names.py")
add_test(NAME Style.ArrayNames
  COMMAND python3 "${check_array_names}" --root "${PROJECT_SOURCE_DIR}")
add_test(NAME Style.ArrayNamesSelfTest
  COMMAND python3 "${check_array_names}" --self-test)

# Command-line program. treeremodel_cli_test(NAME (COMMAND args... | SH script) [WILL_FAIL]
# [PASS regex]): SH runs a shell script (sh -c), for tests that chain commands and check the
# files they leave; PASS is a regular expression the output must match.
function (treeremodel_cli_test name)
  cmake_parse_arguments(PARSE_ARGV 1 arg "WILL_FAIL" "SH;PASS" "COMMAND")
  if (DEFINED arg_SH)
    add_test(NAME ${name} COMMAND sh -c "${arg_SH}")
  else ()
    add_test(NAME ${name} COMMAND ${arg_COMMAND})
  endif ()
  if (arg_WILL_FAIL)
    set_tests_properties(${name} PROPERTIES WILL_FAIL ON)
  endif ()
  if (DEFINED arg_PASS)
    set_tests_properties(${name} PROPERTIES PASS_REGULAR_EXPRESSION "${arg_PASS}")
  endif ()
endfunction ()

set(sample "${TREEREMODEL_TEST_DATA}/sample-tree.obj")
set(cli "$<TARGET_FILE:tree-remodel>")
set(tmp "${TREEREMODEL_TEST_TEMP}")
treeremodel_cli_test(CLI.InfoJson COMMAND tree-remodel info "${sample}" --json
  PASS "\"branches\": [1-9][0-9]*")
treeremodel_cli_test(CLI.InfoText COMMAND tree-remodel info "${sample}"
  PASS "levels \\(inferred, root first\\)")
# info of remodel's three .vtp outputs, and of a .vtp that is not a remodelled tree
treeremodel_cli_test(CLI.InfoVtp SH
  "'${cli}' remodel '${sample}' --skeleton '${tmp}/info-s.vtp' --mesh '${tmp}/info-m.vtp' --leaves '${tmp}/info-l.vtp' > /dev/null && for f in s m l; do '${cli}' info '${tmp}/info-'\$f.vtp --json > '${tmp}/info-'\$f.json || exit 1; done && '${cli}' info '${sample}' --json > '${tmp}/info-obj.json' && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/check_info_vtp.py' '${tmp}/info-s.json' '${tmp}/info-m.json' '${tmp}/info-l.json' '${tmp}/info-obj.json'")
treeremodel_cli_test(CLI.InfoPlainVtpFails SH
  "'${cli}' info '${TREEREMODEL_TEST_DATA}/plain-polydata.vtp' 2> '${tmp}/info-plain.err'; rc=\$?; test \$rc -eq 1 && grep -q 'error: .*plain-polydata.vtp: not a remodelled tree' '${tmp}/info-plain.err'")
treeremodel_cli_test(CLI.MissingFileFails COMMAND tree-remodel info "${tmp}/no-such.obj"
  WILL_FAIL)
treeremodel_cli_test(CLI.MissingFileNamesFile COMMAND tree-remodel info "${tmp}/no-such.obj"
  PASS "error: .*no-such.obj")
treeremodel_cli_test(CLI.UnknownCommandFails COMMAND tree-remodel frobnicate WILL_FAIL)
treeremodel_cli_test(CLI.GenerateThenInfo SH
  "'${cli}' generate '${tmp}/cli-gen.obj' --branches 200 --levels 3 --leaves --truth '${tmp}/cli-gen.json' && '${cli}' info '${tmp}/cli-gen.obj' --json > '${tmp}/cli-gen-info.json' && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/compare_info_truth.py' '${tmp}/cli-gen-info.json' '${tmp}/cli-gen.json'")
treeremodel_cli_test(CLI.RemodelSkeleton SH
  "rm -f '${tmp}/cli-skel.vtp' && '${cli}' remodel '${sample}' --skeleton '${tmp}/cli-skel.vtp' && test -s '${tmp}/cli-skel.vtp' && grep -q BranchParent '${tmp}/cli-skel.vtp'")
treeremodel_cli_test(CLI.RemodelMesh SH
  "rm -f '${tmp}/cli-mesh.vtp' && '${cli}' remodel '${sample}' --mesh '${tmp}/cli-mesh.vtp' && grep -q 'Name=.BoneWeights' '${tmp}/cli-mesh.vtp' && ! grep -q FaceBones '${tmp}/cli-mesh.vtp' && grep -q BoneBranchRootWidth '${tmp}/cli-mesh.vtp'")
treeremodel_cli_test(CLI.RemodelBadInputWritesNothing SH
  "printf 'v 1 2\\nf 1 2 3\\n' > '${tmp}/bad.obj'; rm -f '${tmp}/bad-skel.vtp'; if '${cli}' remodel '${tmp}/bad.obj' --skeleton '${tmp}/bad-skel.vtp'; then exit 1; fi; test ! -e '${tmp}/bad-skel.vtp' && test ! -e '${tmp}/bad-skel.vtp.tmp'")

# .vtp files that crash VTK 9.1's own XML reader (found by fuzz_vtp_xml): refused before the
# reader sees them, naming the file and the element, by render and by the viewer.
file(GLOB vtk_reader_crashes "${CMAKE_CURRENT_SOURCE_DIR}/Fuzz/vtk-xml-reader-crashes/*.vtp")
foreach (crash IN LISTS vtk_reader_crashes)
  get_filename_component(name "${crash}" NAME_WE)
  treeremodel_cli_test(CLI.Hostile.VtkXmlReaderCrash.${name} SH
    "'${cli}' render '${crash}' --frames 1 2> '${tmp}/cli-xml-${name}.err'; rc=\$?; test \$rc -eq 1 && grep -q 'error: .*${name}.vtp: <VTKFile>' '${tmp}/cli-xml-${name}.err'")
  treeremodel_cli_test(CLI.Hostile.VtkXmlReaderCrash.info.${name} SH
    "'${cli}' info '${crash}' 2> '${tmp}/cli-info-xml-${name}.err'; rc=\$?; test \$rc -eq 1 && grep -q 'error: .*${name}.vtp: <VTKFile>' '${tmp}/cli-info-xml-${name}.err'")
  add_test(NAME Viewer.Hostile.VtkXmlReaderCrash.${name} COMMAND sh -c
    "'$<TARGET_FILE:tree-viewer>' '${crash}' --frames 1 --offscreen 2> '${tmp}/viewer-xml-${name}.err'; rc=\$?; test \$rc -eq 1 && grep -q '${name}.vtp: <VTKFile>' '${tmp}/viewer-xml-${name}.err'")
endforeach ()

# --compress (issue 19): LZ4 by default, zlib and none on request, each read back by render;
# anything else is refused before any work.
foreach (compress IN ITEMS "lz4;vtkLZ4DataCompressor" "zlib;vtkZLibDataCompressor" "none;")
  list(GET compress 0 name)
  list(GET compress 1 compressor)
  set(f "${tmp}/cli-compress-${name}")
  if (compressor)
    set(check "grep -q 'compressor=\"${compressor}\"' '${f}.vtp'")
  else ()
    set(check "! grep -q 'compressor=' '${f}.vtp'")
  endif ()
  treeremodel_cli_test(CLI.RemodelCompress.${name} SH
    "rm -f '${f}.vtp' && '${cli}' remodel '${sample}' --mesh '${f}.vtp' --compress ${name} && ${check} && grep -q 'encoding=\"raw\"' '${f}.vtp' && '${cli}' render '${f}.vtp' --frames 1 --json | grep -q '\"tessellated\": true'")
endforeach ()
set(f "${tmp}/cli-compress-default")
treeremodel_cli_test(CLI.RemodelCompress.default SH
  "rm -f '${f}.vtp' && '${cli}' remodel '${sample}' --mesh '${f}.vtp' && grep -q 'compressor=\"vtkLZ4DataCompressor\"' '${f}.vtp'")
treeremodel_cli_test(CLI.RemodelCompress.bad SH
  "rm -f '${tmp}/cli-compress-bad.vtp'; if '${cli}' remodel '${sample}' --mesh '${tmp}/cli-compress-bad.vtp' --compress lzma 2> '${tmp}/cli-compress-bad.err'; then exit 1; fi; grep -q 'compress must be zlib, lz4 or none' '${tmp}/cli-compress-bad.err' && test ! -e '${tmp}/cli-compress-bad.vtp'")

# Other generators' forms (issue 12): tubes of 8-vertex rings closed by polygons in one object
# with the leaves mixed in (Blender), 4-vertex rings with cone tips and no groups at all
# (Arbaro's stems), read back against the ground truth by level.
foreach (form IN ITEMS "object;8;polygon;--cap-base" "none;4;apex;--z-up")
  list(GET form 0 grouping)
  list(GET form 1 ring)
  list(GET form 2 tip)
  list(GET form 3 extra)
  set(f "${tmp}/cli-form-${grouping}")
  treeremodel_cli_test(CLI.GenerateFormThenInfo.${grouping} SH
    "'${cli}' generate '${f}.obj' --layout tube --ring ${ring} --tip ${tip} ${extra} --grouping ${grouping} --leaves --branches 60 --seed 5 --truth '${f}.json' && '${cli}' info '${f}.obj' --json > '${f}-info.json' && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/compare_levels_truth.py' '${f}-info.json' '${f}.json' && '${cli}' remodel '${f}.obj' --mesh '${f}.vtp' && grep -q 'Name=.BoneWeights' '${f}.vtp'")
endforeach ()

# Several trees in one file (issue 12): Xfrog groups with one Trunk<N> each, and tubes without
# any groups; info lists every tree with its trunk's base and branches, the remodel makes one
# surface per tree (TreeId) and render draws them. A QSM plot needs --separate-trees.
foreach (form IN ITEMS "groups;--trees 11" "tubes;--trees 5 --layout tube --grouping none --ring 6 --tip apex")
  list(GET form 0 name)
  list(GET form 1 options)
  set(f "${tmp}/cli-stand-${name}")
  treeremodel_cli_test(CLI.SeveralTrees.${name} SH
    "'${cli}' generate '${f}.obj' ${options} --seed 3 --truth '${f}.json' && '${cli}' info '${f}.obj' --json > '${f}-info.json' && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/compare_trees_truth.py' '${f}-info.json' '${f}.json' && '${cli}' info '${f}.obj' | grep -q '^trees (' && '${cli}' remodel '${f}.obj' --mesh '${f}.vtp' && grep -q BranchTreeId '${f}.vtp'"
    PASS "trees match the truth")
endforeach ()
set(f "${tmp}/cli-stand-render")
treeremodel_cli_test(CLI.SeveralTrees.Render SH
  "'${cli}' generate '${f}.obj' --trees 4 --branches 80 && '${cli}' render '${f}.obj' --frames 1 --time 0.5 --json --image '${f}.png' > '${f}.json' && test -s '${f}.png' && python3 -c \"import json,sys; d=json.load(open('${f}.json')); sys.exit(0 if d['tessellated'] and d['primitives'] > d['triangles_base'] else 1)\"")
set(f "${tmp}/cli-stand-qsm")
treeremodel_cli_test(CLI.SeveralTrees.QSMNeedsSeparateTrees SH
  "'${cli}' generate '${f}.csv' --qsm simpleforest --trees 3 && if '${cli}' info '${f}.csv' 2> '${f}.err'; then exit 1; fi; grep -q 'cli-stand-qsm.csv: 3 cylinders have no parent' '${f}.err' && '${cli}' info '${f}.csv' --separate-trees | grep -q 'trees (3)' && '${cli}' remodel '${f}.csv' --separate-trees --mesh '${f}.vtp' && grep -q BranchTreeId '${f}.vtp'")

# Degenerate input (issue #7): a failed remodel exits non-zero, names the file on stderr and
# leaves neither the output nor its temporary behind; a one-branch tree works.
set(fuzz_regressions "${TREEREMODEL_TEST_DATA}/fuzz-regressions")
foreach (bad IN ITEMS nan-coordinate all-points-coincident float-overflow)
  set(out "${tmp}/cli-degenerate-${bad}")
  treeremodel_cli_test(CLI.RemodelDegenerate.${bad} SH
    "rm -f '${out}.vtp' '${out}.vtp.tmp' '${out}-skel.vtp' '${out}-skel.vtp.tmp'; if '${cli}' remodel '${fuzz_regressions}/${bad}.obj' --skeleton '${out}-skel.vtp' --mesh '${out}.vtp' 2> '${out}.err'; then exit 1; fi; grep -q 'error: .*${bad}.obj' '${out}.err' && for f in '${out}.vtp' '${out}.vtp.tmp' '${out}-skel.vtp' '${out}-skel.vtp.tmp'; do test ! -e \"\$f\" || exit 1; done")
endforeach ()
# Past the reader: a trunk of one point and no width fails in the wrapper, naming the branch.
set(point "${tmp}/cli-one-point")
treeremodel_cli_test(CLI.RemodelDegenerate.one-point SH
  "printf 'g Trunk1\\nv 1 1 1\\nv 1 1 1\\nv 1 1 1\\nv 1 1 1\\nf 1 2 3 4\\n' > '${point}.obj' && rm -f '${point}.vtp' '${point}.vtp.tmp'; if '${cli}' remodel '${point}.obj' --mesh '${point}.vtp' 2> '${point}.err'; then exit 1; fi; grep -q \"error: .*'Trunk1'.*no surface\" '${point}.err' && test ! -e '${point}.vtp' && test ! -e '${point}.vtp.tmp'")
# ... but its skeleton alone is built: --skeleton without --mesh runs the first stage only.
set(point_skeleton "${tmp}/cli-one-point-skeleton")
treeremodel_cli_test(CLI.RemodelDegenerate.one-point-skeleton SH
  "printf 'g Trunk1\\nv 1 1 1\\nv 1 1 1\\nv 1 1 1\\nv 1 1 1\\nf 1 2 3 4\\n' > '${point_skeleton}.obj' && rm -f '${point_skeleton}.vtp' && '${cli}' remodel '${point_skeleton}.obj' --skeleton '${point_skeleton}.vtp' && grep -q BranchParent '${point_skeleton}.vtp'")
set(one "${tmp}/cli-one-branch")
treeremodel_cli_test(CLI.RemodelOneBranchTree SH
  "printf 'g Trunk1\\nv 0 0 0\\nv 1 0 0\\nv 1 0 1\\nv 0 0 1\\nf 1 2 3 4\\nv 0 3 0\\nv 0.5 3 0\\nv 0.5 3 0.5\\nv 0 3 0.5\\nf 5 6 7 8\\n' > '${one}.obj' && rm -f '${one}.vtp' && '${cli}' remodel '${one}.obj' --mesh '${one}.vtp' && grep -q 'Name=.BoneWeights' '${one}.vtp' && test ! -e '${one}.vtp.tmp'")
set(single "${tmp}/cli-one-square")
treeremodel_cli_test(CLI.RemodelOneSquareTree SH
  "printf 'g Trunk1\\nv 0 0 0\\nv 1 0 0\\nv 1 0 1\\nv 0 0 1\\nf 1 2 3 4\\n' > '${single}.obj' && rm -f '${single}.vtp' && '${cli}' remodel '${single}.obj' --mesh '${single}.vtp' && grep -q 'Name=.BoneWeights' '${single}.vtp'")

# QSM cylinder tables (issue 13): each format the generator writes, read back against its
# ground truth, remodelled, drawn and animated; bad tables fail naming the file, line and
# cylinder, with nothing written.
set(check_qsm_info "${CMAKE_CURRENT_SOURCE_DIR}/Python/compare_qsm_info_truth.py")
foreach (format IN ITEMS simpleforest archi treeqsm)
  set(ext csv)
  set(added "")
  if (format STREQUAL "treeqsm")
    set(ext txt)
    set(added added) # only TreeQSM writes the flag
  endif ()
  set(qsm "${tmp}/cli-qsm-${format}")
  treeremodel_cli_test(CLI.QSMGenerateThenInfo.${format} SH
    "'${cli}' generate '${qsm}.${ext}' --qsm ${format} --branches 150 --oddities --truth '${qsm}.json' && '${cli}' info '${qsm}.${ext}' --json > '${qsm}-info.json' && python3 '${check_qsm_info}' '${qsm}-info.json' '${qsm}.json' ${added}")
  treeremodel_cli_test(CLI.QSMRemodel.${format} SH
    "'${cli}' generate '${qsm}-r.${ext}' --qsm ${format} --branches 150 && rm -f '${qsm}-mesh.vtp' '${qsm}-skel.vtp' && '${cli}' remodel '${qsm}-r.${ext}' --mesh '${qsm}-mesh.vtp' --skeleton '${qsm}-skel.vtp' && grep -q 'Name=.BoneWeights' '${qsm}-mesh.vtp' && grep -q QSMCylinderId '${qsm}-skel.vtp' && grep -q MeasuredWidths '${qsm}-skel.vtp'")
endforeach ()
# TreeQSM's own .mat (Core/QSMMatFile.h): the generator's QSM struct read back against its
# ground truth as the text export is, remodelled to the text export's mesh, and a .mat that
# is not one refused by name with nothing written.
set(qsm "${tmp}/cli-qsm-mat")
treeremodel_cli_test(CLI.QSMGenerateThenInfo.treeqsm-mat SH
  "rm -f '${qsm}.mat' && '${cli}' generate '${qsm}.mat' --qsm treeqsm --branches 150 --oddities --truth '${qsm}.json' && test ! -e '${qsm}.mat.partial' && '${cli}' info '${qsm}.mat' --json > '${qsm}-info.json' && grep -q 'TreeQSM .mat' '${qsm}-info.json' && python3 '${check_qsm_info}' '${qsm}-info.json' '${qsm}.json' added")
treeremodel_cli_test(CLI.QSMRemodel.treeqsm-mat SH
  "'${cli}' generate '${qsm}-r.mat' --qsm treeqsm --branches 150 && '${cli}' generate '${qsm}-r.txt' --qsm treeqsm --branches 150 && rm -f '${qsm}-mesh.vtp' '${qsm}-text.vtp' && '${cli}' remodel '${qsm}-r.mat' --mesh '${qsm}-mesh.vtp' > '${qsm}-mat.out' && '${cli}' remodel '${qsm}-r.txt' --mesh '${qsm}-text.vtp' > '${qsm}-text.out' && grep -q 'Name=.BoneWeights' '${qsm}-mesh.vtp' && sed 's/-r.mat/-r.txt/' '${qsm}-mat.out' | sed 's/-mesh.vtp/-text.vtp/' | cmp - '${qsm}-text.out'")
treeremodel_cli_test(CLI.QSMBadMatWritesNothing SH
  "printf 'not a mat file' > '${qsm}-bad.mat'; rm -f '${qsm}-bad.vtp'; if '${cli}' remodel '${qsm}-bad.mat' --mesh '${qsm}-bad.vtp' 2> '${qsm}-bad.err'; then exit 1; fi; grep -q 'error: .*cli-qsm-mat-bad.mat: not a valid MATLAB .mat file' '${qsm}-bad.err' && test ! -e '${qsm}-bad.vtp' && if '${cli}' generate '${qsm}-bad2.mat' --qsm archi 2> '${qsm}-bad2.err'; then exit 1; fi; grep -q 'TreeQSM' '${qsm}-bad2.err' && test ! -e '${qsm}-bad2.mat'")
set(qsm "${tmp}/cli-qsm-geo")
treeremodel_cli_test(CLI.QSMGeoreferencedInfo SH
  "'${cli}' generate '${qsm}.csv' --qsm simpleforest --offset 451234.5,5412345.25,253 --shuffle --scale 0.001 && '${cli}' info '${qsm}.csv' --json > '${qsm}.json' && grep -q '451234.5' '${qsm}.json' && grep -q 'shifted' '${qsm}.json'")
set(qsm_bad "${tmp}/cli-qsm-bad")
treeremodel_cli_test(CLI.QSMBadTableWritesNothing SH
  "printf 'ID,parentID,startX,startY,startZ,endX,endY,endZ,radius\\n0,-1,0,0,0,0,0,1,0.1\\n1,7,0,0,1,0,0,2,0.1\\n' > '${qsm_bad}.csv'; rm -f '${qsm_bad}.vtp' '${qsm_bad}-s.vtp'; if '${cli}' remodel '${qsm_bad}.csv' --mesh '${qsm_bad}.vtp' --skeleton '${qsm_bad}-s.vtp' 2> '${qsm_bad}.err'; then exit 1; fi; grep -q 'error: .*cli-qsm-bad.csv:3: cylinder 1: parent 7 does not exist' '${qsm_bad}.err' && test ! -e '${qsm_bad}.vtp' && test ! -e '${qsm_bad}-s.vtp' && test ! -e '${qsm_bad}.vtp.tmp'")
treeremodel_cli_test(CLI.QSMInfoBadTableFails SH
  "printf 'ID,parentID,startX,startY,startZ,endX,endY,endZ,radius\\n0,-1,0,0,0,0,0,1,-2\\n' > '${qsm_bad}-r.csv'; if '${cli}' info '${qsm_bad}-r.csv' 2> '${qsm_bad}-r.err'; then exit 1; fi; grep -q 'cli-qsm-bad-r.csv:2: cylinder 0: radius -2' '${qsm_bad}-r.err'")

# Hostile paths (issue 14): inputs that are not regular files are refused without blocking;
# outputs that are devices, FIFOs, links, the input itself or given twice are refused, with
# nothing written or replaced; a run writes all of its outputs or none. The FIFO and the
# device node are made in the test folder, never the system's.
set(h "${tmp}/cli-hostile")
treeremodel_cli_test(CLI.Hostile.FifoInputIsRefused SH
  "rm -rf '${h}-fifo' && mkdir -p '${h}-fifo' && mkfifo '${h}-fifo/tree.obj' && if timeout 20 '${cli}' info '${h}-fifo/tree.obj' 2> '${h}-fifo.err'; then exit 1; fi; grep -q 'tree.obj: not a regular file' '${h}-fifo.err'")
treeremodel_cli_test(CLI.Hostile.OutputOverInputIsRefused SH
  "cp '${sample}' '${h}-in.obj' && cp '${h}-in.obj' '${h}-in.bak' && if '${cli}' remodel '${h}-in.obj' --mesh '${h}-in.obj' 2> '${h}-in.err'; then exit 1; fi; grep -q 'is the input' '${h}-in.err' && cmp -s '${h}-in.obj' '${h}-in.bak'")
treeremodel_cli_test(CLI.Hostile.TwoOutputsOneFileIsRefused SH
  "rm -f '${h}-x.vtp' && if '${cli}' remodel '${sample}' --skeleton '${h}-x.vtp' --mesh '${h}-x.vtp' 2> '${h}-x.err'; then exit 1; fi; grep -q 'given for two outputs' '${h}-x.err' && test ! -e '${h}-x.vtp'")
treeremodel_cli_test(CLI.Hostile.AllOutputsOrNone SH
  "rm -f '${h}-ok.vtp' && if '${cli}' remodel '${sample}' --skeleton '${h}-ok.vtp' --mesh '${h}-nodir/m.vtp' 2> '${h}-ok.err'; then exit 1; fi; grep -q 'folder .*does not exist' '${h}-ok.err' && test ! -e '${h}-ok.vtp' && rm -f '${h}-g.obj' && if '${cli}' generate '${h}-g.obj' --branches 20 --truth '${h}-nodir/t.json' 2> /dev/null; then exit 1; fi; test ! -e '${h}-g.obj'")
treeremodel_cli_test(CLI.Hostile.DeviceFifoAndLinkOutputsAreNotReplaced SH
  "rm -rf '${h}-dev' && mkdir -p '${h}-dev' && mknod '${h}-dev/null' c 1 3 && mkfifo '${h}-dev/fifo.vtp' && ln -s '${sample}' '${h}-dev/link.vtp' && for out in null fifo.vtp link.vtp; do if timeout 60 '${cli}' remodel '${sample}' --mesh '${h}-dev/'\$out 2> '${h}-dev/err'; then exit 1; fi; grep -q 'not replaced' '${h}-dev/err' || exit 1; done; test -c '${h}-dev/null' && test -p '${h}-dev/fifo.vtp' && test -L '${h}-dev/link.vtp' && test -z \"\$(ls -A '${h}-dev' | grep tree-remodel)\"")
treeremodel_cli_test(CLI.Hostile.LongOutputName SH
  "n=\$(printf 'm%.0s' \$(seq 1 250)) && rm -f '${tmp}/'\$n.vtp && '${cli}' remodel '${sample}' --mesh '${tmp}/'\$n.vtp && test -s '${tmp}/'\$n.vtp && rm -f '${tmp}/'\$n.vtp")
# Forests (issue 18): generate a stand with its placement table, read it, remodel it into
# .vtpc forests (all or nothing), failures listed by file and line, --strict.
set(fz "${tmp}/cli-forest")
treeremodel_cli_test(CLI.Forest.GenerateInfoRemodel SH
  "rm -rf '${fz}' && mkdir -p '${fz}' && cd '${fz}' && '${cli}' generate stand --forest 3 --instances 7 --levels 2 && test \$(grep -c obj stand/forest.csv) = 7 && '${cli}' info stand/forest.csv | grep -q 'trees: 7 (3 source trees from 3 files, 0 failed)' && '${cli}' info stand --json > info.json && grep -q '\"sourceTrees\": 3' info.json && grep -q '\"sourceFiles\": 3' info.json && '${cli}' remodel stand/forest.csv --mesh m.vtpc --leaves l.vtpc > out && grep -q '7 of 7 trees remodelled (3 sources)' out && test -s m.vtpc && test -s m/m_6_0.vtp && test -s l.vtpc && '${cli}' remodel stand/forest.csv --mesh m.vtpc && test -s m/m_0_0.vtp && test -z \"\$(ls -A | grep tree-remodel)\"")
treeremodel_cli_test(CLI.Forest.FailuresAreListedAndStrictWritesNothing SH
  "rm -rf '${fz}-bad' && mkdir -p '${fz}-bad' && cd '${fz}-bad' && '${cli}' generate stand --forest 2 --levels 2 && printf 'file,x,y,z\\ntree-000.obj,0,0,0\\ngone.obj,1,0,0\\ntree-001.obj,2,x,0\\n' > stand/bad.csv && '${cli}' remodel stand/bad.csv --mesh m.vtpc > out 2> err && grep -q 'failed: stand/bad.csv:3: no such tree file' out && grep -q \"failed: stand/bad.csv:4: bad number 'x' in column y\" out && grep -q warning err && test -s m/m_0_0.vtp && if '${cli}' remodel stand/bad.csv --mesh s.vtpc --strict 2> err; then exit 1; fi; grep -q 'bad.csv:3: no such tree file' err && test ! -e s.vtpc && test ! -e s && test -z \"\$(ls -A | grep tree-remodel)\"")
treeremodel_cli_test(CLI.Forest.DataFolderThatIsNotAForestIsNotReplaced SH
  "rm -rf '${fz}-dir' && mkdir -p '${fz}-dir' && cd '${fz}-dir' && '${cli}' generate stand --forest 2 --levels 2 && if '${cli}' remodel stand --mesh stand.vtpc 2> err; then exit 1; fi; grep -q 'not only an earlier forest' err && test -s stand/tree-000.obj && test ! -e stand.vtpc && if '${cli}' remodel stand --mesh m.vtp 2> err; then exit 1; fi; grep -q 'written as .vtpc' err")
# treeremodel_forest_test(NAME SCRIPT): SCRIPT runs in a fresh folder holding `stand`, a
# generated forest of two 2-level trees (tree-000.obj, tree-001.obj, forest.csv).
function (treeremodel_forest_test name script)
  string(REGEX REPLACE ".*\\." "" dir "${name}")
  treeremodel_cli_test(${name} SH
    "rm -rf '${fz}-${dir}' && mkdir -p '${fz}-${dir}' && cd '${fz}-${dir}' && '${cli}' generate stand --forest 2 --levels 2 > /dev/null && ${script}")
endfunction ()
# A forest of which no tree loads fails without --strict, naming the forest and each
# failure, and writes nothing: a table, a folder of broken files, an empty folder.
treeremodel_forest_test(CLI.Forest.NothingLoadedFails
  "printf 'file,x,y,z\\ngone.obj,0,0,0\\ntree-000.obj,1,x,0\\n' > stand/bad.csv && for cmd in info 'remodel --mesh m.vtpc --skeleton s.vtpc'; do if '${cli}' \$cmd stand/bad.csv > out 2> err; then exit 1; fi; grep -q 'No tree of the forest stand/bad.csv loaded' err && grep -q 'bad.csv:2: no such tree file' err && grep -q \"bad.csv:3: bad number 'x' in column y\" err || exit 1; done; test ! -e m.vtpc && test ! -e m && test ! -e s.vtpc && test ! -e s && mkdir broken empty && printf 'v 1 2\\nf 1 2 3\\n' > broken/a.obj && if '${cli}' info broken 2> err; then exit 1; fi; grep -q 'No tree of the forest broken loaded' err && grep -q 'broken/a.obj' err && if '${cli}' info empty 2> err; then exit 1; fi; grep -q 'no tree in the forest empty' err && test -z \"\$(ls -A | grep tree-remodel)\"")
# A forest of which some trees fail still exits 0 without --strict, listing them.
treeremodel_forest_test(CLI.Forest.PartlyFailedExitsZero
  "printf 'file,x,y,z\\ntree-000.obj,0,0,0\\ngone.obj,1,0,0\\n' > stand/part.csv && '${cli}' info stand/part.csv > out && grep -q 'trees: 2 (1 source tree from 1 file, 1 failed)' out && grep -q 'failed: stand/part.csv:3: no such tree file' out && '${cli}' remodel stand/part.csv --mesh m.vtpc > out && grep -q '1 of 2 trees remodelled' out && grep -q 'failed: stand/part.csv:3: no such tree file' out && test -s m/m_0_0.vtp")
# A forest as a multiblock .vtm (for readers older than .vtpc): one named block per tree at
# its index (a failed tree's is left out), the collection's FailedTrees kept, written beside
# a .vtpc in one run, all or nothing.
treeremodel_forest_test(CLI.Forest.MultiblockVtm
  "printf 'file,x,y,z\\ntree-000.obj,0,0,0\\ngone.obj,1,0,0\\ntree-001.obj,2,0,0\\n' > stand/part.csv && '${cli}' remodel stand/part.csv --mesh m.vtm --skeleton s.vtpc > out && grep -q '2 of 3 trees remodelled' out && test -s m/m_0.vtp && test -s m/m_2.vtp && test ! -e m/m_1.vtp && grep -q 'type=\"vtkMultiBlockDataSet\"' m.vtm && test \$(grep -c '<Piece name=' m.vtm) = 2 && grep -q 'name=\"tree-001#3\" index=\"2\"' m.vtm && grep -q 'Name=\"FailedTrees\" NumberOfTuples=\"1\"' m.vtm && test -s s/s_0_0.vtp && '${cli}' remodel stand/part.csv --mesh m.vtm > /dev/null && test -s m/m_2.vtp && touch m/notes.txt && if '${cli}' remodel stand/part.csv --mesh m.vtm --skeleton s2.vtpc 2> err; then exit 1; fi; grep -q 'not only an earlier forest' err && test ! -e s2.vtpc && test -z \"\$(ls -A | grep tree-remodel)\"")
# A file of several trees in a forest (a list naming it): split into one tree per trunk by
# default, one tree with --no-split-trees (info counts trees, source trees and files; remodel
# and export follow); a single FILE is never split, and takes the switch as it is.
set(fsplit "${tmp}/cli-forest-split")
set(check_counts "python3 -c \"import json,sys; d=json.load(sys.stdin); got=(d['trees'],d['sourceTrees'],d['sourceFiles'],d['splitTrees']); print(got); sys.exit(0 if list(got)==json.loads(sys.argv[1]) else 1)\"")
treeremodel_cli_test(CLI.Forest.SplitTreesOrNot SH
  "rm -rf '${fsplit}' && mkdir -p '${fsplit}' && cd '${fsplit}' && '${cli}' generate three.obj --trees 3 --branches 60 --levels 2 > /dev/null && '${cli}' generate plot.csv --qsm simpleforest --trees 3 --branches 60 > /dev/null && printf 'three.obj\\n' > obj.list && printf 'plot.csv\\n' > qsm.list && for l in obj qsm; do '${cli}' info \$l.list | grep -q 'trees: 3 (3 source trees from 1 file, 0 failed)' && '${cli}' info \$l.list --no-split-trees | grep -q 'trees: 1 (1 source tree from 1 file, 0 failed)' && '${cli}' info \$l.list --json | ${check_counts} '[3,3,1,true]' && '${cli}' info \$l.list --json --no-split-trees | ${check_counts} '[1,1,1,false]' || exit 1; done && '${cli}' remodel obj.list --mesh s.vtpc > out && grep -q '3 of 3 trees remodelled' out && test -s s/s_2_0.vtp && '${cli}' remodel obj.list --no-split-trees --mesh w.vtpc > out && grep -q '1 of 1 trees remodelled' out && test -s w/w_0_0.vtp && test ! -e w/w_1_0.vtp && grep -q BranchTreeId w/w_0_0.vtp && '${cli}' export obj.list s.glb | grep -q '^forest: *3 of 3 trees, 3 meshes' && '${cli}' export obj.list w.glb --no-split-trees | grep -q '^forest: *1 of 1 trees, 1 meshes' && '${cli}' info three.obj --no-split-trees | grep -q '^trees (3)'")
# --threads N, on any command, sets the thread-count policy (info --json reports it) and
# changes nothing in the results; a count that is no whole number from 1 to 1024 fails.
treeremodel_cli_test(CLI.ThreadsOption SH
  "cd '${tmp}' && '${cli}' info '${sample}' --json --threads 1 | grep -q '\"threads\": 1,' && '${cli}' --threads 3 info '${sample}' --json | grep -q '\"threads\": 3,' && '${cli}' remodel '${sample}' --mesh threads-1.vtp --threads 1 > /dev/null && '${cli}' remodel '${sample}' --mesh threads-2.vtp --threads 2 > /dev/null && cmp threads-1.vtp threads-2.vtp && for bad in 0 1025 1e3 x; do if '${cli}' info '${sample}' --threads \$bad 2> threads.err; then exit 1; fi; grep -q 'threads must be a whole number' threads.err || exit 1; done; if '${cli}' info '${sample}' --threads 2> threads.err; then exit 1; fi; rm -f threads-1.vtp threads-2.vtp")
treeremodel_cli_test(CLI.Hostile.NumbersAreReadWhole SH
  "for bad in '--branches 12abc' '--branches 1e3' '--seed -1' '--levels 3x'; do if '${cli}' generate '${h}-n.obj' \$bad 2> '${h}-n.err'; then exit 1; fi; grep -q 'whole number' '${h}-n.err' || exit 1; done")
treeremodel_cli_test(CLI.Hostile.ByteOrderMarkAndNonUtf8Json SH
  "printf '\\357\\273\\277' > '${h}-bom.obj' && cat '${sample}' >> '${h}-bom.obj' && '${cli}' info '${h}-bom.obj' | grep -q 'branches: *115' && cp '${sample}' '${h}-'\$(printf 'latin\\377').obj && '${cli}' info '${h}-'\$(printf 'latin\\377').obj --json | python3 -c 'import json,sys; d=json.load(sys.stdin); assert d[\"branches\"] == 115'")
# A saved tree whose indices point past its tables: refused before anything follows them
# (render, animate, the viewer), naming the file and the first bad tuple. Debian's python3
# (the VTK bindings' one) writes the corrupted copies.
set(corrupt "/usr/bin/python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/corrupt_vtp.py'")
set(viewer_bin "$<TARGET_FILE:tree-viewer>")
set(cases "connectivity -1" "connectivity 1000000" "connectivity points" "boneids 99999" "boneparent")
set(i 0)
foreach (case IN LISTS cases)
  math(EXPR i "${i} + 1")
  set(v "${tmp}/cli-corrupt-${i}")
  string(REPLACE "points" "2535" case_args "${case}")
  treeremodel_cli_test(CLI.Hostile.CorruptVtp.${i} SH
    "'${cli}' remodel '${sample}' --mesh '${v}-good.vtp' && ${corrupt} '${v}-good.vtp' '${v}.vtp' ${case_args} && for run in \"'${cli}' render '${v}.vtp' --size 80x100 --frames 1\" \"'${cli}' animate '${v}.vtp' --frames 1 --size 80x100 --out '${v}-frames'\" \"'${viewer_bin}' '${v}.vtp' --offscreen --frames 1\"; do if sh -c \"\$run\" 2> '${v}.err'; then exit 1; fi; grep -q 'cli-corrupt-${i}.vtp: not a valid remodelled tree' '${v}.err' || exit 1; done; test ! -e '${v}-frames'")
endforeach ()
# Leaves whose bone is out of the table: refused by name before they are posed, the bark
# still drawn (render and the viewer).
treeremodel_cli_test(CLI.Hostile.CorruptLeafBone SH
  "'${cli}' remodel '${sample}' --mesh '${h}-lb.vtp' --leaves '${h}-lb-good.vtp' && ${corrupt} '${h}-lb-good.vtp' '${h}-lb-leaves.vtp' leafbone 99999 && '${cli}' render '${h}-lb.vtp' --leaves '${h}-lb-leaves.vtp' --size 80x100 --frames 1 --json > '${h}-lb.json' 2> '${h}-lb.err' && grep -q 'leaves refused: .*LeafBone' '${h}-lb.err' && grep -q '\"leaves\": 0' '${h}-lb.json' && '${viewer_bin}' '${h}-lb.vtp' --leaves '${h}-lb-leaves.vtp' --offscreen --frames 1 2> '${h}-lbv.err' && grep -q 'leaves refused: .*LeafBone' '${h}-lbv.err'")
treeremodel_cli_test(CLI.Hostile.UpperCaseVtpSuffix SH
  "'${cli}' remodel '${sample}' --mesh '${h}-upper.VTP' && '${cli}' render '${h}-upper.VTP' --size 80x100 --frames 1 --json > '${h}-upper.json' && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/check_render_json.py' '${h}-upper.json' tessellated")

# render draws offscreen: these need the suite's X server (scripts/run-headless.sh).
set(render_small "--size 120x150 --frames 2")
set(check_render "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_render_json.py")
treeremodel_cli_test(CLI.RenderJson SH
  "'${cli}' render '${sample}' ${render_small} --json > '${tmp}/cli-render.json' && python3 '${check_render}' '${tmp}/cli-render.json' tessellated")
treeremodel_cli_test(CLI.RenderStaticCountsFileTriangles SH
  "'${cli}' render '${sample}' --static ${render_small} --json > '${tmp}/cli-render-static.json' && python3 '${check_render}' '${tmp}/cli-render-static.json' static '${sample}'")
treeremodel_cli_test(CLI.RenderVtpImage SH
  "rm -f '${tmp}/cli-render.png' && '${cli}' remodel '${sample}' --mesh '${tmp}/cli-render-mesh.vtp' && '${cli}' render '${tmp}/cli-render-mesh.vtp' ${render_small} --distance 10 --image '${tmp}/cli-render.png' --json > '${tmp}/cli-render-vtp.json' && python3 '${check_render}' '${tmp}/cli-render-vtp.json' tessellated && test -s '${tmp}/cli-render.png' && test ! -e '${tmp}/cli-render.png.tmp'")
treeremodel_cli_test(CLI.RenderBadFileFails SH
  "printf 'v 1 2\\nf 1 2 3\\n' > '${tmp}/bad-render.obj'; rm -f '${tmp}/bad-render.png'; if '${cli}' render '${tmp}/bad-render.obj' --image '${tmp}/bad-render.png' 2> '${tmp}/bad-render.err'; then exit 1; fi; grep -q 'error: .*bad-render.obj' '${tmp}/bad-render.err' && test ! -e '${tmp}/bad-render.png'")
# A laser-scanned tree drawn and animated: a QSM goes where an .obj goes.
set(qsm "${tmp}/cli-qsm-render")
treeremodel_cli_test(CLI.QSMRenderJson SH
  "'${cli}' generate '${qsm}.txt' --qsm treeqsm --branches 150 --oddities && '${cli}' render '${qsm}.txt' ${render_small} --json > '${qsm}.json' && python3 '${check_render}' '${qsm}.json' tessellated")
treeremodel_cli_test(CLI.QSMAnimate SH
  "'${cli}' generate '${qsm}-a.csv' --qsm archi --branches 150 && rm -rf '${qsm}-frames' && '${cli}' animate '${qsm}-a.csv' --frames 3 --wind 2 --size 120x150 --out '${qsm}-frames' 2> /dev/null && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Python/check_frames.py' frames '${qsm}-frames' 3")
treeremodel_cli_test(CLI.RenderBadOptionFails COMMAND tree-remodel render "${sample}" --size 12by3
  WILL_FAIL)

# Animation (issue 6): the wind animator between the weighter and the mapper.
set(check_frames "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_frames.py")
# The mapper skinned the draw, at the time the pipeline was asked for.
treeremodel_cli_test(CLI.RenderTimeWindJson SH
  "'${cli}' render '${sample}' ${render_small} --time 1.25 --wind 2 --json > '${tmp}/cli-render-time.json' && python3 '${check_render}' '${tmp}/cli-render-time.json' posed 1.25 2")
treeremodel_cli_test(CLI.RenderStaticTimeJson SH
  "'${cli}' render '${sample}' --static ${render_small} --time 1.25 --json > '${tmp}/cli-render-static-time.json' && python3 '${check_render}' '${tmp}/cli-render-static-time.json' static-posed 1.25 1")
# Wind 0 is the rest pose: with wind the picture must change, on the GPU and on the CPU path.
foreach (mode IN ITEMS tessellated static)
  set(flag "")
  if (mode STREQUAL "static")
    set(flag "--static")
  endif ()
  treeremodel_cli_test(CLI.RenderWindMovesTree.${mode} SH
    "'${cli}' render '${sample}' ${flag} ${render_small} --time 2 --wind 0 --image '${tmp}/cli-wind0-${mode}.png' && '${cli}' render '${sample}' ${flag} ${render_small} --time 2 --wind 3 --image '${tmp}/cli-wind3-${mode}.png' && python3 '${check_frames}' differ '${tmp}/cli-wind0-${mode}.png' '${tmp}/cli-wind3-${mode}.png'")
endforeach ()
treeremodel_cli_test(CLI.RenderBadWindFails COMMAND tree-remodel render "${sample}" --time 1 --wind -1
  WILL_FAIL)
# Leaves and the default level of detail (issue 16).
set(check_leaves "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_leaves.py")
treeremodel_cli_test(CLI.Leaves.DefaultLOD SH "python3 '${check_leaves}' lod '${cli}' '${sample}'")
treeremodel_cli_test(CLI.Leaves.Drawn SH "python3 '${check_leaves}' draw '${cli}' '${sample}' '${tmp}'")
treeremodel_cli_test(CLI.Leaves.SavedVtp SH "python3 '${check_leaves}' vtp '${cli}' '${sample}' '${tmp}'")
treeremodel_cli_test(CLI.Leaves.Thinning SH "python3 '${check_leaves}' thinning '${cli}' '${sample}'")
treeremodel_cli_test(CLI.Leaves.StrayLeaf SH "python3 '${check_leaves}' stray '${cli}' '${sample}' '${tmp}'")
treeremodel_cli_test(CLI.Leaves.MaterialTexture SH "python3 '${check_leaves}' texture '${cli}' '${sample}' '${tmp}'")
treeremodel_cli_test(CLI.Leaves.MapperFlags SH
  "'${cli}' render '${sample}' --size 80x100 --frames 1 --no-leaves --max-level 4 --cull 3=1.5d --cull 2=20 --displacement 0 --max-distance 2d --json > '${tmp}/cli-flags.json' && python3 -c \"import json,sys; p=json.load(open('${tmp}/cli-flags.json'))['parameters']; d=json.load(open('${tmp}/cli-flags.json'))['diagonal']; sys.exit(0 if p['max_level']==4 and abs(p['cull']['3']-1.5*d)<1e-9*d and p['cull']['2']==20 and p['displacement']==0 and abs(p['max_distance']-2*d)<1e-9*d else 1)\" && '${cli}' render '${sample}' --size 80x100 --frames 1 --no-cull --no-tessellation --json > '${tmp}/cli-flags2.json' && python3 -c \"import json,sys; j=json.load(open('${tmp}/cli-flags2.json')); sys.exit(0 if j['parameters']['cull']=={} and not j['tessellated'] and j['primitives']==j['triangles_base'] else 1)\"")
treeremodel_cli_test(CLI.Leaves.BadCullFails COMMAND tree-remodel render "${sample}" --cull 3=far
  WILL_FAIL)
# N frames into a folder animate creates (two levels deep), progress on stderr.
treeremodel_cli_test(CLI.AnimateWritesFrames SH
  "rm -rf '${tmp}/cli-anim' && '${cli}' animate '${sample}' --frames 5 --fps 12 --wind 2 --size 120x150 --out '${tmp}/cli-anim/frames' 2> '${tmp}/cli-anim.err' && grep -q 'frame 5/5' '${tmp}/cli-anim.err' && python3 '${check_frames}' frames '${tmp}/cli-anim/frames' 5")
treeremodel_cli_test(CLI.AnimateBadFileWritesNothing SH
  "printf 'v 1 2\\nf 1 2 3\\n' > '${tmp}/bad-anim.obj'; rm -rf '${tmp}/bad-anim'; if '${cli}' animate '${tmp}/bad-anim.obj' --frames 3 --out '${tmp}/bad-anim' 2> '${tmp}/bad-anim.err'; then exit 1; fi; grep -q 'error: .*bad-anim.obj' '${tmp}/bad-anim.err' && test ! -e '${tmp}/bad-anim'")
treeremodel_cli_test(CLI.AnimateNeedsOut COMMAND tree-remodel animate "${sample}" --frames 3
  WILL_FAIL)

# The interactive viewer, headless: N timer steps through the X interactor (Xvfb), keys
# pressed through the interactor's key events, then the same without a window.
set(check_viewer "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_viewer.py")
set(viewer "$<TARGET_FILE:tree-viewer>")
treeremodel_cli_test(Viewer.TimerAndKeys SH
  "'${viewer}' --frames 12 --size 200x250 --keys Up,Up,plus,minus,minus,t,t,t --json > '${tmp}/viewer-keys.json' && python3 '${check_viewer}' '${tmp}/viewer-keys.json' 12 1.5 15 off")
treeremodel_cli_test(Viewer.Offscreen SH
  "'${viewer}' '${sample}' --offscreen --frames 10 --size 200x250 --keys s,plus,plus --json > '${tmp}/viewer-offscreen.json' && python3 '${check_viewer}' '${tmp}/viewer-offscreen.json' 10 0.75 18 on")
# A 3 x 3 forest: nine trees posed every frame, counted together, switched off and on.
treeremodel_cli_test(Viewer.Forest SH
  "'${viewer}' --offscreen --frames 6 --forest 3 --size 300x250 --keys t,t --image '${tmp}/viewer-forest.png' --json > '${tmp}/viewer-forest.json' && python3 '${check_viewer}' '${tmp}/viewer-forest.json' 6 1 16 on 9 '${tmp}/viewer-forest.png'")
set_tests_properties(Viewer.TimerAndKeys Viewer.Offscreen Viewer.Forest PROPERTIES TIMEOUT 120)
# Leaves in the viewer: drawn (82 on the sample tree, per tree of a forest), l toggles them,
# --no-leaves leaves them out.
treeremodel_cli_test(Viewer.MapperFlags SH
  "'${viewer}' --offscreen --frames 2 --size 120x100 --max-level 4 --cull 3=1d --cull 2=30 --no-tessellation --json > '${tmp}/viewer-flags.json' && python3 -c \"import json,sys; j=json.load(open('${tmp}/viewer-flags.json')); p=j['parameters']; sys.exit(0 if j['maxLevel']==4 and not j['tessellation'] and p['cull']['2']==30 and p['cull']['3']>0 and p['tessellation'] is False else 1)\"")
treeremodel_cli_test(Viewer.Leaves SH
  "'${viewer}' --offscreen --frames 3 --forest 2 --size 160x120 --json > '${tmp}/viewer-leaves-on.json' && '${viewer}' --offscreen --frames 3 --size 160x120 --keys l --json > '${tmp}/viewer-leaves-key.json' && '${viewer}' --offscreen --frames 2 --size 160x120 --no-leaves --json > '${tmp}/viewer-leaves-off.json' && python3 -c \"import json,sys; on,key,off=[json.load(open('${tmp}/viewer-leaves-'+n+'.json')) for n in ('on','key','off')]; sys.exit(0 if on['leaves']==4*82 and on['posedFrames']==3 and key['leaves']==0 and off['leaves']==0 else 1)\"")
# The leaves' level of detail in the viewer (the render flags): off by default (all 82 drawn
# at 1.7 diagonals), thinned with --leaf-thinning, culled with their twigs by --cull.
treeremodel_cli_test(Viewer.LeafLOD SH
  "'${viewer}' --offscreen --frames 2 --size 160x120 --distance 32 --json > '${tmp}/viewer-lod-all.json' && '${viewer}' --offscreen --frames 2 --size 160x120 --distance 32 --leaf-thinning 0.8d --json > '${tmp}/viewer-lod-thin.json' && '${viewer}' --offscreen --frames 2 --size 160x120 --distance 32 --cull 3=1.7d --json > '${tmp}/viewer-lod-cull.json' && python3 -c \"import json,sys; a,t,c=[json.load(open('${tmp}/viewer-lod-'+n+'.json')) for n in ('all','thin','cull')]; print(a['leaves'],t['leaves'],c['leaves']); sys.exit(0 if a['leaves']==82 and 0<t['leaves']<82 and t['parameters']['leaf_thinning_start']>0 and a['parameters']['leaf_thinning_start']==0 and c['leaves']<82 else 1)\"")
# --still: the same viewer with its clock at 0 (the baseline of the animated frame rate in
# docs/benchmarks.md): one time for every frame, against the clock's four.
treeremodel_cli_test(Viewer.Still SH
  "'${viewer}' --offscreen --frames 4 --size 160x120 --still --json > '${tmp}/viewer-still.json' && '${viewer}' --offscreen --frames 4 --size 160x120 --json > '${tmp}/viewer-moving.json' && python3 -c \"import json,sys; s,m=[json.load(open('${tmp}/viewer-'+n+'.json')) for n in ('still','moving')]; print(s['distinctTimes'],s['posedFrames'],m['distinctTimes'],m['posedFrames']); sys.exit(0 if s['still'] and s['distinctTimes']==1 and s['leaves']==82 and abs(s['primitives']-m['primitives'])<0.05*m['primitives'] and not m['still'] and m['distinctTimes']==4 and m['posedFrames']==4 else 1)\"")
treeremodel_cli_test(Viewer.BadForestFails COMMAND tree-viewer --offscreen --frames 2 --forest 0
  WILL_FAIL)
treeremodel_cli_test(Viewer.BadFileFails COMMAND tree-viewer "${tmp}/no-such.obj" --offscreen --frames 2
  WILL_FAIL)
# A forest file (issue 18): a generated placement table of 5 copies of 2 trees, through the
# forest reader, remodeler, wind and forest mapper, framed whole; near, untessellated, as a
# directory, with a missing tree; a missing forest file and a forest with no tree fail.
set(check_viewer_forest "${CMAKE_CURRENT_SOURCE_DIR}/Python/check_viewer_forest.py")
set(vf "${tmp}/viewer-forest-file")
treeremodel_cli_test(Viewer.ForestFile SH
  "rm -rf '${vf}' && mkdir -p '${vf}' && cd '${vf}' && '${cli}' generate stand --forest 2 --instances 5 --levels 2 && '${viewer}' --forest stand/forest.csv --offscreen --frames 4 --size 200x150 --keys Up --image f.png --json > f.json && python3 '${check_viewer_forest}' f.json 4 5 2 0 on f.png && '${viewer}' --forest stand/forest.csv --offscreen --frames 3 --size 200x150 --distance 12 --json > near.json && python3 '${check_viewer_forest}' near.json 3 5 2 0 near && '${viewer}' --forest stand/forest.csv --offscreen --frames 2 --size 200x150 --no-tessellation --json > off.json && python3 '${check_viewer_forest}' off.json 2 5 2 0 off && '${viewer}' --forest stand --offscreen --frames 2 --size 200x150 --json > dir.json && python3 '${check_viewer_forest}' dir.json 2 2 2 0 on && printf 'file,x,y,z\\ngone.obj,0,0,0\\ntree-001.obj,9,0,0\\n' > stand/half.csv && '${viewer}' --forest stand/half.csv --offscreen --frames 2 --size 200x150 --json > half.json 2> half.err && python3 '${check_viewer_forest}' half.json 2 1 1 1 on && grep -q 'half.csv:2: no such tree file' half.err")
treeremodel_cli_test(Viewer.ForestFileFails SH
  "rm -rf '${vf}-bad' && mkdir -p '${vf}-bad' && cd '${vf}-bad' && if '${viewer}' --forest no-such.csv --offscreen --frames 2 2> err; then exit 1; fi; grep -q 'error: --forest no-such.csv: no such forest file' err && printf 'file,x,y,z\\ngone.obj,0,0,0\\n' > none.csv && if '${viewer}' --forest none.csv --offscreen --frames 2 --image none.png 2> err; then exit 1; fi; grep -q 'error: none.csv: .*none.csv:2: no such tree file' err && test ! -e none.png")
set_tests_properties(Viewer.ForestFile PROPERTIES TIMEOUT 120)
# A forest file's leaves (issue 18): drawn by the forest mapper, l hides them, --no-leaves
# leaves them out.
treeremodel_cli_test(Viewer.ForestLeaves SH
  "rm -rf '${vf}-leaves' && mkdir -p '${vf}-leaves' && cd '${vf}-leaves' && '${cli}' generate stand --forest 2 --instances 4 --levels 2 --leaves && '${viewer}' --forest stand/forest.csv --offscreen --frames 2 --size 160x120 --json > on.json && '${viewer}' --forest stand/forest.csv --offscreen --frames 3 --size 160x120 --keys l --json > key.json && '${viewer}' --forest stand/forest.csv --offscreen --frames 2 --size 160x120 --no-leaves --json > off.json && python3 -c \"import json,sys; on,key,off=[json.load(open(n+'.json')) for n in ('on','key','off')]; print(on['leaves'],key['leaves'],off['leaves']); sys.exit(0 if on['leaves']>0 and key['leaves']==0 and off['leaves']==0 else 1)\"")
set_tests_properties(Viewer.ForestLeaves PROPERTIES TIMEOUT 120)
# A failed tree of a forest is reported once (by the viewer, not again by the reader); a
# whole number is the grid's trees per row even where a file or directory of that name
# exists, which is then named as a path (./2, 2/forest.csv).
treeremodel_cli_test(Viewer.ForestFailedTreeOnce SH
  "rm -rf '${vf}-once' && mkdir -p '${vf}-once' && cd '${vf}-once' && '${cli}' generate stand --forest 1 --levels 2 && printf 'file,x,y,z\\ngone.obj,0,0,0\\ntree-000.obj,9,0,0\\n' > stand/half.csv && '${viewer}' --forest stand/half.csv --offscreen --frames 1 --size 80x60 > out 2> err && cat err && test \"$(grep -c 'half.csv:2: no such tree file' err)\" = 1")
treeremodel_cli_test(Viewer.ForestNumberIsGrid SH
  "rm -rf '${vf}-number' && mkdir -p '${vf}-number' && cd '${vf}-number' && '${cli}' generate 2 --forest 2 --instances 3 --levels 2 && touch 0 && if '${viewer}' --forest 0 --offscreen --frames 1 2> err; then exit 1; fi; grep -q 'error: --forest 0: the grid takes a whole number from 1 to 20' err && '${viewer}' --forest 2 --offscreen --frames 1 --size 80x60 --json > grid.json && '${viewer}' --forest ./2 --offscreen --frames 1 --size 80x60 --json > dir.json && '${viewer}' --forest 2/forest.csv --offscreen --frames 1 --size 80x60 --json > table.json && python3 -c \"import json,sys; g,d,t=[json.load(open(n+'.json')) for n in ('grid','dir','table')]; print(g['trees'],d.get('forest'),d['trees'],t['trees']); sys.exit(0 if 'forest' not in g and g['trees']==4 and d['forest']=='./2' and d['trees']==2 and t['trees']==3 else 1)\"")

# The viewer's forest follows the reader's split: three trees, or one with --no-split-trees,
# the same base triangles either way.
treeremodel_cli_test(Viewer.ForestNoSplitTrees SH
  "rm -rf '${vf}-split' && mkdir -p '${vf}-split' && cd '${vf}-split' && '${cli}' generate three.obj --trees 3 --branches 60 --levels 2 > /dev/null && printf 'three.obj\\n' > obj.list && '${viewer}' --forest obj.list --offscreen --frames 1 --size 80x60 --json > split.json && '${viewer}' --forest obj.list --no-split-trees --offscreen --frames 1 --size 80x60 --json > whole.json && python3 -c \"import json,sys; s,w=[json.load(open(n+'.json')) for n in ('split','whole')]; got=(s['trees'],s['sourceTrees'],w['trees'],w['sourceTrees']); print(got, s['baseTriangles'], w['baseTriangles']); sys.exit(0 if got==(3,3,1,1) and s['baseTriangles']==w['baseTriangles'] else 1)\"")

# glTF export (issue 17). Every kind of export goes through the Khronos glTF-Validator (npm
# gltf-validator, installed by scripts/install-deps.sh vtk into build-tools/): 0 errors and
# 0 warnings. Without Node or the validator the test is skipped (code 77), saying why.
find_program(NODE_EXECUTABLE node)
set(gltf_validator_modules "${PROJECT_SOURCE_DIR}/build-tools/node_modules")
set(validate_gltf "${CMAKE_CURRENT_SOURCE_DIR}/Tools/validate_gltf.js")
# treeremodel_gltf_validation(NAME SCRIPT PASS): SCRIPT writes the .glb/.gltf files into
# DIR (the shell variable d, emptied first); all of them are validated, PASS must match.
# One test per kind of tree, each a few seconds.
set(gltf_have_validator "{ [ -x '${NODE_EXECUTABLE}' ] && [ -f '${gltf_validator_modules}/gltf-validator/package.json' ]; }")
function (treeremodel_gltf_validation name script pass)
  set(dir "${tmp}/cli-gltf-${name}")
  treeremodel_cli_test(CLI.Export.Validator.${name} SH
    "if ! ${gltf_have_validator}; then echo 'no node or gltf-validator: run scripts/install-deps.sh vtk'; exit 77; fi; d='${dir}'; rm -rf \"\$d\" && mkdir -p \"\$d\" && ${script} && '${NODE_EXECUTABLE}' '${validate_gltf}' '${gltf_validator_modules}' \"\$d\"/*.gl*"
    PASS "${pass}")
  set_tests_properties(CLI.Export.Validator.${name} PROPERTIES SKIP_RETURN_CODE 77)
endfunction ()
# The sample tree (with its leaves): still, in the wind (JSON), looped from its .vtp and
# remodel --leaves' .vtp, merged,
# bare (--no-leaves), with the baked bark normal map.
treeremodel_gltf_validation(Sample
  "'${cli}' remodel '${sample}' --mesh \"\$d/sample.vtp\" --leaves \"\$d/leaves.vtp\" && '${cli}' export '${sample}' \"\$d/a-still.glb\" | grep -q '^leaves: ' && '${cli}' export '${sample}' \"\$d/b-wind.gltf\" --wind 1.5 --seconds 2 --fps 12 && '${cli}' export \"\$d/sample.vtp\" \"\$d/c-loop.glb\" --leaves \"\$d/leaves.vtp\" --wind 1 --seconds 1 --loop && '${cli}' export '${sample}' \"\$d/d-merged.glb\" --max-joints 64 --seconds 1 && '${cli}' export '${sample}' \"\$d/e-bare.glb\" --no-leaves --seconds 1 && '${cli}' export '${sample}' \"\$d/f-normal-map.glb\" --normal-map --seconds 1"
  "a-still.glb: 0 errors, 0 warnings.*2 draw calls, 2 materials.*c-loop.glb: 0 errors, 0 warnings.*1 animations.*2 draw calls.*e-bare.glb: 0 errors, 0 warnings.*1 draw calls.*f-normal-map.glb: 0 errors, 0 warnings.*textures: true.*VALIDATION PASSED: 6 files")
# A generated tree with leaves (generate --leaves): still, with a clip, and merged with a clip.
treeremodel_gltf_validation(GeneratedLeaves
  "'${cli}' generate \"\$d/gen.obj\" --branches 120 --levels 3 --leaves --seed 3 > /dev/null && '${cli}' export \"\$d/gen.obj\" \"\$d/a-still.glb\" | grep -q '^leaves: ' && '${cli}' export \"\$d/gen.obj\" \"\$d/b-wind.glb\" --wind 2 --seconds 1 && '${cli}' export \"\$d/gen.obj\" \"\$d/c-merged.gltf\" --max-joints 24 --seconds 1"
  "a-still.glb: 0 errors, 0 warnings.*0 animations.*2 draw calls.*b-wind.glb: 0 errors, 0 warnings.*1 animations.*2 draw calls.*c-merged.gltf: 0 errors, 0 warnings.*1 animations.*2 draw calls.*VALIDATION PASSED: 3 files")
# The sample tree with a leaf image (its tree.mtl's material `leaf` given a map_Kd with alpha):
# the leaves' alpha-masked texture, in the wind.
treeremodel_gltf_validation(LeafTexture
  "cp '${sample}' \"\$d/tree.obj\" && printf 'newmtl bark\\nKd 0.5 0.4 0.3\\nnewmtl leaf\\nmap_Kd leaf.png\\n' > \"\$d/tree.mtl\" && python3 '${CMAKE_CURRENT_SOURCE_DIR}/Tools/write_test_png.py' \"\$d/leaf.png\" 16 32 && '${cli}' export \"\$d/tree.obj\" \"\$d/a-textured.glb\" --seconds 1 | grep -q '^leaves: .*textured'"
  "a-textured.glb: 0 errors, 0 warnings.*2 draw calls, 2 materials, textures: true.*VALIDATION PASSED: 1 files")
# A QSM (no leaves), still and in the wind.
treeremodel_gltf_validation(QSM
  "'${cli}' generate \"\$d/qsm.txt\" --qsm treeqsm --branches 80 --oddities > /dev/null && '${cli}' export \"\$d/qsm.txt\" \"\$d/a-still.glb\" && '${cli}' export \"\$d/qsm.txt\" \"\$d/b-wind.glb\" --seconds 1 --fps 10"
  "a-still.glb: 0 errors, 0 warnings.*0 animations.*b-wind.glb: 0 errors, 0 warnings.*1 animations.*VALIDATION PASSED: 2 files")
# The CPU refinement: --level still and with a clip, --distance with a clip (JSON), and a
# level with the normal map.
treeremodel_gltf_validation(Levels
  "'${cli}' remodel '${sample}' --mesh \"\$d/sample.vtp\" && '${cli}' export '${sample}' \"\$d/a-level4.glb\" --level 4 && '${cli}' export \"\$d/sample.vtp\" \"\$d/b-level16-wind.glb\" --level 16 --seconds 1 && '${cli}' export '${sample}' \"\$d/c-distance.gltf\" --distance 12 --seconds 1 && '${cli}' export '${sample}' \"\$d/d-level8-normal-map.glb\" --level 8 --normal-map"
  "a-level4.glb: 0 errors, 0 warnings.*0 animations.*b-level16-wind.glb: 0 errors, 0 warnings.*1 animations.*c-distance.gltf: 0 errors, 0 warnings.*1 animations.*d-level8-normal-map.glb: 0 errors, 0 warnings.*textures: true.*VALIDATION PASSED: 4 files")
# A forest (issue 18): a placement table of 2 sources x 3 trees, still; its directory with a
# clip (JSON); a table with a missing file, whose tree is skipped and named.
treeremodel_gltf_validation(Forest
  "'${cli}' generate \"\$d/stand\" --forest 2 --instances 6 --levels 2 --leaves > /dev/null && '${cli}' export \"\$d/stand/forest.csv\" \"\$d/a-forest.glb\" | grep -q '^forest: *6 of 6 trees, 2 meshes' && '${cli}' export \"\$d/stand\" \"\$d/b-forest-wind.gltf\" --seconds 1 --fps 8 --normal-map && printf 'file,x,y,z\\ngone.obj,0,0,0\\ntree-000.obj,9,0,0\\n' > \"\$d/stand/half.csv\" && '${cli}' export \"\$d/stand/half.csv\" \"\$d/c-half.glb\" --seconds 1 2> \"\$d/err\" | grep -q '^forest: *1 of 2 trees' && grep -q 'half.csv:2: no such tree file' \"\$d/err\" && grep -q 'Skipped 1 failed tree of the forest (no partition): gone' \"\$d/err\""
  "a-forest.glb: 0 errors, 0 warnings.*0 animations, skins: true.*b-forest-wind.gltf: 0 errors, 0 warnings.*1 animations.*textures: true.*c-half.glb: 0 errors, 0 warnings.*1 animations.*VALIDATION PASSED: 3 files")
# A stand without leaves shares its meshes too (the instances of a source share one empty leaf
# block); no validator needed.
treeremodel_cli_test(CLI.Export.ForestWithoutLeavesSharesMeshes SH
  "rm -rf '${tmp}/cli-gltf-bare-stand' && mkdir -p '${tmp}/cli-gltf-bare-stand' && cd '${tmp}/cli-gltf-bare-stand' && '${cli}' generate stand --forest 2 --instances 6 --levels 2 > /dev/null && '${cli}' export stand/forest.csv stand.glb | grep -q '^forest: *6 of 6 trees, 2 meshes'")
# A forest's CPU refinement (export FOREST --level N | --distance D): the level refines every
# source mesh as its tree alone is refined (one mesh for all seven instances), more with a
# higher level; the distance refines each tree as seen from D world units, one mesh per source
# and scale (the table's five scales), the tree at scale 1 as the tree alone; --leaves FILE is
# refused for a forest, writing nothing.
set(flevels "${tmp}/cli-gltf-forest-levels")
set(gltf_mesh_triangles "python3 -c \"import json,sys; f=json.load(open(sys.argv[1])); a=f['accessors']; n={x['name']:x.get('mesh') for x in f['nodes']}; print(a[f['meshes'][n[sys.argv[2]]]['primitives'][0]['indices']]['count']//3)\"")
treeremodel_cli_test(CLI.Export.ForestLevelAndDistance SH
  "rm -rf '${flevels}' && mkdir -p '${flevels}' && cd '${flevels}' && '${cli}' generate stand --forest 1 --instances 7 --levels 2 --leaves > /dev/null && tri() { sed -n 's/^triangles: *\\([0-9]*\\).*/\\1/p' \"\$1\"; } && '${cli}' export stand/forest.csv base.glb > base.out && grep -q '^forest: *7 of 7 trees, 1 meshes' base.out && '${cli}' export stand/forest.csv l4.glb --level 4 > l4.out && grep -q '^forest: *7 of 7 trees, 1 meshes' l4.out && grep -q \"refined from \$(tri base.out))\" l4.out && '${cli}' export stand/forest.csv l16.glb --level 16 > l16.out && '${cli}' export stand/tree-000.obj one4.glb --level 4 > one4.out && echo \"triangles: base \$(tri base.out), level 4 \$(tri l4.out) (alone \$(tri one4.out)), level 16 \$(tri l16.out)\" && test \$(tri l4.out) -gt \$(tri base.out) && test \$(tri l16.out) -gt \$(tri l4.out) && test \$(tri l4.out) = \$(tri one4.out) && '${cli}' export stand/forest.csv d.gltf --distance 12 > d.out && grep -q '^forest: *7 of 7 trees, 5 meshes' d.out && '${cli}' export stand/tree-000.obj one-d.glb --distance 12 > one-d.out && echo \"distance 12: scale 1 \$(${gltf_mesh_triangles} d.gltf 'tree-000#3 mesh'), alone \$(tri one-d.out)\" && test \$(${gltf_mesh_triangles} d.gltf 'tree-000#3 mesh') = \$(tri one-d.out) && if '${cli}' export stand/forest.csv x.glb --leaves l.vtp 2> err; then exit 1; fi; grep -q 'is for one remodelled .vtp, not a forest' err && test ! -e x.glb && test -z \"\$(ls -A | grep tree-remodel)\"")
# The same through the validator: a level, a level with a clip and the normal map, a distance
# with a clip.
treeremodel_gltf_validation(ForestLevels
  "'${cli}' generate \"\$d/stand\" --forest 2 --instances 6 --levels 2 --leaves > /dev/null && '${cli}' export \"\$d/stand/forest.csv\" \"\$d/a-level4.glb\" --level 4 | grep -q '^forest: *6 of 6 trees, 2 meshes' && '${cli}' export \"\$d/stand/forest.csv\" \"\$d/b-level8-wind-normal-map.glb\" --level 8 --seconds 1 --fps 8 --normal-map && '${cli}' export \"\$d/stand\" \"\$d/c-distance-wind.gltf\" --distance 12 --seconds 1 --fps 8 | grep -q '^forest: *2 of 2 trees, 2 meshes'"
  "a-level4.glb: 0 errors, 0 warnings.*0 animations, skins: true.*b-level8-wind-normal-map.glb: 0 errors, 0 warnings.*1 animations.*textures: true.*c-distance-wind.gltf: 0 errors, 0 warnings.*1 animations.*VALIDATION PASSED: 3 files")
# The ParaView writer proxy, checked without ParaView: well-formed (xmllint where there is
# one) and consistent with vtkTreeGLTFWriter's Set methods, defaults and ranges. The
# pvbatch SaveData test is ParaView.GLTFWriter (Testing/Python).
treeremodel_cli_test(ParaView.WriterProxyMatchesTheWriter SH
  "if command -v xmllint > /dev/null; then xmllint --noout '${PROJECT_SOURCE_DIR}/ParaView/TreeRemodel.xml' || exit 1; fi; python3 '${CMAKE_CURRENT_SOURCE_DIR}/Tools/check_writer_proxy.py' '${PROJECT_SOURCE_DIR}/ParaView/TreeRemodel.xml' '${PROJECT_SOURCE_DIR}/Filters/vtkTreeGLTFWriter.h'"
  PASS "WRITER PROXY CONSISTENT")
treeremodel_cli_test(CLI.Export.ReportsTheMergeCost COMMAND tree-remodel export "${sample}"
  "${tmp}/cli-gltf-merge.glb" --max-joints 100 --wind 1 --seconds 1
  PASS "merged: +[0-9]+ branches into their parents; largest vertex displacement 0 in the rest pose, [0-9.e-]+ over the clip")
# Bad input: clear error naming the file, non-zero exit, no output and no temporary left.
set(gb "${tmp}/cli-gltf-bad")
treeremodel_cli_test(CLI.Export.UnwritablePathFails SH
  "rm -rf '${gb}' && mkdir -p '${gb}' && if '${cli}' export '${sample}' '${gb}/no-dir/t.glb' 2> '${gb}/err'; then exit 1; fi; grep -q 'error: .*no-dir/t.glb' '${gb}/err' && test -z \"\$(ls -A '${gb}' | grep -v err)\"")
treeremodel_cli_test(CLI.Export.VtpWithoutBonesIsRefused SH
  "rm -rf '${gb}-vtp' && mkdir -p '${gb}-vtp' && '${cli}' remodel '${sample}' --skeleton '${gb}-vtp/skeleton.vtp' && if '${cli}' export '${gb}-vtp/skeleton.vtp' '${gb}-vtp/t.glb' 2> '${gb}-vtp/err'; then exit 1; fi; grep -q 'error: .*skeleton.vtp is not a remodelled mesh' '${gb}-vtp/err' && test ! -e '${gb}-vtp/t.glb' && test -z \"\$(ls -A '${gb}-vtp' | grep tree-remodel)\"")
treeremodel_cli_test(CLI.Export.ImpossibleMaxJointsFails SH
  "rm -rf '${gb}-joints' && mkdir -p '${gb}-joints' && if '${cli}' export '${sample}' '${gb}-joints/t.glb' --max-joints 2 2> '${gb}-joints/err'; then exit 1; fi; grep -q 'error: .*sample-tree.obj: .*at most 2 joints asked' '${gb}-joints/err' && test -z \"\$(ls -A '${gb}-joints' | grep -v err)\"")
treeremodel_cli_test(CLI.Export.BadExtensionFails COMMAND tree-remodel export "${sample}"
  "${tmp}/cli-gltf.obj" WILL_FAIL)
treeremodel_cli_test(CLI.Export.BadLevelFails COMMAND tree-remodel export "${sample}"
  "${tmp}/cli-gltf-level.glb" --level 0 PASS "--level needs a tessellation level from 1 to 64")

# Rendering regression tests: vtkRegressionTestImage against Testing/Data/Baseline.
# They need an OpenGL context: the suite runs under scripts/run-headless.sh.
set(rendering_tests
  TestBaseMeshRendering.cxx
  TestTreeForestBadScale.cxx
  TestTreeForestGroupCache.cxx
  TestTreeForestLeaves.cxx
  TestTreeForestLOD.cxx
  TestTreeForestMapper.cxx
  TestTreeForestMatchesActors.cxx
  TestTreeAnimationMatchesCPU.cxx
  TestTreeAnimationPosed.cxx
  TestTreeAnimationRestPose.cxx
  TestTreeAnimationUploads.cxx
  TestTreeTessellationFallback.cxx
  TestTreeTessellationFar.cxx
  TestTreeTessellationInvalidInput.cxx
  TestTreeTessellationJunction.cxx
  TestTreeTessellationMiddle.cxx
  TestTreeTessellationNear.cxx
  TestTreeTessellationPrimitives.cxx
  TestTreeTessellationScale.cxx
  TestTreeRefinementMatchesGPU.cxx
  TestTreeLeafMapper.cxx
  TestTreeLeafLOD.cxx
  TestTreeLeavesNear.cxx
  TestTreeLeavesMiddle.cxx
  TestTreeLeavesFar.cxx
  TestTreeLeavesWind.cxx
  TestTreeLeavesWindLater.cxx
  TestTreeLeavesSharedPose.cxx
  TestTreeAnimationPosedLevels.cxx
  TestTreeAnimationPosedUploads.cxx
  TestTreeLeavesPosedUploads.cxx
  TestTreeTessellationShaderSources.cxx)
create_test_sourcelist(rendering_sources TreeRemodelRenderingTests.cxx ${rendering_tests})
list(TRANSFORM rendering_tests PREPEND "Rendering/")
add_executable(TreeRemodelRenderingTests TreeRemodelRenderingTests.cxx ${rendering_tests})
target_include_directories(TreeRemodelRenderingTests PRIVATE
  "${PROJECT_SOURCE_DIR}/Examples/tree-remodel" # TreeRenderTiming.h, shared with the CLI
  "${PROJECT_SOURCE_DIR}/Rendering") # TreeTessellationProgram.h (shader sources test)
target_link_libraries(TreeRemodelRenderingTests PRIVATE
  TreeRemodel::Filters TreeRemodel::Rendering VTK::CommonCore VTK::RenderingCore
  VTK::RenderingOpenGL2 VTK::InteractionStyle VTK::TestingRendering
  TreeRemodelCore) # TestTreeLeafLOD: treeremodel::LeafCardScale, the mapper's sums on the CPU
vtk_module_autoinit(TARGETS TreeRemodelRenderingTests
  MODULES TreeRemodel::Filters TreeRemodel::Rendering VTK::RenderingOpenGL2
    VTK::InteractionStyle)
foreach (test IN ITEMS TestBaseMeshRendering TestTreeTessellationFar TestTreeTessellationMiddle
    TestTreeTessellationNear TestTreeTessellationJunction TestTreeAnimationPosed
    TestTreeLeavesNear TestTreeLeavesMiddle TestTreeLeavesFar TestTreeLeavesWind
    TestTreeLeavesWindLater)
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
# The sample tree at 2^66 and 2^-50 times its size (written to the temporary folder).
add_test(NAME Rendering.TestTreeTessellationScale
  COMMAND TreeRemodelRenderingTests TestTreeTessellationScale
    -D "${TREEREMODEL_TEST_DATA}" -T "${TREEREMODEL_TEST_TEMP}")
# Counting tests: no image.
foreach (test IN ITEMS TestTreeTessellationFallback TestTreeTessellationPrimitives
    TestTreeRefinementMatchesGPU TestTreeAnimationMatchesCPU TestTreeAnimationUploads
    TestTreeLeafMapper TestTreeLeafLOD TestTreeLeavesSharedPose TestTreeAnimationPosedLevels
    TestTreeAnimationPosedUploads TestTreeLeavesPosedUploads TestTreeTessellationShaderSources)
  add_test(NAME Rendering.${test}
    COMMAND TreeRemodelRenderingTests ${test} -D "${TREEREMODEL_TEST_DATA}")
endforeach ()
# Forests (issue 18): vtkTreeForestMapper's image, its match with one mapper per tree,
# its per-instance level of detail, its grouping once per change of the forest, and the
# placements it refuses.
add_test(NAME Rendering.TestTreeForestMapper
  COMMAND TreeRemodelRenderingTests TestTreeForestMapper
    -D "${TREEREMODEL_TEST_DATA}"
    -V "${TREEREMODEL_TEST_DATA}/Baseline/TestTreeForestMapper.png"
    -T "${TREEREMODEL_TEST_TEMP}")
foreach (test IN ITEMS TestTreeForestMatchesActors TestTreeForestLOD TestTreeForestGroupCache
    TestTreeForestBadScale TestTreeForestLeaves)
  add_test(NAME Rendering.${test}
    COMMAND TreeRemodelRenderingTests ${test} -D "${TREEREMODEL_TEST_DATA}" -T "${TREEREMODEL_TEST_TEMP}")
endforeach ()
# A hostile remodelled tree (issue 14): not drawn, the error reported once, no crash.
add_test(NAME Rendering.TestTreeTessellationInvalidInput
  COMMAND TreeRemodelRenderingTests TestTreeTessellationInvalidInput -D "${TREEREMODEL_TEST_DATA}")
