# Sources of the Density stage (Documentation/Algorithm.md section 2).
target_sources(voxeltet_core PRIVATE
  DistanceTransform.cxx
  LabelComponents.cxx
  MedialAxis.cxx
  MedialAxisDensity.cxx
  SizingPropagation.cxx)
