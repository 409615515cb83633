# What the tests share, never installed: TestHelpers.h; the fixture library
# voxeltet_test_fixtures (SampleMeshes: tet meshes for the Flips tests; SphereDistance: the
# exact-sphere Hausdorff distance of the synthetic sphere), which the benchmarks link as well
# (Benchmarks/ -> Testing/Common -> voxeltet_core, never a test -> Benchmarks/); and
# voxeltet-volumes, which writes one of the synthetic volumes
# (Filters/Core/Common/SyntheticVolumes) as .vti for the Python tests. Added by the top level
# when BUILD_TESTING or VOXELTET_BUILD_BENCHMARKS is on.
add_library(voxeltet_test_fixtures STATIC
  SampleMeshes.cxx
  SphereDistance.cxx)
target_include_directories(voxeltet_test_fixtures PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(voxeltet_test_fixtures PUBLIC voxeltet_core)
target_compile_options(voxeltet_test_fixtures PRIVATE ${voxeltet_warnings})

add_executable(voxeltet-volumes MakeVolumes.cxx)
target_link_libraries(voxeltet-volumes PRIVATE voxeltet_core VTK::CommonCore VTK::CommonDataModel
  VTK::IOXML)
target_compile_options(voxeltet-volumes PRIVATE ${voxeltet_warnings})
