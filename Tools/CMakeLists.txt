# voxeltet: the command-line mesher, the one program installed. The benchmarks and peers are in
# Benchmarks/, the test volume writer voxeltet-volumes in Testing/Common/.
# The volume readers (VolumeIO.h: .vti, MetaImage, NRRD, NIfTI, INR, DICOM, legacy .vtk), a
# library of their own so that Benchmarks/ reads the real images exactly as the tool does.
add_library(voxeltet_volume_io STATIC
  DICOMSeries.cxx
  InrHeader.cxx
  MetaImageHeader.cxx
  NrrdHeader.cxx
  RawVolume.cxx
  RawVolumeFormats.cxx
  VolumeIO.cxx)
target_include_directories(voxeltet_volume_io PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}"
  PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_link_libraries(voxeltet_volume_io PUBLIC voxeltet_core VTK::CommonCore
  VTK::CommonDataModel PRIVATE VoxelTet::Filters VTK::IOXML VTK::IOImage VTK::IOLegacy VTK::zlib)
target_compile_options(voxeltet_volume_io PRIVATE ${voxeltet_warnings})

add_executable(voxeltet voxeltet.cxx
  CliOptions.cxx
  CommandLine.cxx
  GmshWriter.cxx
  MeditWriter.cxx
  MeshOutput.cxx
  MeshReport.cxx
  MeshSurfaces.cxx
  Observers.cxx)
target_link_libraries(voxeltet PRIVATE voxeltet_volume_io VoxelTet::Filters voxeltet_core
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML VTK::IOImage
  VTK::IOLegacy VTK::zlib)
# Exodus II output when ParaView's VTK has the exodusII library (Debian's does).
if (TARGET VTK::exodusII)
  # VTK::netcdf and VTK::hdf5 name the targets of libnetcdf-dev / libhdf5-dev, which ParaView
  # does not depend on: stub them (GLOBAL, as VTK's targets are checked from the top). The
  # shared libraries are found at run time through libvtkexodusII's own dependencies.
  foreach (voxeltet_stub IN ITEMS NetCDF::NetCDF hdf5::hdf5 hdf5::hdf5_hl)
    if (NOT TARGET ${voxeltet_stub})
      add_library(${voxeltet_stub} INTERFACE IMPORTED GLOBAL)
    endif ()
  endforeach ()
endif ()
# The Exodus and XDMF writers are a module of their own, libvoxeltet_writers (WriterModule.h),
# which the tool loads only to write those formats: their libraries stay out of the other runs.
add_library(voxeltet_writers MODULE WriterModuleExports.cxx MeshSurfaces.cxx)
target_include_directories(voxeltet_writers PRIVATE "${PROJECT_SOURCE_DIR}/Filters"
  "${PROJECT_SOURCE_DIR}/Filters/Core")
target_compile_options(voxeltet_writers PRIVATE ${voxeltet_warnings})
target_link_options(voxeltet_writers PRIVATE "LINKER:--no-undefined")
set(voxeltet_has_writers OFF)
# The Exodus writer calls VTK's exodusII library (blocks, side sets, node sets with names), whose
# header includes netcdf.h: libnetcdf-dev (Tools/install-deps.sh) must be there.
find_path(VOXELTET_NETCDF_INCLUDE_DIR netcdf.h)
if (TARGET VTK::exodusII AND VOXELTET_NETCDF_INCLUDE_DIR)
  target_sources(voxeltet_writers PRIVATE ExodusWriter.cxx)
  target_include_directories(voxeltet_writers PRIVATE "${VOXELTET_NETCDF_INCLUDE_DIR}")
  target_link_libraries(voxeltet_writers PRIVATE VTK::exodusII)
  target_compile_definitions(voxeltet_writers PRIVATE VOXELTET_HAS_EXODUS)
  target_compile_definitions(voxeltet PRIVATE VOXELTET_HAS_EXODUS)
  set(voxeltet_has_writers ON)
else ()
  message(STATUS "VoxelTet: no Exodus output (needs VTK::exodusII and netcdf.h from libnetcdf-dev)")
endif ()
# XDMF + HDF5 output (the mesh format DOLFINx reads natively) with the serial HDF5 C library
# of libhdf5-dev (a dependency of libnetcdf-dev).
find_path(VOXELTET_HDF5_INCLUDE_DIR hdf5.h PATH_SUFFIXES hdf5/serial)
find_library(VOXELTET_HDF5_LIBRARY NAMES hdf5_serial hdf5)
if (VOXELTET_HDF5_INCLUDE_DIR AND VOXELTET_HDF5_LIBRARY)
  target_sources(voxeltet_writers PRIVATE XdmfWriter.cxx)
  target_include_directories(voxeltet_writers PRIVATE "${VOXELTET_HDF5_INCLUDE_DIR}")
  target_link_libraries(voxeltet_writers PRIVATE "${VOXELTET_HDF5_LIBRARY}")
  target_compile_definitions(voxeltet_writers PRIVATE VOXELTET_HAS_XDMF)
  target_compile_definitions(voxeltet PRIVATE VOXELTET_HAS_XDMF)
  set(voxeltet_has_writers ON)
else ()
  message(STATUS "VoxelTet: no XDMF output (needs hdf5.h and libhdf5 from libhdf5-dev)")
endif ()
if (voxeltet_has_writers)
  # The module's path relative to the tool's folder, the same in the build and install trees.
  file(RELATIVE_PATH voxeltet_writers_dir "/${CMAKE_INSTALL_BINDIR}" "/${CMAKE_INSTALL_LIBDIR}")
  target_sources(voxeltet PRIVATE WriterModule.cxx)
  target_link_libraries(voxeltet PRIVATE ${CMAKE_DL_LIBS})
  target_compile_definitions(voxeltet PRIVATE
    VOXELTET_WRITERS_MODULE="${voxeltet_writers_dir}/$<TARGET_FILE_NAME:voxeltet_writers>")
  add_dependencies(voxeltet voxeltet_writers)
  install(TARGETS voxeltet_writers LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}")
endif ()
target_include_directories(voxeltet PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_compile_options(voxeltet PRIVATE ${voxeltet_warnings})
set_target_properties(voxeltet PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS voxeltet RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
