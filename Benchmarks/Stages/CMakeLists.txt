# Benchmarks of one stage each (plain C++ cores), never run by ctest; BENCHMARKS.md has their tables.

# voxeltet-bench-clustering: the clustering table of the paper's three sphere cases.
add_executable(voxeltet-bench-clustering BenchClustering.cxx)
target_link_libraries(voxeltet-bench-clustering PRIVATE voxeltet_core)
target_compile_options(voxeltet-bench-clustering PRIVATE ${voxeltet_warnings})

# voxeltet-bench-dual: meshing time and raw-mesh quality of the dual on the paper's three cases.
add_executable(voxeltet-bench-dual BenchDual.cxx)
target_link_libraries(voxeltet-bench-dual PRIVATE voxeltet_core)
target_compile_options(voxeltet-bench-dual PRIVATE ${voxeltet_warnings})

# voxeltet-bench-density: time and peak memory (VmHWM) of the density core at 100^3 and 200^3.
add_executable(voxeltet-bench-density BenchDensity.cxx)
target_link_libraries(voxeltet-bench-density PRIVATE voxeltet_core)
# ... and of vtkVoxelMedialAxisDensity through the pipeline (the adapter's own cost).
target_link_libraries(voxeltet-bench-density PRIVATE VoxelTet::Filters VTK::CommonCore
  VTK::CommonDataModel VTK::CommonExecutionModel)
target_compile_options(voxeltet-bench-density PRIVATE ${voxeltet_warnings})

# voxeltet-bench-flips: flip optimiser times and before/after quality tables.
add_executable(voxeltet-bench-flips BenchFlips.cxx)
target_link_libraries(voxeltet-bench-flips PRIVATE voxeltet_test_fixtures) # SampleMeshes
target_compile_options(voxeltet-bench-flips PRIVATE ${voxeltet_warnings})
