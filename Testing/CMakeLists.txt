# All tests run under ctest. Labels: core, filters, pipeline, python (ctest -L core).
find_package(GTest REQUIRED)
include(GoogleTest)

add_subdirectory(Core)
add_subdirectory(Filters)
add_subdirectory(Pipeline)
add_subdirectory(Python)
add_subdirectory(FEM) # FEM codes reading the outputs (when installed)
add_subdirectory(Install) # after Python: uses PVPYTHON_EXECUTABLE
