// Randomised regression test of the whole core chain (density -> clustering -> dual ->
// optimizer, one thread, the CLI's defaults): small random multi-label volumes with blobs, thin
// sheets, tubes, cavities, labels touching the image border and anisotropic spacing up to 1:5,
// at a random vertex budget. Every dual mesh and every optimized mesh must pass CheckTetMesh.
// Issue 11: the optimizer made overlapping tets where a sliding surface vertex pushed the domain
// boundary through a nearby part of it (a check inside the star cannot see it), and hung on a
// thin anisotropic border-touching volume.
#include "Clustering/DiscreteCVD.h"
#include "Common/MeshValidity.h"
#include "Density/MedialAxisDensity.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/SurfaceGuard.h"
#include "Flips/TetTopology.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <ctime>
#include <random>
#include <sstream>
#include <string>

using namespace voxeltet;

namespace
{
/// A small deterministic generator (the same numbers on every standard library).
class Random
{
public:
  explicit Random(std::uint32_t seed)
    : Engine(seed)
  {
  }
  double Uniform(double lo, double hi)
  {
    return lo + (hi - lo) * (static_cast<double>(this->Engine()) / 4294967296.0);
  }
  int Integer(int lo, int hi) // inclusive
  {
    return lo + static_cast<int>(this->Engine() % static_cast<std::uint32_t>(hi - lo + 1));
  }

private:
  std::mt19937 Engine;
};

struct Case
{
  LabelGrid Grid;
  int N = 0;
  std::string Description;
};

/// One random volume: 1..4 labels painted by 2..7 shapes (later shapes paint over earlier ones),
/// sometimes a cavity carved out, in a grid of 20..52 voxels per axis.
Case MakeCase(std::uint32_t seed)
{
  Random r(seed);
  Case c;
  GridGeometry& g = c.Grid.Geometry;
  for (int k = 0; k < 3; ++k)
  {
    g.Dims[k] = r.Integer(20, 52);
  }
  // Spacing: isotropic, the fuzzer's 0.5 x 0.5 x 2.5, or random per axis up to 1:5.
  const int kind = r.Integer(0, 2);
  if (kind == 1)
  {
    g.Spacing = { 0.5, 0.5, 2.5 };
    g.Dims[2] = std::max(6, g.Dims[2] / 3);
  }
  else if (kind == 2)
  {
    for (int k = 0; k < 3; ++k)
    {
      g.Spacing[k] = std::exp(r.Uniform(0.0, std::log(5.0)));
    }
  }
  std::vector<std::int32_t> raw(g.NumberOfVoxels(), 0);
  const int labels = r.Integer(1, 4);
  const int shapes = r.Integer(2, 7);
  std::ostringstream what;
  what << "seed " << seed << ", dims " << g.Dims[0] << "x" << g.Dims[1] << "x" << g.Dims[2]
       << ", spacing " << g.Spacing[0] << "x" << g.Spacing[1] << "x" << g.Spacing[2] << ":";
  for (int s = 0; s < shapes; ++s)
  {
    const int type = r.Integer(0, 3); // 0 blob, 1 sheet, 2 tube, 3 cavity
    const std::int32_t label = type == 3 ? 0 : r.Integer(1, labels);
    // In voxel index space; centres may lie on or beyond the border.
    double centre[3], axis[3], radius[3];
    for (int k = 0; k < 3; ++k)
    {
      centre[k] = r.Uniform(-0.1, 1.1) * g.Dims[k];
      axis[k] = r.Uniform(-1, 1);
      radius[k] = r.Uniform(2.0, 0.45 * g.Dims[k]);
    }
    const double length =
      std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]) + 1e-12;
    for (double& a : axis)
    {
      a /= length;
    }
    const double thickness = r.Uniform(0.5, 2.0); // sheets and tubes: 1..4 voxels across
    const double extent = r.Uniform(4.0, 0.5 * *std::max_element(g.Dims.begin(), g.Dims.end()));
    what << " "
         << (type == 0    ? "blob"
              : type == 1 ? "sheet"
              : type == 2 ? "tube"
                          : "cavity")
         << "(" << label << ")";
    for (int k = 0; k < g.Dims[2]; ++k)
    {
      for (int j = 0; j < g.Dims[1]; ++j)
      {
        for (int i = 0; i < g.Dims[0]; ++i)
        {
          const double d[3] = { i - centre[0], j - centre[1], k - centre[2] };
          const double along = d[0] * axis[0] + d[1] * axis[1] + d[2] * axis[2];
          const double r2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
          bool inside = false;
          if (type == 0 || type == 3)
          {
            double e = 0;
            for (int q = 0; q < 3; ++q)
            {
              e += d[q] * d[q] / (radius[q] * radius[q] * (type == 3 ? 0.25 : 1.0));
            }
            inside = e <= 1.0;
          }
          else if (type == 1)
          {
            inside = std::abs(along) <= thickness && r2 <= extent * extent;
          }
          else
          {
            inside = r2 - along * along <= thickness * thickness && std::abs(along) <= extent;
          }
          if (inside)
          {
            raw[g.Index(i, j, k)] = label;
          }
        }
      }
    }
  }
  c.Grid.SetFromLabels(raw.data(), 0);
  const double foreground = static_cast<double>(c.Grid.NumberOfDomainVoxels());
  // N log-uniform in [20, min(2500, foreground / 4)].
  const double top = std::max(21.0, std::min(2500.0, foreground / 4));
  c.N = static_cast<int>(std::exp(r.Uniform(std::log(20.0), std::log(top))));
  what << ", " << c.Grid.NumberOfMaterials() << " labels, " << foreground << " voxels, N " << c.N;
  c.Description = what.str();
  return c;
}

