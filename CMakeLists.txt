# VoxelTet: variational tetrahedral meshing of labeled volumes (Dardenne, Valette et al. 2009)
# as a VTK module, a ParaView 5.11 plugin, a command-line tool and a Python package.
cmake_minimum_required(VERSION 3.16)
# CXX only: enabling C makes FindMPI try a C compile against the missing MPI headers.
project(VoxelTet VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
if (NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif ()
option(BUILD_SHARED_LIBS "Build shared libraries" ON)
option(VOXELTET_BUILD_PLUGIN "Build the ParaView plugin" ON)
option(VOXELTET_BUILD_BENCHMARKS "Build the benchmarks and peers of Benchmarks/ (never installed)" ON)

# COMPONENTS RemotingCore: without it the ParaView config asks for Qt5Svg, Qt5Help, ...
find_package(ParaView 5.11 REQUIRED COMPONENTS RemotingCore)
# Debian's ParaView is built with MPI but libopenmpi-dev is not a dependency: stub the target.
if (PARAVIEW_USE_MPI AND NOT TARGET MPI::MPI_C)
  add_library(MPI::MPI_C INTERFACE IMPORTED)
endif ()
# After ParaView, so that /usr/bin/python3 (which sees vtkmodules) is found, not a pyenv shim.
find_package(Python3 3.11 REQUIRED COMPONENTS Interpreter Development.Module)
# Before CGAL: CGAL_add_test.cmake declares option(BUILD_TESTING ... OFF) otherwise.
include(CTest)
find_package(CGAL 5.5 REQUIRED)
find_package(OpenMP REQUIRED COMPONENTS CXX)

include(GNUInstallDirs)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}")
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")
set(CMAKE_ARCHIVE_OUTPUT_DIRECTORY "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}")

set(voxeltet_warnings -Wall -Wextra -Wshadow -Wno-unused-parameter)

# The plain C++ core (no VTK): a PIC static library linked privately into the module.
add_subdirectory(Filters/Core)

# vtk.module must sit next to the module's CMakeLists.txt: vtk_module_build add_subdirectory()s
# the folder holding vtk.module, so a top-level vtk.module would reuse the top binary dir.
vtk_module_scan(
  MODULE_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Filters/vtk.module"
  REQUEST_MODULES VoxelTet::Filters
  PROVIDES_MODULES voxeltet_modules
  ENABLE_TESTS OFF)
vtk_module_build(
  MODULES ${voxeltet_modules}
  PACKAGE VoxelTet
  INSTALL_EXPORT VoxelTet
  INSTALL_HEADERS ON
  HEADERS_DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/voxeltet"
  CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet"
  TEST_DIRECTORY_NAME "NONE")

# Python: `from voxeltet import vtkDiscreteCVDClustering` in pvpython or /usr/bin/python3.
set(VOXELTET_PYTHON_DESTINATION "${CMAKE_INSTALL_LIBDIR}/python3/dist-packages" CACHE STRING
  "Where the voxeltet Python package is installed, relative to the prefix")
vtk_module_wrap_python(
  MODULES ${voxeltet_modules}
  TARGET VoxelTet::Python
  PYTHON_PACKAGE voxeltet
  MODULE_DESTINATION "${VOXELTET_PYTHON_DESTINATION}"
  LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
  CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet"
  INSTALL_EXPORT VoxelTetPython
  INSTALL_HEADERS OFF
  BUILD_STATIC OFF)
set(voxeltet_init_py "${CMAKE_BINARY_DIR}/${VOXELTET_PYTHON_DESTINATION}/voxeltet/__init__.py")
file(WRITE "${voxeltet_init_py}" "from .voxeltetFilters import *\n")
install(FILES "${voxeltet_init_py}" DESTINATION "${VOXELTET_PYTHON_DESTINATION}/voxeltet")

if (VOXELTET_BUILD_PLUGIN)
  paraview_plugin_scan(
    PLUGIN_FILES "${CMAKE_CURRENT_SOURCE_DIR}/Plugin/paraview.plugin"
    PROVIDES_PLUGINS voxeltet_plugins
    ENABLE_BY_DEFAULT ON
    HIDE_PLUGINS_FROM_CACHE ON)
  paraview_plugin_build(
    PLUGINS ${voxeltet_plugins}
    RUNTIME_DESTINATION "${CMAKE_INSTALL_BINDIR}"
    LIBRARY_DESTINATION "${CMAKE_INSTALL_LIBDIR}"
    LIBRARY_SUBDIRECTORY "${PARAVIEW_PLUGIN_SUBDIR}"
    PLUGINS_FILE_NAME "voxeltet.plugins.xml"
    INSTALL_EXPORT VoxelTetPlugins
    CMAKE_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet"
    TARGET VoxelTet::plugins)
endif ()

add_subdirectory(Tools) # the installed command-line tool
# Test fixtures, shared by the tests and the benchmarks (never installed).
if (BUILD_TESTING OR VOXELTET_BUILD_BENCHMARKS)
  add_subdirectory(Testing/Common)
endif ()
if (VOXELTET_BUILD_BENCHMARKS)
  add_subdirectory(Benchmarks) # BENCHMARKS.md
endif ()

include(CMakePackageConfigHelpers)
configure_package_config_file(VoxelTetConfig.cmake.in
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet/VoxelTetConfig.cmake"
  INSTALL_DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet")
write_basic_package_version_file(
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet/VoxelTetConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet/VoxelTetConfig.cmake"
  "${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet/VoxelTetConfigVersion.cmake"
  DESTINATION "${CMAKE_INSTALL_LIBDIR}/cmake/VoxelTet")

if (BUILD_TESTING)
  add_subdirectory(Testing)
endif ()
