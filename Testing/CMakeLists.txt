# All tests run under ctest. Labels: core, filters, pipeline, python, code, realdata, fuzz
# (ctest -L core).
find_package(GTest REQUIRED)
include(GoogleTest)

# Common/ (fixtures, voxeltet-volumes) is added by the top level, before Benchmarks/.
add_subdirectory(Core)
add_subdirectory(Filters)
add_subdirectory(Pipeline)
add_subdirectory(Python)
add_subdirectory(FEM) # FEM codes reading the outputs (when installed)
add_subdirectory(Install) # after Python: uses PVPYTHON_EXECUTABLE
add_subdirectory(RealData) # issue 11: real images (label realdata), the fuzz slice (label fuzz)
