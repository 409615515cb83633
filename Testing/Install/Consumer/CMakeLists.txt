# A project outside VoxelTet that uses the installed module: find_package(VoxelTet) and link
# VoxelTet::Filters (configured, built and run by the Install.* tests of Testing/Install).
cmake_minimum_required(VERSION 3.16)
# CXX only, as VoxelTet itself: enabling C makes FindMPI try to compile against missing headers.
project(VoxelTetConsumer LANGUAGES CXX)
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)

find_package(VoxelTet 0.1 REQUIRED)

add_executable(voxeltet-consumer consumer.cxx)
target_link_libraries(voxeltet-consumer PRIVATE VoxelTet::Filters VTK::CommonCore
  VTK::CommonDataModel VTK::CommonExecutionModel)
