# Python (pvpython and Debian's python3), plugin and command-line tests.
find_program(PVPYTHON_EXECUTABLE pvpython REQUIRED)
set(voxeltet_python_path "${CMAKE_BINARY_DIR}/${VOXELTET_PYTHON_DESTINATION}")

function(voxeltet_python_test name script)
  add_test(NAME ${name} COMMAND ${ARGN} "${CMAKE_CURRENT_SOURCE_DIR}/${script}")
  set_tests_properties(${name} PROPERTIES LABELS python
    ENVIRONMENT "PYTHONPATH=${voxeltet_python_path};VOXELTET_DATA_DIR=${PROJECT_SOURCE_DIR}/Data;VOXELTET_BIN_DIR=${CMAKE_BINARY_DIR}/${CMAKE_INSTALL_BINDIR}"
    PASS_REGULAR_EXPRESSION "VOXELTET-OK" FAIL_REGULAR_EXPRESSION "Traceback|VOXELTET-FAIL")
endfunction()

# The wrapped module in plain Python (pvpython and Debian's python3.11).
voxeltet_python_test(Python.ImportInPvpython test_import.py ${PVPYTHON_EXECUTABLE})
voxeltet_python_test(Python.ImportInPython3 test_import.py ${Python3_EXECUTABLE})
# The command-line tool: every input and output format, help, exit codes and messages.
voxeltet_python_test(Python.CliInputFormats test_cli_inputs.py ${Python3_EXECUTABLE})
voxeltet_python_test(Python.CliOutputFormats test_cli_outputs.py ${Python3_EXECUTABLE})
voxeltet_python_test(Python.CliErrors test_cli_errors.py ${Python3_EXECUTABLE})
# Scanner coordinates: NIfTI sform/qform, MetaImage TransformMatrix, NRRD space directions, INR.
voxeltet_python_test(Python.CliCoordinates test_cli_coordinates.py ${Python3_EXECUTABLE})
voxeltet_python_test(Python.CliImageAgreement test_cli_agreement.py ${Python3_EXECUTABLE})
# One source per parameter: plugin XML, filter defaults and clamps, CLI options, user guide.
voxeltet_python_test(Python.Parameters test_parameters.py ${Python3_EXECUTABLE})
# The code limits of the standards (file and function length, threads only through
# Common/Parallel.h, an opening comment in every core file, cited Algorithm.md sections exist),
# read from the sources; label code: `ctest -L code`.
voxeltet_python_test(Python.CodeLimits test_code_limits.py ${Python3_EXECUTABLE})
set_property(TEST Python.CodeLimits APPEND PROPERTY LABELS code)
# The user guide's example script (Documentation/Examples/mesh_volume.py), run in pvpython.
voxeltet_python_test(Python.ExampleScript test_example.py ${Python3_EXECUTABLE})
# The plugin: pvpython, a pvserver started by the test, the GUI under Xvfb (a screenshot).
if (VOXELTET_BUILD_PLUGIN)
  voxeltet_python_test(Python.PluginChainInPvpython test_pvpython_plugin.py ${PVPYTHON_EXECUTABLE})
  find_program(PVBATCH_EXECUTABLE pvbatch REQUIRED)
  voxeltet_python_test(Python.PluginChainInPvbatch test_pvpython_plugin.py ${PVBATCH_EXECUTABLE})
  voxeltet_python_test(Python.PluginChainClientServer test_client_server.py ${PVPYTHON_EXECUTABLE})
  voxeltet_python_test(Python.PluginChainInGui test_gui.py ${Python3_EXECUTABLE})
  # The GUI driven by recorded Qt events: Filters > VoxelTet > VoxelTet Mesher, Apply.
  voxeltet_python_test(Python.PluginMesherFromGuiMenu test_gui_menu.py ${Python3_EXECUTABLE})
  foreach (voxeltet_plugin_test IN ITEMS PluginChainInPvpython PluginChainInPvbatch
      PluginChainClientServer PluginChainInGui PluginMesherFromGuiMenu)
    set_property(TEST Python.${voxeltet_plugin_test} APPEND PROPERTY ENVIRONMENT
      "VOXELTET_PLUGIN=$<TARGET_FILE:VoxelTetPlugin>")
    set_property(TEST Python.${voxeltet_plugin_test} PROPERTY TIMEOUT 300)
  endforeach ()
  # Two `xvfb-run -a` started at the same instant can pick the same display: one at a time.
  set_property(TEST Python.PluginChainInGui Python.PluginMesherFromGuiMenu PROPERTY
    RESOURCE_LOCK voxeltet_xvfb)
  # The GUI test keeps its screenshot here (Documentation/ shows a copy of it).
  set_property(TEST Python.PluginChainInGui APPEND PROPERTY ENVIRONMENT
    "VOXELTET_SCREENSHOT=${CMAKE_BINARY_DIR}/Testing/voxeltet-gui.png")
  # The density filter's proxy in pvpython: defaults, range domains, arrays, an error.
  voxeltet_python_test(Python.DensityPluginInPvpython test_density_plugin.py
    ${PVPYTHON_EXECUTABLE})
  set_property(TEST Python.DensityPluginInPvpython APPEND PROPERTY ENVIRONMENT
    "VOXELTET_PLUGIN=$<TARGET_FILE:VoxelTetPlugin>")
endif ()
