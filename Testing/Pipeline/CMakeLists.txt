# The four filters chained on Data/ samples and synthetic volumes; every mesh is validated.
function(voxeltet_pipeline_test name)
  add_executable(${name} ${name}.cxx)
  target_link_libraries(${name} PRIVATE VoxelTet::Filters voxeltet_core GTest::gtest_main
    VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML)
  target_include_directories(${name} PRIVATE "${PROJECT_SOURCE_DIR}/Filters" "${PROJECT_SOURCE_DIR}/Testing/Common")
  target_compile_definitions(${name} PRIVATE VOXELTET_DATA_DIR="${PROJECT_SOURCE_DIR}/Data")
  target_compile_options(${name} PRIVATE ${voxeltet_warnings})
  gtest_discover_tests(${name} PROPERTIES LABELS pipeline DISCOVERY_TIMEOUT 60)
endfunction()
voxeltet_pipeline_test(TestClusterToMesh)
target_link_libraries(TestClusterToMesh PRIVATE voxeltet_test_fixtures) # HausdorffToSphere
voxeltet_pipeline_test(TestFullPipeline)
voxeltet_pipeline_test(TestOptimizeMesh)
voxeltet_pipeline_test(TestCropToDomain)
