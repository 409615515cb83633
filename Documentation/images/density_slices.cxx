// Writes the middle z slice of the density stage's arrays for the README picture:
//   g++ -std=c++17 -O2 -fopenmp -IFilters/Core Documentation/images/density_slices.cxx \
//     Filters/Core/Density/*.cxx Filters/Core/Common/SyntheticVolumes.cxx \
//     Filters/Core/Common/LabelGrid.cxx -o /tmp/density_slices
//   /tmp/density_slices dumbbell 120 /tmp/dumbbell.raw && /tmp/density_slices blobs 120
//   /tmp/blobs.raw
//   python3 Documentation/images/density_slices.py /tmp/dumbbell.raw /tmp/blobs.raw \
//     Documentation/images/density_slices.png
// The .raw file: int32 nx, ny, then nx*ny float32 values for each of label, Distance,
// MedialAxis, Size, Density (row-major, x fastest).
#include "Common/SyntheticVolumes.h"
#include "Density/MedialAxisDensity.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <vector>

int main(int argc, char** argv)
{
  if (argc != 4)
  {
    std::fprintf(stderr, "usage: density_slices volume n out.raw\n");
    return 1;
  }
  const voxeltet::LabelGrid grid = voxeltet::MakeVolume(argv[1], std::atoi(argv[2]));
  voxeltet::Progress progress;
  const voxeltet::MedialAxisDensityResult r =
    voxeltet::MedialAxisDensity({}).Run(grid, {}, progress);
  if (r.Reason != voxeltet::StopReason::Converged)
  {
    std::fprintf(stderr, "%s\n", r.Message.c_str());
    return 1;
  }
  const auto& g = grid.Geometry;
  const int nx = g.Dims[0], ny = g.Dims[1], k = g.Dims[2] / 2;
  std::ofstream out(argv[3], std::ios::binary);
  out.write(reinterpret_cast<const char*>(&nx), sizeof nx);
  out.write(reinterpret_cast<const char*>(&ny), sizeof ny);
  for (int field = 0; field < 5; ++field)
  {
    for (int j = 0; j < ny; ++j)
      for (int i = 0; i < nx; ++i)
      {
        const std::size_t p = g.Index(i, j, k);
        const float values[5] = { float(grid.Material[p] + 1),
          r.Distance[p],
          float(r.MedialAxis[p]),
          r.Size[p],
          r.Density[p] };
        out.write(reinterpret_cast<const char*>(&values[field]), sizeof(float));
      }
  }
  std::printf("%s: %zu medial voxels, h in [%g, %g]\n",
    argv[1],
    r.NumberOfMedialVoxels,
    r.MinimumSize,
    r.MaximumSize);
  return 0;
}
