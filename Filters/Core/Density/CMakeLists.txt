# Sources of the Density stage (see ALGORITHM.md).
target_sources(voxeltet_core PRIVATE)
