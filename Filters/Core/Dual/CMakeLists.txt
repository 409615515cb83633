# Sources of the Dual stage (see ALGORITHM.md).
target_sources(voxeltet_core PRIVATE)
