# Sources of the Flips stage (see ALGORITHM.md).
target_sources(voxeltet_core PRIVATE)
