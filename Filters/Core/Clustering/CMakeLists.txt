# Sources of the Clustering stage (see ALGORITHM.md).
target_sources(voxeltet_core PRIVATE
  CVDLevel.cxx
  DiscreteCVD.cxx)
