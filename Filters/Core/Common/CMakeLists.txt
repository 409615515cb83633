target_sources(voxeltet_core PRIVATE
  LabelGrid.cxx
  MeshValidity.cxx
  SyntheticVolumes.cxx
  TetQuality.cxx)
