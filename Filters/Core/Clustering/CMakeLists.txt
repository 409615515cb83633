# Sources of the Clustering stage (Documentation/Algorithm.md section 3); CVDLevel.h maps them.
target_sources(voxeltet_core PRIVATE
  ClusterConnectivity.cxx
  ClusterEnergy.cxx
  ClusterRepair.cxx
  ClusterCap.cxx
  CoarseToFine.cxx
  CVDLevel.cxx
  DiscreteCVD.cxx
  LabelSites.cxx
  PassControl.cxx
  SwapPasses.cxx
  VoxelGraph.cxx)