/// Stops a run after a limit of process CPU time (a hang becomes an Aborted result, not a stuck
/// test). CPU time, not wall time: the chain runs on one thread, and a loaded machine (a parallel
/// ctest beside other jobs) must not turn a run of a few seconds into a false hang.
class Deadline : public Progress
{
public:
  explicit Deadline(double seconds)
    : End(std::clock() + static_cast<std::clock_t>(seconds * CLOCKS_PER_SEC))
  {
  }
  bool ShouldStop() override { return std::clock() > this->End; }

private:
  std::clock_t End;
};

/// Pairs of domain-boundary faces that meet improperly (an exact whole-surface check, stricter
/// than CheckTetMesh's centroid test: a surface passing through itself).
std::size_t SurfaceSelfIntersections(const TetMesh& mesh)
{
  TetTopology topo(mesh);
  topo.EnableSurfaceGuard();
  return topo.Guard()->CountImproperPairs(topo);
}

struct Outcome
{
  bool Meshed = false; // the chain reached the optimizer
  bool DualValid = true, OptimizedValid = true, Finished = true;
  std::string Report;
  double Seconds = 0;
};

Outcome RunChain(const Case& c)
{
  Outcome o;
  const auto start = std::chrono::steady_clock::now();
  Progress progress;
  MedialAxisDensityParameters dp;
  dp.NumberOfVertices = c.N;
  dp.NumberOfThreads = 1;
  const MedialAxisDensityResult density = MedialAxisDensity(dp).Run(c.Grid, {}, progress);
  if (density.Reason == StopReason::Error)
  {
    o.Report = "density: " + density.Message;
    return o;
  }
  ClusteringParameters cp;
  cp.NumberOfClusters = c.N;
  cp.NumberOfThreads = 1;
  const ClusteringResult clusters = DiscreteCVD(cp).Run(c.Grid, density.Density, progress);
  if (clusters.Reason == StopReason::Error)
  {
    o.Report = "clustering: " + clusters.Message; // e.g. more components than N
    return o;
  }
  DualParameters up;
  up.NumberOfThreads = 1;
  const DualResult dual =
    DualTetrahedralizer(up).Run(c.Grid, clusters.ClusterId, clusters.Sites, progress);
  if (dual.Reason == StopReason::Error || dual.Mesh.Tets.empty())
  {
    o.Report = "dual: " + dual.Message;
    return o;
  }
  o.Meshed = true;
  const ValidityReport dualReport = CheckTetMesh(dual.Mesh);
  o.DualValid = dualReport.Valid();
  FlipOptimizerParameters fp;
  fp.NumberOfThreads = 1;
  std::vector<std::uint8_t> classes(dual.VertexClasses.size());
  std::transform(dual.VertexClasses.begin(),
    dual.VertexClasses.end(),
    classes.begin(),
    [](VertexClass v) { return static_cast<std::uint8_t>(v); });
  Deadline deadline(20.0);
  const FlipOptimizerResult optimized =
    FlipOptimizer(fp).Run(dual.Mesh, &classes, &c.Grid, deadline);
  o.Finished = optimized.Reason != StopReason::Aborted;
  const ValidityReport report = CheckTetMesh(optimized.Mesh);
  // The optimizer keeps an embedded boundary surface embedded.
  const std::size_t dualCrossings = SurfaceSelfIntersections(dual.Mesh);
  const std::size_t crossings = SurfaceSelfIntersections(optimized.Mesh);
  o.OptimizedValid = optimized.Reason != StopReason::Error && report.Valid() &&
                     (dualCrossings > 0 || crossings == 0);
  o.Report = "dual: " + dualReport.Summary() + ", " + std::to_string(dualCrossings) +
             " surface self-intersections; optimizer (" + ToString(optimized.Reason) +
             "): " + report.Summary() + ", " + std::to_string(crossings) +
             " surface self-intersections";
  o.Seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return o;
}
} // namespace

