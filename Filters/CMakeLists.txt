# The VoxelTet::Filters VTK module: the four pipeline stages as thin vtkAlgorithm adapters.
set(classes
  vtkCVDDualTetrahedralizer
  vtkDiscreteCVDClustering
  vtkNIfTILabelReader
  vtkTetFlipOptimizer
  vtkVoxelMedialAxisDensity)

set(sources
  Adapters/ClusteringAdapter.cxx
  Adapters/HeldVectors.cxx
  Adapters/ImageAdapter.cxx
  Adapters/MeshAdapter.cxx)

set(private_headers
  Adapters/ClusteringAdapter.h
  Adapters/HeldVectors.h
  Adapters/ImageAdapter.h
  Adapters/MeshAdapter.h
  Adapters/ProgressAdapter.h)

vtk_module_add_module(VoxelTet::Filters
  CLASSES ${classes}
  SOURCES ${sources}
  PRIVATE_HEADERS ${private_headers})
vtk_module_include(VoxelTet::Filters PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}")
vtk_module_compile_options(VoxelTet::Filters PRIVATE ${voxeltet_warnings})
vtk_module_link(VoxelTet::Filters PRIVATE "$<BUILD_INTERFACE:voxeltet_core>")
