# Tests of the VTK filters through their public API (bad input, arrays, geometry, progress).
function(voxeltet_filter_test name)
  add_executable(${name} ${name}.cxx)
  target_link_libraries(${name} PRIVATE VoxelTet::Filters voxeltet_core GTest::gtest_main
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/Filters" "${PROJECT_SOURCE_DIR}/Testing/Common")
  target_compile_definitions(${name} PRIVATE VOXELTET_PLUGIN_DIR="${PROJECT_SOURCE_DIR}/Plugin")
  target_compile_options(${name} PRIVATE ${voxeltet_warnings})
  gtest_discover_tests(${name} PROPERTIES LABELS filters DISCOVERY_TIMEOUT 60)
endfunction()

voxeltet_filter_test(TestDiscreteCVDClustering)
voxeltet_filter_test(TestTetFlipOptimizer)
target_link_libraries(TestTetFlipOptimizer PRIVATE voxeltet_test_fixtures) # SampleMeshes
voxeltet_filter_test(TestVoxelMedialAxisDensity)
voxeltet_filter_test(TestExactLabels)
voxeltet_filter_test(TestGreyIsoFit)
