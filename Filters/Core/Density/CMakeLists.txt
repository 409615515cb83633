# Sources of the Density stage (see ALGORITHM.md).
target_sources(voxeltet_core PRIVATE
  DistanceTransform.cxx
  MedialAxis.cxx
  MedialAxisDensity.cxx)