TEST(RandomVolumes, TheThinAnisotropicBorderVolumeThatHungFinishes)
{
  // A fuzz case of issue 11 (two sheets 4-5 voxels thick and a tube, label 1, cut by the
  // border of a 77^3 grid of 0.5 x 0.5 x 2.5 mm, N = 541): the optimizer ran for minutes (the
  // voxel scans of its huge flat tets and the lens peel's prefixes), the CLI did not finish in
  // 60 s; now about 1 s. The shapes are those of the fuzzer's volume, in voxel indices.
  Case c;
  GridGeometry& g = c.Grid.Geometry;
  g.Dims = { 77, 77, 77 };
  g.Spacing = { 0.5, 0.5, 2.5 };
  struct Shape
  {
    bool Tube;
    double C[3], Radius, A[3], Thickness;
  };
  const Shape shapes[] = { { false,
                             { 26.40181295709296, 26.90350114032034, 83.53991709322952 },
                             25.462847677553686,
                             { 0.39404319748155414, 0.9023242377840675, 0.17475963042394727 },
                             2.2003826936175743 },
    { true,
      { 82.73812274592142, 68.71507958568057, 64.85349264175673 },
      4.706963788590401,
      { 0.7925657273728446, -0.011488429490885077, 0.6096782625137513 },
      1.5590089560334885 },
    { false,
      { 62.47471169838377, 42.182805681425904, 2.175719259779525 },
      33.7496057872781,
      { 0.9240116265267712, 0.30170326876399506, 0.23489923724965828 },
      2.2739289816532438 } };
  std::vector<std::int32_t> raw(g.NumberOfVoxels(), 0);
  for (const Shape& s : shapes)
  {
    const double reach = s.Radius * 1.5;
    for (int k = 0; k < 77; ++k)
    {
      for (int j = 0; j < 77; ++j)
      {
        for (int i = 0; i < 77; ++i)
        {
          const double dx = i - s.C[0], dy = j - s.C[1], dz = k - s.C[2];
          const double along = dx * s.A[0] + dy * s.A[1] + dz * s.A[2];
          const double r2 = dx * dx + dy * dy + dz * dz;
          const bool inside =
            s.Tube ? r2 - along * along <= s.Thickness * s.Thickness && std::abs(along) <= reach
                   : std::abs(along) <= s.Thickness && r2 <= reach * reach;
          raw[g.Index(i, j, k)] = inside ? 1 : raw[g.Index(i, j, k)];
        }
      }
    }
  }
  c.Grid.SetFromLabels(raw.data(), 0);
  c.N = 541;
  c.Description = "the 77^3 fuzz volume of issue 11";
  const Outcome o = RunChain(c);
  ASSERT_TRUE(o.Meshed) << o.Report;
  EXPECT_TRUE(o.DualValid) << o.Report;
  EXPECT_TRUE(o.OptimizedValid) << o.Report;
  EXPECT_TRUE(o.Finished) << "the optimizer ran for more than 20 s of CPU time";
  std::cout << "chain " << o.Seconds << " s: " << o.Report << "\n";
}

TEST(RandomVolumes, EveryDualAndOptimizedMeshIsValid)
{
  // VOXELTET_RANDOM_VOLUMES overrides the number of volumes (for a longer local run).
  int cases = 100;
  if (const char* env = std::getenv("VOXELTET_RANDOM_VOLUMES"))
  {
    cases = std::max(1, std::atoi(env));
  }
  int meshed = 0, dualInvalid = 0, invalid = 0, unfinished = 0;
  double slowest = 0;
  for (int i = 0; i < cases; ++i)
  {
    const Case c = MakeCase(1000u + static_cast<std::uint32_t>(i));
    const Outcome o = RunChain(c);
    slowest = std::max(slowest, o.Seconds);
    if (std::getenv("VOXELTET_RANDOM_VOLUMES_VERBOSE"))
    {
      std::cout << c.Description << ": " << o.Seconds << " s, " << o.Report << "\n";
    }
    if (!o.Meshed)
    {
      continue;
    }
    ++meshed;
    dualInvalid += !o.DualValid;
    invalid += !o.OptimizedValid;
    unfinished += !o.Finished;
    EXPECT_TRUE(o.DualValid) << c.Description << "\n" << o.Report;
    EXPECT_TRUE(o.OptimizedValid) << c.Description << "\n" << o.Report;
    EXPECT_TRUE(o.Finished) << "the optimizer ran for more than 20 s of CPU time: "
                            << c.Description;
  }
  std::cout << cases << " volumes, " << meshed << " meshed: " << dualInvalid
            << " invalid dual meshes, " << invalid << " invalid optimized meshes, " << unfinished
            << " optimizer runs over 20 s of CPU time; slowest chain " << slowest << " s\n";
  // Most volumes must reach the optimizer (the others: more components than N, refused).
  EXPECT_GE(meshed, cases * 3 / 4);
}
