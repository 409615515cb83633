# voxeltet_core: the algorithms in plain C++ (CGAL, OpenMP), no VTK include path on purpose.
add_library(voxeltet_core STATIC)
set_target_properties(voxeltet_core PROPERTIES POSITION_INDEPENDENT_CODE ON)
target_include_directories(voxeltet_core PUBLIC "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>")
target_compile_options(voxeltet_core PRIVATE ${voxeltet_warnings})
target_link_libraries(voxeltet_core PUBLIC CGAL::CGAL OpenMP::OpenMP_CXX)

add_subdirectory(Common)
add_subdirectory(Density)
add_subdirectory(Clustering)
add_subdirectory(Dual)
add_subdirectory(Flips)
add_subdirectory(Surface)
