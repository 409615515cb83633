# Sources of the Flips stage (Documentation/Algorithm.md section 5).
target_sources(voxeltet_core PRIVATE
  BoundaryEnhancement.cxx
  EdgeContraction.cxx
  FlipOptimizer.cxx
  FlipSession.cxx
  FlipOptimizerInput.cxx
  InterfaceRelabel.cxx
  Flips.cxx
  LensPeel.cxx
  ProjectionMemo.cxx
  QualitySweep.cxx
  SessionContraction.cxx
  Smoothing.cxx
  SurfaceFlips.cxx
  SurfaceGuard.cxx
  SurfaceFitting.cxx
  SurfaceFittingChords.cxx
  SurfaceTarget.cxx
  TetTopology.cxx
  TetTopologyContraction.cxx
  VertexConstraint.cxx
  VertexRelocation.cxx
  VolumeBalance.cxx)
