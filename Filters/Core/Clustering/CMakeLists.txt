# Sources of the Clustering stage (Documentation/Algorithm.md section 3).
target_sources(voxeltet_core PRIVATE
  CVDLevel.cxx
  DiscreteCVD.cxx)
