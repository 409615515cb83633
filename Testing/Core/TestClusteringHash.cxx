// Bit-for-bit regression of the clustering (issue 16): DiscreteCVD on a few small deterministic
// volumes, hashed (FNV-1a over the bytes of the per-voxel cluster ids, the sites' positions,
// classes and materials, the energy per pass and the pass count), against constants recorded
// from the code before the clustering was split by concern (commit b5edeb1, CVDLevel.cxx of 1388
// lines). A refactor must leave them unchanged; a change of result must be stated and the
// constant re-recorded with the reason. Each volume is also run with 1 and 2
// threads. The constants hold for this toolchain (x86-64, GCC, glibc's pow): another libm may
// differ.
#include "Clustering/DiscreteCVD.h"
#include "Common/SyntheticVolumes.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <vector>

using namespace voxeltet;

namespace
{
struct Fnv1a
{
  std::uint64_t Value = 1469598103934665603ull;
  void Bytes(const void* data, std::size_t size)
  {
    const auto* bytes = static_cast<const unsigned char*>(data);
    for (std::size_t b = 0; b < size; ++b)
    {
      Value = (Value ^ bytes[b]) * 1099511628211ull;
    }
  }
  template<class T>
  void Add(const T& value)
  {
    Bytes(&value, sizeof(T));
  }
};

std::uint64_t Hash(const ClusteringResult& r)
{
  Fnv1a h;
  h.Bytes(r.ClusterId.data(), r.ClusterId.size() * sizeof(std::int32_t));
  for (const ClusterSite& s : r.Sites)
  {
    h.Add(s.Position[0]);
    h.Add(s.Position[1]);
    h.Add(s.Position[2]);
    h.Add(static_cast<std::int32_t>(s.Class));
    for (std::int32_t m : s.Materials)
    {
      h.Add(m);
    }
  }
  h.Bytes(r.EnergyPerPass.data(), r.EnergyPerPass.size() * sizeof(double));
  h.Add(static_cast<std::int32_t>(r.NumberOfPasses));
  h.Add(static_cast<std::int32_t>(r.Reason));
  return h.Value;
}

struct Case
{
  std::string Name;
  LabelGrid Grid;
  std::vector<float> Density;
  ClusteringParameters Parameters;
  std::uint64_t Expected;
};

std::vector<Case> Cases()
{
  std::vector<Case> cases;
  {
    // One material, uniform density: one coarse level above the input grid.
    Case c{ "sphere", MakeVolume("sphere", 40), {}, {}, 0ull };
    c.Parameters.NumberOfClusters = 100;
    c.Parameters.Seed = 3;
    cases.push_back(c);
  }
  {
    // Two materials (an interface), a density ramp along x.
    Case c{ "two-materials", MakeVolume("two-materials", 36), {}, {}, 0ull };
    const GridGeometry& g = c.Grid.Geometry;
    c.Density.resize(g.NumberOfVoxels());
    for (std::size_t p = 0; p < c.Density.size(); ++p)
    {
      int i, j, k;
      g.IJK(p, i, j, k);
      c.Density[p] = 1.0f + 0.25f * static_cast<float>(i);
    }
    c.Parameters.NumberOfClusters = 150;
    c.Parameters.Seed = 5;
    cases.push_back(c);
  }
  {
    // Four labels in random balls: junction curves and points, several components, all kept.
    Case c{ "blobs", MakeRandomBlobs(32, 4, 9), {}, {}, 0ull };
    c.Parameters.NumberOfClusters = 120;
    c.Parameters.KeepAllComponents = true;
    cases.push_back(c);
  }
  {
    // Anisotropic spacing (z 2.5 times x and y), sites left unconstrained.
    Case c{ "anisotropic", MakeVolume("anisotropic", 40), {}, {}, 0ull };
    c.Parameters.NumberOfClusters = 80;
    c.Parameters.ConstrainBoundarySites = false;
    cases.push_back(c);
  }
  {
    // The sphere with a coarser energy tolerance: level 0 ends by the tolerance (at pass 30,
    // 2 moves left), not by a pass without moves.
    Case c{ "sphere-tolerance", MakeVolume("sphere", 40), {}, {}, 0ull };
    c.Parameters.NumberOfClusters = 100;
    c.Parameters.Seed = 3;
    c.Parameters.EnergyTolerance = 1e-4;
    cases.push_back(c);
  }
  {
    // The sphere with the default tolerances: level 0 ends when its sites settle (issue 14, the
    // site tolerance), with moves left.
    Case c{ "sphere-sites", MakeVolume("sphere", 40), {}, {}, 0ull };
    c.Parameters.NumberOfClusters = 100;
    c.Parameters.Seed = 3;
    cases.push_back(c);
  }
  // The first five keep no site tolerance (recorded before it was added): they guard the bits of
  // the passes, not the default.
  for (std::size_t k = 0; k < 5; ++k)
  {
    cases[k].Parameters.SiteTolerance = 0;
  }
  // The first four keep the tolerance they were recorded with (3e-5, the default until issue 14
  // raised it to 1e-4): they guard the bits of the passes, not the default.
  for (std::size_t k = 0; k < 4; ++k)
  {
    cases[k].Parameters.EnergyTolerance = 3e-5;
  }
  // The first four recorded with the code of commit b5edeb1 (before the split), this toolchain;
  // unchanged by the energy tolerance (issue 14, default 3e-5 over 5 passes: each of their levels
  // ends by a pass without moves before it is met) and by the coarse levels chosen from the
  // median expected cluster size instead of the 1 % quantile (the same levels for these uniform
  // or mild densities). The fifth recorded when the tolerance was added (issue 14), the sixth
  // when the site tolerance was (issue 14, session 17). The second (two materials, 150 sites on
  // 18336 voxels, a density ramp 1..10) re-recorded when the cap where labels meet became at
  // least 0.8 of the mean cluster (session 17, issue 12: 98 voxels instead of 24, which flattens
  // its ramp): 0x91f78cf852fb311c -> 0x5e4213c7b4905bd5.
  const std::uint64_t expected[] = { 0x0c0814862d9d259bull,
    0x5e4213c7b4905bd5ull,
    0xdcac7718bc08dacfull,
    0x67b2c2cf125cced7ull,
    0x127d1d8544f081baull,
    0xe47ca1a34af0e7a3ull };
  for (std::size_t k = 0; k < cases.size(); ++k)
  {
    cases[k].Expected = expected[k];
  }
  return cases;
}
} // namespace

TEST(ClusteringHash, SameBitsAsBeforeTheSplitForOneAndTwoThreads)
{
  for (Case& c : Cases())
  {
    std::uint64_t hashes[2] = { 0, 0 };
    for (int threads = 1; threads <= 2; ++threads)
    {
      c.Parameters.NumberOfThreads = threads;
      Progress progress;
      const ClusteringResult r = DiscreteCVD(c.Parameters).Run(c.Grid, c.Density, progress);
      ASSERT_NE(r.Reason, StopReason::Error) << c.Name << ": " << r.Message;
      hashes[threads - 1] = Hash(r);
      std::printf("%s, %d thread(s): %zu sites, %d passes, hash 0x%016llxull\n",
        c.Name.c_str(),
        threads,
        r.Sites.size(),
        r.NumberOfPasses,
        static_cast<unsigned long long>(hashes[threads - 1]));
      std::printf("%s", LevelReportText(r).c_str());
    }
    EXPECT_EQ(hashes[0], hashes[1]) << c.Name << ": the thread count changed the result";
    EXPECT_EQ(hashes[0], c.Expected) << c.Name << ": the clustering's result changed";
  }
}
