# Python (pvpython and Debian's python3), plugin and command-line tests.
find_program(PVPYTHON_EXECUTABLE pvpython REQUIRED)
set(voxeltet_python_path "${CMAKE_BINARY_DIR}/${VOXELTET_PYTHON_DESTINATION}")

function(voxeltet_python_test name script)
  add_test(NAME ${name} COMMAND ${ARGN} "${CMAKE_CURRENT_SOURCE_DIR}/${script}")
  set_tests_properties(${name} PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${voxeltet_python_path};VOXELTET_DATA_DIR=${PROJECT_SOURCE_DIR}/Data;VOXELTET_BIN_DIR=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}"
    PASS_REGULAR_EXPRESSION "VOXELTET-OK" FAIL_REGULAR_EXPRESSION "Traceback|VOXELTET-FAIL")
endfunction()
