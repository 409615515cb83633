# Sources of the Dual stage (Documentation/Algorithm.md section 4).
target_sources(voxeltet_core PRIVATE
  DiscreteDual.cxx
  DualTetrahedralizer.cxx
  ManifoldFallback.cxx
  ManifoldRepair.cxx
  PitFill.cxx
  SitePlacement.cxx
  SiteTriangulation.cxx
  VoxelCoverage.cxx)
