# Tests of the plain C++ cores: they link voxeltet_core (and the fixtures of Testing/Common).
function(voxeltet_core_test name)
  add_executable(${name} ${name}.cxx)
  target_link_libraries(${name} PRIVATE voxeltet_core GTest::gtest_main)
  target_compile_options(${name} PRIVATE ${voxeltet_warnings})
  gtest_discover_tests(${name} PROPERTIES LABELS core DISCOVERY_TIMEOUT 60)
endfunction()

voxeltet_core_test(TestLabelGrid)
voxeltet_core_test(TestParallel)
voxeltet_core_test(TestMeshValidity)
voxeltet_core_test(TestMisclassification)
voxeltet_core_test(TestTetQuality)
voxeltet_core_test(TestVec3)
voxeltet_core_test(TestDualTetrahedralizer)
target_link_libraries(TestDualTetrahedralizer PRIVATE voxeltet_test_fixtures) # HausdorffToSphere, MakeDualMesh
voxeltet_core_test(TestDistanceTransform)
voxeltet_core_test(TestMedialAxisDensity)
target_link_libraries(TestMedialAxisDensity PRIVATE voxeltet_test_fixtures) # MakeTaperedRod
voxeltet_core_test(TestDiscreteCVD)
voxeltet_core_test(TestClusteringHash)
voxeltet_core_test(TestClusteringSteps)
voxeltet_core_test(TestTetTopology)
target_link_libraries(TestTetTopology PRIVATE voxeltet_test_fixtures) # SampleMeshes
voxeltet_core_test(TestFlipOptimizer)
target_link_libraries(TestFlipOptimizer PRIVATE voxeltet_test_fixtures)
# The benchmark's own tests, the only ones that link its code: its FEM measure
# (Benchmarks/FemPoisson.h)
if (TARGET voxeltet_benchmark)
  voxeltet_core_test(TestFemPoisson)
  target_link_libraries(TestFemPoisson PRIVATE voxeltet_benchmark)
  # ... and its real-data cases: the CT-like volume, the dihedral histogram.
  voxeltet_core_test(TestRealDataBenchmark)
  target_link_libraries(TestRealDataBenchmark PRIVATE voxeltet_benchmark_realdata)
endif ()
# Random small label volumes through the whole core chain: every mesh valid (issue 11).
voxeltet_core_test(TestRandomVolumesValidity)
voxeltet_core_test(TestSurfaceGuard)
# The sub-voxel target surfaces (issue 13). Two tests read CGAL's grey skull (libcgal-dev's
# data.tar.gz, installed by Tools/install-deps.sh), extracted into the build tree here; without
# the archive they are skipped.
set(voxeltet_cgal_data "/usr/share/doc/libcgal-dev/data.tar.gz")
set(voxeltet_skull "${CMAKE_CURRENT_BINARY_DIR}/cgal-data/data/images/skull_2.9.inr")
if (EXISTS "${voxeltet_cgal_data}" AND NOT EXISTS "${voxeltet_skull}")
  file(ARCHIVE_EXTRACT INPUT "${voxeltet_cgal_data}"
    DESTINATION "${CMAKE_CURRENT_BINARY_DIR}/cgal-data" PATTERNS data/images/skull_2.9.inr)
endif ()
voxeltet_core_test(TestSubVoxelSurface)
voxeltet_core_test(TestSurfaceFitting)
target_link_libraries(TestSurfaceFitting PRIVATE voxeltet_benchmark) # MeshMeasures
target_compile_definitions(TestSubVoxelSurface PRIVATE VOXELTET_SKULL_INR="${voxeltet_skull}")
target_compile_definitions(TestSurfaceFitting PRIVATE VOXELTET_SKULL_INR="${voxeltet_skull}")
# A protrusion's tip kept by the dual's site placement (issue 13).
voxeltet_core_test(TestProtrusionTips)
target_link_libraries(TestProtrusionTips PRIVATE voxeltet_test_fixtures) # MakeDualMesh, DomainBoundaryFaces
# The vertex-constraint model: junction curves, interfaces and volumes kept (issue 12).
voxeltet_core_test(TestVertexConstraint)
target_link_libraries(TestVertexConstraint PRIVATE voxeltet_test_fixtures) # MakeDualMesh
# No vertex ends far off the object: a thick C's concave wall (issue 13).
voxeltet_core_test(TestVertexStray)
target_link_libraries(TestVertexStray PRIVATE voxeltet_test_fixtures) # MakeDualMesh, OptimiseDual
# Patch vertices' slides stay on the boundary (issues 12 and 13).
voxeltet_core_test(TestSurfaceSlides)
target_link_libraries(TestSurfaceSlides PRIVATE voxeltet_test_fixtures) # MakeDualMesh
# Surface flips on faces coplanar within the tolerance, their volume budget (issue 12).
voxeltet_core_test(TestInterfaceFlips)
target_link_libraries(TestInterfaceFlips PRIVATE voxeltet_test_fixtures) # MakeDualMesh
# The boundary 2-2 flips within the peel's turn, judged by the image (issue 12).
voxeltet_core_test(TestBoundaryFlips)
target_link_libraries(TestBoundaryFlips PRIVATE voxeltet_test_fixtures) # MakeDualMesh
# The relabel of flat interface tets between junction vertices (issue 12).
voxeltet_core_test(TestInterfaceRelabel)
voxeltet_core_test(TestVertexRelocation)
target_link_libraries(TestVertexRelocation PRIVATE voxeltet_test_fixtures) # MakeDualMesh
# The contraction of flat tets' edges, the vertex put back elsewhere (issue 12).
voxeltet_core_test(TestEdgeContraction)
target_link_libraries(TestEdgeContraction PRIVATE voxeltet_test_fixtures) # MakeDualMesh
# The mean-quality sweep: flips and vertex moves that raise the mean ratio (issue 12).
voxeltet_core_test(TestQualitySweep)
target_link_libraries(TestQualitySweep PRIVATE voxeltet_test_fixtures) # MakeDualMesh
# The material volume balance: every label its voxels' volume (issue 11).
voxeltet_core_test(TestJunctionQuality)
target_link_libraries(TestJunctionQuality PRIVATE voxeltet_test_fixtures) # MakeDualMesh, OptimiseDual
voxeltet_core_test(TestVolumeBalance)
target_link_libraries(TestVolumeBalance PRIVATE voxeltet_test_fixtures) # MakeKuhnGrid, MakeDualMesh
# Thin labels inside a thick one keep their volume at a coarse budget (issue 12).
voxeltet_core_test(TestThinLabels)
target_link_libraries(TestThinLabels PRIVATE voxeltet_test_fixtures) # MakeDualMesh, OptimiseDual
