# What the tests share: TestHelpers.h and voxeltet-volumes, which writes one of the synthetic
# volumes (Filters/Core/Common/SyntheticVolumes) as .vti for the Python tests. Not installed.
add_executable(voxeltet-volumes MakeVolumes.cxx)
target_link_libraries(voxeltet-volumes PRIVATE voxeltet_core VTK::CommonCore VTK::CommonDataModel
  VTK::IOXML)
target_compile_options(voxeltet-volumes PRIVATE ${voxeltet_warnings})
