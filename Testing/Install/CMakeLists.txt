# `cmake --install` into a prefix under the build tree, then a separate consumer project
# (Consumer/) finds it with find_package(VoxelTet), links VoxelTet::Filters, builds and runs:
# a ctest fixture install -> configure -> build -> run. Label: install.
set(voxeltet_test_prefix "${CMAKE_BINARY_DIR}/Testing/install-prefix")
set(voxeltet_consumer_build "${CMAKE_BINARY_DIR}/Testing/consumer-build")

add_test(NAME Install.CMakeInstall
  COMMAND "${CMAKE_COMMAND}" --install "${CMAKE_BINARY_DIR}" --prefix "${voxeltet_test_prefix}")
set_tests_properties(Install.CMakeInstall PROPERTIES FIXTURES_SETUP voxeltet_installed)

add_test(NAME Install.ConsumerConfigure
  COMMAND "${CMAKE_COMMAND}" --fresh -S "${CMAKE_CURRENT_SOURCE_DIR}/Consumer"
    -B "${voxeltet_consumer_build}" -G "${CMAKE_GENERATOR}" -DCMAKE_BUILD_TYPE=Release
    "-DCMAKE_PREFIX_PATH=${voxeltet_test_prefix}")
set_tests_properties(Install.ConsumerConfigure PROPERTIES
  FIXTURES_REQUIRED voxeltet_installed FIXTURES_SETUP voxeltet_consumer_configured)

add_test(NAME Install.ConsumerBuild COMMAND "${CMAKE_COMMAND}" --build "${voxeltet_consumer_build}")
set_tests_properties(Install.ConsumerBuild PROPERTIES
  FIXTURES_REQUIRED "voxeltet_installed;voxeltet_consumer_configured"
  FIXTURES_SETUP voxeltet_consumer_built)

add_test(NAME Install.ConsumerRun COMMAND "${voxeltet_consumer_build}/voxeltet-consumer")
set_tests_properties(Install.ConsumerRun PROPERTIES
  FIXTURES_REQUIRED "voxeltet_installed;voxeltet_consumer_built"
  PASS_REGULAR_EXPRESSION "VOXELTET-OK" FAIL_REGULAR_EXPRESSION "VOXELTET-FAIL")

# The installed command-line tool finds the installed library (its RUNPATH is $ORIGIN/../lib).
add_test(NAME Install.InstalledCli COMMAND "${voxeltet_test_prefix}/${CMAKE_INSTALL_BINDIR}/voxeltet" --help)
set_tests_properties(Install.InstalledCli PROPERTIES FIXTURES_REQUIRED voxeltet_installed
  PASS_REGULAR_EXPRESSION "usage: voxeltet INPUT")

# The installed tool loads the installed writers' module (Tools/WriterModule.h) to write Exodus
# and XDMF, and links none of their libraries itself.
if (TARGET voxeltet_writers)
  set(voxeltet_installed_out "${CMAKE_BINARY_DIR}/Testing/installed-cli-out")
  add_test(NAME Install.InstalledCliWritesExodusAndXdmf
    COMMAND bash -c "rm -rf \"$1\" && mkdir -p \"$1\" && \"$0\" \"$2\" -n 300 -q -o \"$1/m.exo\" -o \"$1/m.xdmf\" && test -s \"$1/m.exo\" && test -s \"$1/m.h5\" && test -s \"$1/m.xdmf\""
      "${voxeltet_test_prefix}/${CMAKE_INSTALL_BINDIR}/voxeltet" "${voxeltet_installed_out}"
      "${PROJECT_SOURCE_DIR}/Data/two-materials-48.vti")
  set_tests_properties(Install.InstalledCliWritesExodusAndXdmf PROPERTIES
    FIXTURES_REQUIRED voxeltet_installed LABELS install)
  # A copy of the installed tree without the module: an Exodus output is refused before the
  # meshing (exit 2, the module named), not after it.
  set(voxeltet_no_module "${CMAKE_BINARY_DIR}/Testing/installed-no-writers")
  add_test(NAME Install.CliWithoutWriterModuleStopsBeforeMeshing
    COMMAND bash -c "rm -rf \"$1\" && cp -a \"$0\" \"$1\" && rm -f \"$1\"/${CMAKE_INSTALL_LIBDIR}/$<TARGET_FILE_NAME:voxeltet_writers> && out=$(\"$1/${CMAKE_INSTALL_BINDIR}/voxeltet\" \"$2\" -n 300 -o \"$1/m.exo\" 2>&1); rc=$?; echo \"$out\"; test $rc -eq 2 && echo \"$out\" | grep -q \"writers' module\" && ! echo \"$out\" | grep -q clustering"
      "${voxeltet_test_prefix}" "${voxeltet_no_module}" "${PROJECT_SOURCE_DIR}/Data/two-materials-48.vti")
  set_tests_properties(Install.CliWithoutWriterModuleStopsBeforeMeshing PROPERTIES
    FIXTURES_REQUIRED voxeltet_installed LABELS install)
  add_test(NAME Install.CliLinksNoWriterLibrary
    COMMAND bash -c "objdump -p \"$0\" | grep NEEDED && ! objdump -p \"$0\" | grep -E 'NEEDED.*(hdf5|netcdf|exodus)'"
      "$<TARGET_FILE:voxeltet>")
  set_tests_properties(Install.CliLinksNoWriterLibrary PROPERTIES LABELS install)
endif ()

if (VOXELTET_BUILD_PLUGIN)
  add_test(NAME Install.InstalledPythonAndPlugin
    COMMAND "${PVPYTHON_EXECUTABLE}" "${CMAKE_CURRENT_SOURCE_DIR}/test_installed.py"
      "${voxeltet_test_prefix}")
  set_tests_properties(Install.InstalledPythonAndPlugin PROPERTIES
    FIXTURES_REQUIRED voxeltet_installed
    ENVIRONMENT "PYTHONPATH=${voxeltet_test_prefix}/${VOXELTET_PYTHON_DESTINATION}"
    PASS_REGULAR_EXPRESSION "VOXELTET-OK" FAIL_REGULAR_EXPRESSION "Traceback|VOXELTET-FAIL")
endif ()

set_property(TEST Install.CMakeInstall Install.ConsumerConfigure Install.ConsumerBuild
  Install.ConsumerRun Install.InstalledCli APPEND PROPERTY LABELS install)
if (VOXELTET_BUILD_PLUGIN)
  set_property(TEST Install.InstalledPythonAndPlugin APPEND PROPERTY LABELS install)
endif ()
