# One server-manager XML per filter; the module is already built, so no MODULE_FILES here.
set(xmls
  CVDDualTetrahedralizer.xml
  DiscreteCVDClustering.xml
  NIfTILabelReader.xml # File > Open of .nii / .nii.gz (issue 15)
  TetFlipOptimizer.xml
  VoxelMedialAxisDensity.xml
  VoxelTetMesher.xml) # the whole chain as one compound filter

paraview_add_plugin(VoxelTetPlugin
  REQUIRED_ON_SERVER
  VERSION "${PROJECT_VERSION}"
  MODULES VoxelTet::Filters
  SERVER_MANAGER_XML ${xmls}
  XML_DOCUMENTATION OFF) # ON needs Qt5Help's CMake config, which Debian's paraview-dev lacks
# The installed plugin finds libvoxeltetFilters.so three levels up (<prefix>/lib).
set_target_properties(VoxelTetPlugin PROPERTIES INSTALL_RPATH "$ORIGIN/../../..")
