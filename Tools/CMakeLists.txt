# voxeltet: the command-line mesher; voxeltet-volumes: writes the synthetic volumes as .vti.
add_executable(voxeltet voxeltet.cxx
  CommandLine.cxx
  DICOMSeries.cxx
  GmshWriter.cxx
  MeditWriter.cxx
  MeshReport.cxx
  MeshSurfaces.cxx
  Observers.cxx
  RawVolume.cxx
  VolumeIO.cxx)
target_link_libraries(voxeltet PRIVATE VoxelTet::Filters voxeltet_core
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML VTK::IOImage
  VTK::IOLegacy VTK::zlib)
# Exodus II output when ParaView's VTK has the writer (Debian's does).
if (TARGET VTK::IOExodus)
  # VTK::netcdf and VTK::hdf5 name the targets of libnetcdf-dev / libhdf5-dev, which ParaView
  # does not depend on: stub them (GLOBAL, as VTK's targets are checked from the top). The
  # shared libraries are found at run time through libvtkexodusII's own dependencies.
  foreach (voxeltet_stub IN ITEMS NetCDF::NetCDF hdf5::hdf5 hdf5::hdf5_hl)
    if (NOT TARGET ${voxeltet_stub})
      add_library(${voxeltet_stub} INTERFACE IMPORTED GLOBAL)
    endif ()
  endforeach ()
  target_link_libraries(voxeltet PRIVATE VTK::IOExodus)
  target_compile_definitions(voxeltet PRIVATE VOXELTET_HAS_EXODUS)
endif ()
target_include_directories(voxeltet PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_compile_options(voxeltet PRIVATE ${voxeltet_warnings})
set_target_properties(voxeltet PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS voxeltet RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

add_executable(voxeltet-volumes MakeVolumes.cxx)
target_link_libraries(voxeltet-volumes PRIVATE voxeltet_core VTK::CommonCore VTK::CommonDataModel
  VTK::IOXML)
target_compile_options(voxeltet-volumes PRIVATE ${voxeltet_warnings})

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
target_link_libraries(voxeltet-bench-flips PRIVATE voxeltet_core)
target_compile_options(voxeltet-bench-flips PRIVATE ${voxeltet_warnings})

# The benchmark against CGAL and TetGen (issue 7): Tools/benchmark.sh runs it.
add_subdirectory(Benchmark)
