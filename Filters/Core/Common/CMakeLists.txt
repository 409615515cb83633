target_sources(voxeltet_core PRIVATE
  LabelGrid.cxx
  MeshValidity.cxx
  Misclassification.cxx
  ProcessMemory.cxx
  SyntheticVolumes.cxx
  TetQuality.cxx)
