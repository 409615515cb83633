# voxeltet: the command-line mesher; voxeltet-volumes: writes the synthetic volumes as .vti.
add_executable(voxeltet voxeltet.cxx)
target_link_libraries(voxeltet PRIVATE VoxelTet::Filters voxeltet_core
  VTK::CommonCore VTK::CommonDataModel VTK::CommonExecutionModel VTK::IOXML VTK::IOImage
  VTK::IOLegacy)
target_include_directories(voxeltet PRIVATE "${PROJECT_SOURCE_DIR}/Filters")
target_compile_options(voxeltet PRIVATE ${voxeltet_warnings})
set_target_properties(voxeltet PROPERTIES INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
install(TARGETS voxeltet RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")

add_executable(voxeltet-volumes MakeVolumes.cxx)
target_link_libraries(voxeltet-volumes PRIVATE voxeltet_core VTK::CommonCore VTK::CommonDataModel
  VTK::IOXML)
target_compile_options(voxeltet-volumes PRIVATE ${voxeltet_warnings})
