# Issue 11: the real-data regression suite (label realdata) and a 200-volume slice of the fuzz
# harness Testing/Fuzz/voxeltet_fuzz.py (label fuzz). Both run the CLI and measure its meshes in
# Python (numpy, scipy, vtkmodules) against the images. The images come from Debian packages
# (mricron-data, libcgal-demo; Tools/install-deps.sh installs them): a test whose package is
# missing is skipped (exit 77). The .vti of each case is written into this build folder at test
# time, never into the source tree.
set(voxeltet_realdata_work "${CMAKE_CURRENT_BINARY_DIR}/work")
set(voxeltet_cli "$<TARGET_FILE:voxeltet>")

# One test per image and vertex budget; the bounds are at the top of test_realdata.py.
foreach (voxeltet_case IN ITEMS aal-2mm:3000 aal-2mm:8000 harvardoxford-2mm:3000
    harvardoxford-2mm:8000 jhu-2mm:1500 jhu-2mm:5000 skull:1000 skull:4000 liver-coarse:2000
    liver-coarse:9078 aicha:3000 jhu189-2mm:4000 inia19-1mm:6000)
  string(REPLACE ":" ";" voxeltet_parts "${voxeltet_case}")
  list(GET voxeltet_parts 0 voxeltet_image)
  list(GET voxeltet_parts 1 voxeltet_n)
  set(voxeltet_name RealData.${voxeltet_image}.N${voxeltet_n})
  add_test(NAME ${voxeltet_name}
    COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/test_realdata.py"
      --cli ${voxeltet_cli} --case ${voxeltet_image} -n ${voxeltet_n}
      --work "${voxeltet_realdata_work}")
  set_tests_properties(${voxeltet_name} PROPERTIES LABELS realdata TIMEOUT 300
    SKIP_RETURN_CODE 77)
endforeach ()

# Issue 13: a grey image (the CGAL skull, --use-iso-value 2.9) meshed with the fit on and off;
# with it the boundary vertices lie on the trilinear iso-surface of the grey values.
add_test(NAME RealData.GreyIsoSurface
  COMMAND ${Python3_EXECUTABLE} "${CMAKE_CURRENT_SOURCE_DIR}/test_grey_iso.py"
    --cli ${voxeltet_cli} -n 3000 --work "${voxeltet_realdata_work}")
set_tests_properties(RealData.GreyIsoSurface PROPERTIES LABELS realdata TIMEOUT 300
  SKIP_RETURN_CODE 77)

# The fuzz slice: volumes 0..199 of seed 11, 12^3..24^3, in four tests of 50 (ctest -j2 runs
# two at once); each fails on a crash, hang, invalid mesh, failed run, or missing / overgrown
# resolvable label. Refusals ("more components than clusters") are counted, not failed.
foreach (voxeltet_first IN ITEMS 0 50 100 150)
  set(voxeltet_name Fuzz.Slice${voxeltet_first})
  add_test(NAME ${voxeltet_name}
    COMMAND ${Python3_EXECUTABLE} "${PROJECT_SOURCE_DIR}/Testing/Fuzz/voxeltet_fuzz.py"
      --cli ${voxeltet_cli} --seed 11 --first ${voxeltet_first} --count 50 --min-size 12
      --max-size 24 --timeout 60 --assert --keep "${voxeltet_realdata_work}/fuzz-failures")
  set_tests_properties(${voxeltet_name} PROPERTIES LABELS fuzz TIMEOUT 600)
endforeach ()

# Issue 13's regression: volume 73 of seed 11 (14x13x17, N 85) with the surface fit, where a
# fit move turned a tetrahedral void inside out and the mesh overlapped (SurfaceGuard's sweep
# test). Seconds: no label, so the fast suite runs it.
add_test(NAME Fuzz.FitSurfaceVoid
  COMMAND ${Python3_EXECUTABLE} "${PROJECT_SOURCE_DIR}/Testing/Fuzz/voxeltet_fuzz.py"
    --cli ${voxeltet_cli} --seed 11 --first 73 --count 1 --min-size 12 --max-size 24
    --timeout 60 --assert --extra --fit-surface on)
set_tests_properties(Fuzz.FitSurfaceVoid PROPERTIES TIMEOUT 120)
