# FEM codes read the mesher's output (Documentation/UserGuide.md, "Feeding an FEM code"): DOLFINx
# solves on the nested spheres, meshio and Gmsh read the materials and facet tags. A test is
# added when its Python modules import in Python3_EXECUTABLE (Tools/install-deps.sh installs
# python3-dolfinx, python3-gmsh, python3-meshio, python3-netcdf4); the configure step says which
# are left out.
function(voxeltet_fem_test name script)
  foreach (voxeltet_module IN LISTS ARGN)
    execute_process(COMMAND ${Python3_EXECUTABLE} -c "import ${voxeltet_module}"
      RESULT_VARIABLE voxeltet_import OUTPUT_QUIET ERROR_QUIET)
    if (NOT voxeltet_import EQUAL 0)
      message(STATUS "VoxelTet: test FEM.${name} left out: ${Python3_EXECUTABLE} cannot import "
        "${voxeltet_module}")
      return ()
    endif ()
  endforeach ()
  add_test(NAME FEM.${name} COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/${script}")
  set_tests_properties(FEM.${name} PROPERTIES LABELS "fem;python" TIMEOUT 300
    ENVIRONMENT "PYTHONPATH=${PROJECT_SOURCE_DIR}/Testing/Python;VOXELTET_DATA_DIR=${PROJECT_SOURCE_DIR}/Data;VOXELTET_BIN_DIR=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR};VOXELTET_USER_GUIDE=${PROJECT_SOURCE_DIR}/Documentation/UserGuide.md"
    PASS_REGULAR_EXPRESSION "VOXELTET-OK" FAIL_REGULAR_EXPRESSION "Traceback|VOXELTET-FAIL")
endfunction()

voxeltet_fem_test(Dolfinx test_dolfinx.py dolfinx gmsh)
voxeltet_fem_test(Meshio test_meshio.py meshio netCDF4)
voxeltet_fem_test(Gmsh test_gmsh.py gmsh)
