# Sources of the sub-voxel target surfaces (Documentation/Algorithm.md section 5.1).
target_sources(voxeltet_core PRIVATE
  GreyIsoSurface.cxx
  ImplicitSurface.cxx
  SmoothLabelSurface.cxx)
