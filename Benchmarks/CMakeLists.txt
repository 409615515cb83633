# The benchmark (issue 7): the CGAL and TetGen peers, the mesh measures, the FEM solve and the
# driver voxeltet-benchmark. Run by Benchmarks/benchmark.sh, never by ctest (only TestFemPoisson is).
if (NOT TARGET Eigen3::Eigen) # found here unless a parent folder already did
  find_package(Eigen3 3.3 REQUIRED NO_MODULE)
  # Global so that Testing/Core can link the measures library, whose link interface names it.
  set_target_properties(Eigen3::Eigen PROPERTIES IMPORTED_GLOBAL TRUE)
endif ()

# Plain C++ measures (no VTK): linked by the driver and by Testing/Core/TestFemPoisson.
add_library(voxeltet_benchmark STATIC
  FemPoisson.cxx
  MeshMeasures.cxx
  SurfaceAccuracy.cxx)
target_include_directories(voxeltet_benchmark PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(voxeltet_benchmark PUBLIC voxeltet_test_fixtures PRIVATE Eigen3::Eigen)
target_compile_options(voxeltet_benchmark PRIVATE ${voxeltet_warnings})

# Volumes, .vtu files (through Adapters/MeshAdapter) and the RESULT protocol.
add_library(voxeltet_benchmark_io STATIC
  BenchmarkIO.cxx)
target_include_directories(voxeltet_benchmark_io PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}"
  PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_link_libraries(voxeltet_benchmark_io PUBLIC voxeltet_core
  PRIVATE VoxelTet::Filters VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_options(voxeltet_benchmark_io PRIVATE ${voxeltet_warnings})

add_executable(voxeltet-peer-cgal CGALMesher.cxx)
target_link_libraries(voxeltet-peer-cgal PRIVATE voxeltet_benchmark_io CGAL::CGAL)
target_compile_options(voxeltet-peer-cgal PRIVATE ${voxeltet_warnings})

add_executable(voxeltet-peer-tetgen TetGenPeer.cxx)
target_link_libraries(voxeltet-peer-tetgen PRIVATE voxeltet_benchmark_io VTK::CommonCore
  VTK::CommonDataModel VTK::FiltersCore VTK::FiltersGeneral)
target_compile_options(voxeltet-peer-tetgen PRIVATE ${voxeltet_warnings})

# RealData.cxx: the real images read by the CLI's readers (Tools/: voxeltet_volume_io), the
# generated CT-like volume (CTLikeVolume.cxx), the image agreement and the histograms.
add_library(voxeltet_benchmark_realdata STATIC CTLikeVolume.cxx RealData.cxx)
target_include_directories(voxeltet_benchmark_realdata PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}")
target_link_libraries(voxeltet_benchmark_realdata PUBLIC voxeltet_benchmark voxeltet_benchmark_io
  voxeltet_volume_io PRIVATE VTK::CommonCore VTK::CommonDataModel VTK::IOXML)
target_compile_options(voxeltet_benchmark_realdata PRIVATE ${voxeltet_warnings})
add_executable(voxeltet-benchmark RunBenchmark.cxx)
target_link_libraries(voxeltet-benchmark PRIVATE voxeltet_benchmark_realdata)
# The real-data cases run the installed CLI: build it with the driver.
add_dependencies(voxeltet-benchmark voxeltet)
target_compile_options(voxeltet-benchmark PRIVATE ${voxeltet_warnings})

# VoxelTet's four cores chained through their public APIs, each stage timed.
add_executable(voxeltet-bench-pipeline VoxelTetRunner.cxx)
target_link_libraries(voxeltet-bench-pipeline PRIVATE voxeltet_benchmark_io)
target_compile_options(voxeltet-bench-pipeline PRIVATE ${voxeltet_warnings})

# One stage at a time: clustering, density, dual, flips.
add_subdirectory(Stages)

# The sub-voxel surface benchmark (issue 13): VoxelTet with and without the surface fit and CGAL
# on shapes with an exact surface.
add_executable(voxeltet-bench-surface SurfaceBenchmark.cxx ClosedSurfaces.cxx)
target_link_libraries(voxeltet-bench-surface PRIVATE voxeltet_benchmark voxeltet_benchmark_io
  VTK::CommonDataModel VTK::FiltersCore VTK::IOXML)
target_compile_options(voxeltet-bench-surface PRIVATE ${voxeltet_warnings})
