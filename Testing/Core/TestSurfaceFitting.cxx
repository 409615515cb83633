// Surface fitting through the core chain (density -> clustering -> dual -> optimizer, the
// defaults, one thread), Documentation/Algorithm.md section 5.1: the boundary and interface
// vertices of exactly known shapes lie on the exact surface to a fraction of a voxel, the
// volumes are kept to 0.5 %, the mesh stays valid and the sphere's minimal dihedral angle stays
// above 30 degrees. Without the fit (FitSurface off) the same vertices sit on the voxel faces.
#include "Common/MeshValidity.h"
#include "Common/Misclassification.h"
#include "Common/SyntheticVolumes.h"
#include "Dual/DualTetrahedralizer.h"
#include "Flips/FlipOptimizer.h"
#include "Flips/SurfaceFitting.h"
#include "Flips/TetTopology.h"
#include "MeshMeasures.h"
#include "SampleMeshes.h"
#include "Surface/GreyIsoSurface.h"
#include "Surface/SmoothLabelSurface.h"
#include "SurfaceAccuracy.h"
#include "SurfaceTestUtilities.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <set>

using namespace voxeltet;
using namespace voxeltet::surfacetest;

namespace
{
struct Chain
{
  DualResult Dual;
  std::vector<std::uint8_t> Classes;
  FlipOptimizerResult Optimized;
};

/// The dual of the grid at n vertices, then the optimizer (with a target: instead of the
/// labels' smooth surface).
Chain RunChain(const LabelGrid& grid, int n, bool fit, const SurfaceTarget* target = nullptr)
{
  Chain c;
  Progress progress;
  c.Dual = MakeDualMesh(grid, n);
  for (VertexClass v : c.Dual.VertexClasses)
  {
    c.Classes.push_back(static_cast<std::uint8_t>(v));
  }
  FlipOptimizerParameters fp;
  fp.NumberOfThreads = 1;
  fp.FitSurface = fit;
  c.Optimized = FlipOptimizer(fp).Run(c.Dual.Mesh, &c.Classes, &grid, progress, target);
  return c;
}

/// Vertices with tets of material a and either material b, or (b = Outside) a domain-boundary
/// face.
std::vector<int> SurfaceVertices(const TetMesh& mesh, std::int32_t a, std::int32_t b)
{
  TetTopology topo(mesh);
  std::vector<int> list;
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    const std::vector<std::int32_t> m = MaterialsAround(topo, v);
    if (std::count(m.begin(), m.end(), a) && std::count(m.begin(), m.end(), b))
    {
      list.push_back(v);
    }
  }
  return list;
}

Spread DistancesInVoxels(const TetMesh& mesh,
  const std::vector<int>& vertices,
  const SignedDistance& exact,
  double voxel)
{
  std::vector<double> d;
  for (int v : vertices)
  {
    d.push_back(exact(mesh.Points[v]) / voxel);
  }
  return SpreadOf(d);
}

double VolumeErrorPercent(const TetMesh& mesh, int material, int materials, double exact)
{
  return 100.0 * (MaterialVolumes(mesh, materials)[material] - exact) / exact;
}

void ExpectFitted(const Chain& c,
  const LabelGrid& grid,
  const SignedDistance& exact,
  double exactVolume,
  const std::string& what)
{
  SCOPED_TRACE(what);
  const TetMesh& mesh = c.Optimized.Mesh;
  const double voxel = grid.Geometry.Spacing[0];
  const std::vector<int> boundary = SurfaceVertices(mesh, Outside, 0);
  const Spread before =
    DistancesInVoxels(c.Dual.Mesh, SurfaceVertices(c.Dual.Mesh, Outside, 0), exact, voxel);
  const Spread after = DistancesInVoxels(mesh, boundary, exact, voxel);
  // The optimizer keeps the vertex ids: a vertex beyond half a voxel must have been as far in
  // the dual already (out of the fit's reach of two voxels, or a corner).
  std::size_t far = 0, madeFar = 0;
  for (int v : boundary)
  {
    const double d = std::abs(exact(mesh.Points[v])) / voxel;
    far += d > 0.5;
    // 0.52: the chord compensation (at most 1/8 voxel beyond the target) may carry a vertex
    // that the dual left just inside half a voxel a little past it (torus 100^3: 0.5002).
    madeFar += d > 0.52 && d > std::abs(exact(c.Dual.Mesh.Points[v])) / voxel + 1e-9;
  }
  const double volume = VolumeErrorPercent(mesh, 0, 1, exactVolume);
  std::cout << what << ": " << mesh.Points.size() << " vertices, boundary vertices signed distance"
            << " (voxel) dual mean " << before.Mean << " max " << before.MaxAbs << ", fitted mean "
            << after.Mean << " max " << after.MaxAbs << " rms " << after.Rms << " (" << far
            << " beyond 0.5); volume error " << volume << " %; min dihedral "
            << c.Optimized.After.Q1.Min << " deg; fit moves " << c.Optimized.SurfaceFitMoves
            << "\n";
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  EXPECT_LE(std::abs(after.Mean), 0.1);
  EXPECT_EQ(madeFar, 0u);
  EXPECT_LE(far, boundary.size() / 200);
  EXPECT_GT(after.Count, 50u);
}
} // namespace

TEST(SurfaceFitting, SphereVerticesLieOnTheSphere)
{
  const double exactVolume = 4.0 / 3.0 * M_PI * 1e6;
  for (const auto& [n, vertices] : { std::pair<int, int>{ 40, 500 }, { 60, 1500 }, { 100, 4000 } })
  {
    const LabelGrid grid = MakeVolume("sphere", n);
    const Chain c = RunChain(grid, vertices, true);
    ExpectFitted(c, grid, Sphere(100.0), exactVolume, "sphere " + std::to_string(n));
    EXPECT_GE(c.Optimized.After.Q1.Min, 30.0);
    const SphereHausdorff h = HausdorffToSphere(c.Optimized.Mesh, { 0, 0, 0 }, 100.0, 1.0);
    std::cout << "  Hausdorff to the sphere " << h.Hausdorff / grid.Geometry.Spacing[0]
              << " voxel\n";
    EXPECT_LE(h.Hausdorff, 0.5 * grid.Geometry.Spacing[0]);
    if (n == 100)
    {
      // Measured -0.11 % (+0.13 % before: the chord compensation measured on the current
      // corners swung between too little and too much).
      EXPECT_LT(std::abs(VolumeErrorPercent(c.Optimized.Mesh, 0, 1, exactVolume)), 0.25);
    }
  }
}

TEST(SurfaceFitting, TorusVerticesLieOnTheTorus)
{
  const double exactVolume = 2.0 * M_PI * M_PI * 60.0 * 28.0 * 28.0;
  for (const auto& [n, vertices] : { std::pair<int, int>{ 50, 800 }, { 80, 2000 }, { 100, 3000 } })
  {
    const LabelGrid grid = MakeVolume("torus", n);
    const Chain c = RunChain(grid, vertices, true);
    ExpectFitted(c, grid, Torus(), exactVolume, "torus " + std::to_string(n));
    const double voxel = grid.Geometry.Spacing[0];
    const SurfaceAccuracy a =
      MeasureSurfaceAccuracy(c.Optimized.Mesh, ExactTorus(60, 28, 0.25 * voxel), 0.25 * voxel);
    std::cout << "  Hausdorff to the torus " << a.Hausdorff / voxel << " voxel (mesh to surface "
              << a.MeshToSurface / voxel << ", surface to mesh " << a.SurfaceToMesh / voxel
              << ")\n";
    // The 0.5 voxel at every size. Measured 0.487 / 0.441 / 0.476 (2026-12-23, the
    // push of the boundary sites and the dual's pit fill); before, with the push: 0.62 / 2.42
    // / 2.98, a site 2.7-3 voxels deep left on the dual's boundary (Algorithm.md section 4,
    // step 4) and one the optimizer's boundary peel exposed; without the push 0.84 / 2.72 /
    // 0.48.
    EXPECT_LE(a.Hausdorff, 0.5 * voxel);
    if (n == 100)
    {
      // Measured +0.02 % (2026-12-23; -0.05 % without the push of the boundary sites, -0.12 %
      // before the relaxed moves and the corner-projected chords).
      EXPECT_LT(std::abs(VolumeErrorPercent(c.Optimized.Mesh, 0, 1, exactVolume)), 0.25);
    }
  }
}

TEST(SurfaceFitting, WithoutTheFitTheVerticesStayOnTheVoxelFaces)
{
  const LabelGrid grid = MakeVolume("sphere", 60);
  const Chain c = RunChain(grid, 1500, false);
  EXPECT_EQ(c.Optimized.SurfaceFitMoves, 0u);
  const double voxel = grid.Geometry.Spacing[0];
  const TetMesh& mesh = c.Optimized.Mesh;
  // Without the fit the boundary vertices stay where the dual put them or slide on the input's
  // surface: the dual's sites at their voxel faces' means, pushed out towards their outermost
  // face (Documentation/Algorithm.md section 4; measured 2026-12-23: mean 0.055 voxel outside
  // the sphere, the means alone were inscribed in the staircase, below -0.1).
  const Spread s = DistancesInVoxels(mesh, SurfaceVertices(mesh, Outside, 0), Sphere(100.0), voxel);
  std::cout << "sphere 60 without the fit: mean " << s.Mean << " max " << s.MaxAbs << "\n";
  EXPECT_GT(s.Mean, -0.1); // no longer inscribed
  EXPECT_LT(s.Mean, 0.1);
}

TEST(SurfaceFitting, NestedSpheresInterfaceAndVolumes)
{
  const LabelGrid grid = MakeVolume("two-materials", 80);
  const Chain c = RunChain(grid, 3000, true);
  const TetMesh& mesh = c.Optimized.Mesh;
  const double voxel = grid.Geometry.Spacing[0];
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const Spread inner = DistancesInVoxels(mesh, SurfaceVertices(mesh, 0, 1), Sphere(50.0), voxel);
  const Spread outer =
    DistancesInVoxels(mesh, SurfaceVertices(mesh, Outside, 1), Sphere(100.0), voxel);
  const double ball = 4.0 / 3.0 * M_PI * 50.0 * 50.0 * 50.0;
  const double shell = 4.0 / 3.0 * M_PI * 1e6 - ball;
  const double e0 = VolumeErrorPercent(mesh, 0, 2, ball),
               e1 = VolumeErrorPercent(mesh, 1, 2, shell);
  const double dual0 = VolumeErrorPercent(c.Dual.Mesh, 0, 2, ball);
  std::vector<double> interface;
  for (int v : SurfaceVertices(mesh, 0, 1))
  {
    interface.push_back(std::abs(Sphere(50.0)(mesh.Points[v])) / voxel);
  }
  std::sort(interface.begin(), interface.end());
  const double p95 = interface[interface.size() * 95 / 100];
  std::cout << "nested spheres: interface mean " << inner.Mean << " 95 % " << p95 << " max "
            << inner.MaxAbs << " voxel, boundary mean " << outer.Mean << " max " << outer.MaxAbs
            << "; volume errors " << e0 << " % (dual " << dual0 << " %), " << e1
            << " %; min dihedral " << c.Optimized.After.Q1.Min << "\n";
  // 95 % of the interface vertices within a quarter voxel; the others are vertices the
  // boundary enhancement made interface vertices by relabelling tets (up to 4 voxels away).
  EXPECT_LE(p95, 0.25);
  // The quarter voxel, vertex by vertex (measured 2026-12-24, session 10): 479 of the
  // 494 within it; 13 at 0.25-0.33 voxel, where the target itself lies 0.16-0.25 voxel outside
  // the sphere (the labels of a radius of 18 voxels) and the chord compensation adds the rest;
  // 2 interior vertices of the dual that the enhancement's relabel put on the interface 3.3
  // and 3.8 voxels out, with no target within the fit's two voxels.
  const std::vector<int> dualInterface = SurfaceVertices(c.Dual.Mesh, 0, 1);
  std::size_t within = 0;
  double farthestOfTheDuals = 0;
  for (int v : SurfaceVertices(mesh, 0, 1))
  {
    const double d = std::abs(Sphere(50.0)(mesh.Points[v])) / voxel;
    within += d <= 0.25;
    if (std::binary_search(dualInterface.begin(), dualInterface.end(), v))
    {
      farthestOfTheDuals = std::max(farthestOfTheDuals, d);
    }
  }
  std::cout << "  " << within << " of " << interface.size()
            << " interface vertices within 0.25 voxel; the dual's interface vertices at most "
            << farthestOfTheDuals << " voxel\n";
  EXPECT_GE(within, interface.size() * 96 / 100);
  EXPECT_LE(farthestOfTheDuals, 0.36);
  EXPECT_LE(std::abs(inner.Mean), 0.1);
  EXPECT_LE(std::abs(outer.Mean), 0.1);
  EXPECT_LT(std::abs(e1), 0.5);
  // The inner ball (494 interface vertices on a radius of 18 voxels): measured -0.74 % against
  // the dual's -2.02 % (-1.18 % before the chord compensation took the triangles' corners on
  // the target: measured on the current corners, it settled near 3/7 of the chord gap instead
  // of 3/4). Most of it is the labels': the ball's 25064 voxels hold 0.448 % less than the
  // exact ball, and the target keeps the voxels' volume (the target lying 0.024 voxel inside
  // on average there). Against the voxels' volume the ball is at -0.3 %; the rest is the chord
  // gap the compensation leaves and vertices the quality bound holds back. The interface flips'
  // volume budget, the relabel and the enhancement move at most 0.03 % of it (CLI, each off).
  EXPECT_LT(std::abs(e0), 0.9);
  double voxels = 0;
  for (const std::int32_t m : grid.Material)
  {
    voxels += m == 0 ? grid.Geometry.VoxelVolume() : 0.0;
  }
  const double e0Voxels = VolumeErrorPercent(mesh, 0, 2, voxels);
  std::cout << "  inner ball against its voxels' volume " << e0Voxels << " %\n";
  EXPECT_LT(std::abs(e0Voxels), 0.5);
  EXPECT_LT(std::abs(e0), 0.45 * std::abs(dual0));
}

TEST(SurfaceFitting, FourMaterialCornersGoOntoTheTargetsPoint)
{
  // A cube of three labels (x < 0; x > 0 and y < 0; x > 0 and y > 0) in background: the
  // three-label line x = y = 0 ends on the top and bottom faces in points where four materials
  // meet (the three labels and the background). The fit moves a vertex where exactly four
  // materials meet onto the target's point where their four functions are equal (where the
  // quality bound lets it); the dual leaves it a third of a voxel inside the voxel faces.
  const LabelGrid grid = MakeCentredGrid({ 32, 32, 32 },
    [](double x, double y, double z) -> long long
    {
      const bool in = std::max({ std::abs(x), std::abs(y), std::abs(z) }) < 11;
      return !in ? 0 : x < 0 ? 1 : y < 0 ? 2 : 3;
    });
  const SmoothLabelSurface target(grid, 1.0);
  // The distance (voxels) of every four-material vertex from its projection onto the point.
  auto distances = [&](const TetMesh& mesh)
  {
    TetTopology topo(mesh);
    std::vector<double> d;
    for (int v = 0; v < topo.NumberOfPoints(); ++v)
    {
      const std::vector<std::int32_t> m = MaterialsAround(topo, v);
      Vec3 q;
      if (m.size() == 4 && target.ProjectOntoCurve(m, topo.Point(v), 2.0, q))
      {
        const Vec3 e{ q[0] - topo.Point(v)[0], q[1] - topo.Point(v)[1], q[2] - topo.Point(v)[2] };
        d.push_back(std::sqrt(e[0] * e[0] + e[1] * e[1] + e[2] * e[2]));
      }
    }
    return d;
  };
  const Chain c = RunChain(grid, 800, true);
  const std::vector<double> dual = distances(c.Dual.Mesh), fitted = distances(c.Optimized.Mesh);
  auto onPoint = [](const std::vector<double>& d)
  { return std::count_if(d.begin(), d.end(), [](double x) { return x < 0.05; }); };
  std::cout << "four-material corners: dual " << dual.size() << ", " << onPoint(dual)
            << " within 0.05 voxel of their point; fitted " << fitted.size() << ", "
            << onPoint(fitted) << "; min dihedral " << c.Optimized.After.Q1.Min << "\n";
  EXPECT_TRUE(CheckTetMesh(c.Optimized.Mesh).Valid()) << CheckTetMesh(c.Optimized.Mesh).Summary();
  ASSERT_GE(fitted.size(), 2u);
  // Measured: the dual's two corners 0.36 voxel from their point; the fit takes one onto it,
  // the quality bound refuses the other (its star's worst tet, 28 deg, would lose 1.3 deg).
  EXPECT_EQ(onPoint(dual), 0);
  EXPECT_GE(2 * onPoint(fitted), static_cast<std::ptrdiff_t>(fitted.size()));
}

TEST(SurfaceFitting, TheFitCoversTheVoxelsOfAThinPlate)
{
  // A thin plate (60^3, N 2000): with the fit's floor at the optimizer's whole target and the
  // chord compensation at 1/8 voxel, 4.06 % of the plate's voxel centres lay in no tet; with
  // the floor at 9/16 of it and compensations up to half a voxel, 3.38 %, the quality the same
  // (min dihedral 6.37 deg either way, mean Q4 0.733 -> 0.732; Algorithm.md section 5.1).
  const LabelGrid grid = MakeVolume("thin-plate", 60);
  const Chain c = RunChain(grid, 2000, true);
  const TetMesh& mesh = c.Optimized.Mesh;
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const MeshLabelAgreement a = MeasureLabelAgreement(grid, mesh, 1);
  const double uncovered = static_cast<double>(a.UncoveredVoxels) / a.ForegroundVoxels;
  const QualitySummary q = SummarizeQuality(mesh);
  std::cout << "thin plate 60: " << 100 * uncovered << " % of the voxels in no tet, "
            << 100 * a.Misclassification << " % misclassified; min dihedral " << q.Q1.Min
            << ", mean Q4 " << q.Q4.Mean << "\n";
  EXPECT_LT(uncovered, 0.037);
  EXPECT_GE(q.Q1.Min, 6.0);
  EXPECT_GE(q.Q4.Mean, 0.72);
}

TEST(SurfaceFitting, SkullVerticesLieOnTheTrilinearIsoSurface)
{
  GridGeometry g;
  std::vector<float> values;
  if (!ReadFloatInr(VOXELTET_SKULL_INR, g, values))
  {
    GTEST_SKIP() << "skull_2.9.inr (CGAL demo data) not found";
  }
  LabelGrid labels;
  labels.Geometry = g;
  std::vector<int> binary(values.size());
  for (std::size_t p = 0; p < values.size(); ++p)
  {
    binary[p] = values[p] >= 2.9f ? 1 : 0;
  }
  labels.SetFromLabels(binary.data(), 0);
  const GreyIsoSurface target(g, values, 2.9);
  const double voxel = std::min({ g.Spacing[0], g.Spacing[1], g.Spacing[2] });
  double within[2] = { 0, 0 };
  for (bool fit : { false, true })
  {
    const Chain c = RunChain(labels, 3000, fit, &target);
    const TetMesh& mesh = c.Optimized.Mesh;
    EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
    std::vector<double> distances;
    for (int v : SurfaceVertices(mesh, Outside, 0))
    {
      // First-order distance to {value = iso}: |g - iso| / |grad g|.
      Vec3 gradient;
      const double level = target.PatchLevel(Outside, 0, mesh.Points[v], gradient);
      distances.push_back(
        std::abs(level) / std::hypot(gradient[0], gradient[1], gradient[2]) / voxel);
    }
    std::sort(distances.begin(), distances.end());
    within[fit] = static_cast<double>(std::upper_bound(distances.begin(), distances.end(), 0.25) -
                                      distances.begin()) /
                  distances.size();
    std::cout << "skull, fit " << (fit ? "on" : "off") << ": " << distances.size()
              << " boundary vertices, median distance to the iso-surface "
              << distances[distances.size() / 2] << " voxel, " << 100 * within[fit]
              << " % within 0.25 voxel\n";
    EXPECT_GT(distances.size(), 500u);
  }
  // The thin bones at 3000 vertices: in a few places the dual's surface is more than the fit's
  // two voxels from the iso-surface, and the quality bound holds vertices back (on thin bones a
  // star's other vertices are mostly surface vertices, which the relaxed move does not move).
  // With the bound min(its worst, TargetQuality) 82.4 % lay within 0.25 voxel fitted (of the
  // 402 beyond, 321 refused by the bound); with min(its worst, 9/16 of it) and compensations
  // up to half a voxel 96.8 % (median 0.062 voxel), against 75.7 % unfitted (Algorithm.md 5.1).
  EXPECT_GE(within[1], 0.93);
  EXPECT_GE(within[1], within[0] + 0.08);
}

TEST(SurfaceFitting, GuardedMovesKeepEveryTetPositive)
{
  // The fit alone on the dual of a coarse sphere, with a floor above every tet: no move may
  // lower any star's worst quality, and the mesh stays valid.
  const LabelGrid grid = MakeVolume("sphere", 40);
  const Chain c = RunChain(grid, 500, false);
  TetTopology topo(c.Dual.Mesh);
  topo.EnableSurfaceGuard();
  const SmoothLabelSurface target(grid, 1.0);
  SurfaceFittingParameters p;
  p.Floor = 180.0;
  p.Radius = 2.0 * grid.Geometry.Spacing[0];
  const MeasureStats q0 = SummarizeQuality(c.Dual.Mesh).Q1;
  const SurfaceFittingResult r = FitSurfaceVertices(topo, target, &c.Classes, p);
  const TetMesh fitted = topo.ToMesh();
  EXPECT_GT(r.Moved.size(), 0u);
  EXPECT_TRUE(CheckTetMesh(fitted).Valid());
  EXPECT_GE(SummarizeQuality(fitted).Q1.Min, q0.Min - 1e-9);
}

TEST(SurfaceFitting, RelaxedMovesReachMoreAndKeepTheBound)
{
  // The fit alone on the dual of a sphere with the optimizer's floor (40 deg): a move the
  // floor refuses is retried with the free vertices of the tets it spoils relaxed. More
  // vertices reach the target than without, the mesh stays valid, and no star falls below
  // min(its worst, floor): the mesh's worst tet is no worse than min(its worst before, floor).
  const LabelGrid grid = MakeVolume("sphere", 60);
  const Chain c = RunChain(grid, 1500, false);
  const SmoothLabelSurface target(grid, 1.0);
  const double before = SummarizeQuality(c.Dual.Mesh).Q1.Min;
  std::size_t reached[2] = { 0, 0 };
  for (bool relax : { false, true })
  {
    TetTopology topo(c.Dual.Mesh);
    topo.EnableSurfaceGuard();
    SurfaceFittingParameters p;
    p.Floor = 40.0;
    p.Radius = 2.0 * grid.Geometry.Spacing[0];
    p.Relax = relax;
    const SurfaceFittingResult r = FitSurfaceVertices(topo, target, &c.Classes, p);
    const TetMesh fitted = topo.ToMesh();
    const double after = SummarizeQuality(fitted).Q1.Min;
    reached[relax] = r.Reached;
    std::cout << "relax " << relax << ": reached " << r.Reached << " partial " << r.Partial
              << " refused " << r.Refused << " relaxed " << r.Relaxed << "; min dihedral " << before
              << " -> " << after << "\n";
    EXPECT_TRUE(CheckTetMesh(fitted).Valid()) << CheckTetMesh(fitted).Summary();
    EXPECT_GE(after, std::min(before, 40.0) - 1e-9);
    EXPECT_EQ(r.Relaxed > 0, relax);
  }
  EXPECT_GT(reached[1], reached[0]);
}

namespace
{
/// A target that counts the projections asked of it (any thread).
class CountingTarget : public SurfaceTarget
{
public:
  explicit CountingTarget(const SurfaceTarget& target)
    : Target(target)
  {
  }
  bool ProjectOntoPatch(std::int32_t a,
    std::int32_t b,
    const Vec3& p,
    double radius,
    Vec3& out) const override
  {
    ++this->Calls;
    return this->Target.ProjectOntoPatch(a, b, p, radius, out);
  }
  bool ProjectOntoCurve(const std::vector<std::int32_t>& materials,
    const Vec3& p,
    double radius,
    Vec3& out) const override
  {
    ++this->Calls;
    return this->Target.ProjectOntoCurve(materials, p, radius, out);
  }
  mutable std::atomic<std::size_t> Calls{ 0 };

private:
  const SurfaceTarget& Target;
};
} // namespace

TEST(SurfaceFitting, TheLaterSweepsMoveTowardTheFirstSweepsGoals)
{
  // The fit alone on the dual of a sphere, at the optimizer's floor: the sweeps after the
  // first move the vertices whose star changed toward the goals the first sweep found, without
  // asking the target again (section 5.1). Four sweeps ask the same projections as one, and
  // place more vertices; the mesh stays valid.
  const LabelGrid grid = MakeVolume("sphere", 60);
  const Chain c = RunChain(grid, 1500, false);
  const SmoothLabelSurface target(grid, 1.0);
  std::size_t calls[2] = { 0, 0 }, placed[2] = { 0, 0 };
  for (int run = 0; run < 2; ++run)
  {
    TetTopology topo(c.Dual.Mesh);
    topo.EnableSurfaceGuard();
    SurfaceFittingParameters p;
    p.Floor = SurfaceFit::FloorFraction * 40.0;
    p.Radius = 2.0 * grid.Geometry.Spacing[0];
    p.Sweeps = run == 0 ? 1 : 4;
    const CountingTarget counting(target);
    const SurfaceFittingResult r = FitSurfaceVertices(topo, counting, &c.Classes, p);
    calls[run] = counting.Calls;
    placed[run] = r.Reached + r.Partial;
    std::cout << p.Sweeps << " sweeps: " << calls[run] << " projections, reached " << r.Reached
              << " partial " << r.Partial << " refused " << r.Refused << "\n";
    const TetMesh fitted = topo.ToMesh();
    EXPECT_TRUE(CheckTetMesh(fitted).Valid()) << CheckTetMesh(fitted).Summary();
  }
  EXPECT_GT(calls[0], 0u);
  EXPECT_EQ(calls[1], calls[0]);
  EXPECT_GT(placed[1], placed[0]);
}

namespace
{
/// A ball of radius 20 voxels in a 48^3 grid, cut by the plane x = 0 into two labels: their
/// interface meets the boundary on a junction curve (the equator).
LabelGrid SplitBall()
{
  LabelGrid grid;
  grid.Geometry.Dims = { 48, 48, 48 };
  grid.Geometry.Spacing = { 1.0, 1.0, 1.0 };
  std::vector<long long> labels(grid.Geometry.NumberOfVoxels());
  for (int k = 0; k < 48; ++k)
    for (int j = 0; j < 48; ++j)
      for (int i = 0; i < 48; ++i)
      {
        const double x = i - 23.5, y = j - 23.5, z = k - 23.5;
        labels[grid.Geometry.Index(i, j, k)] = x * x + y * y + z * z < 400.0 ? (x < 0 ? 1 : 2) : 0;
      }
  grid.SetFromLabels(labels.data(), 0);
  return grid;
}

std::vector<double> VoxelVolumes(const LabelGrid& grid)
{
  std::vector<double> v(grid.NumberOfMaterials(), 0.0);
  for (const std::int32_t m : grid.Material)
  {
    if (m != Outside)
    {
      v[m] += grid.Geometry.VoxelVolume();
    }
  }
  return v;
}
} // namespace

TEST(SurfaceFitting, SlidingVerticesKeepTheVolumes)
{
  // Without the fit and with every other operation that changes a volume off, the smoothing's
  // slides are all that is left besides the interior flips (which keep volumes exactly): a
  // patch vertex slides on the input's surface and then drops the component of its step along
  // its star's volume gradient (Algorithm.md section 5). The ball (48^3, N 800) has patch
  // vertices only: its volume is kept to rounding; the split ball, whose equator's curve
  // vertices slide on their polyline uncorrected, loses much less than before.
  for (const bool split : { false, true })
  {
    SCOPED_TRACE(split ? "split ball" : "ball");
    const LabelGrid grid = split ? SplitBall() : MakeVolume("sphere", 48);
    const int materials = split ? 2 : 1;
    Progress progress;
    const DualResult dual = MakeDualMesh(grid, 800);
    std::vector<std::uint8_t> classes;
    for (VertexClass v : dual.VertexClasses)
    {
      classes.push_back(static_cast<std::uint8_t>(v));
    }
    FlipOptimizerParameters fp;
    fp.NumberOfThreads = 1;
    fp.FitSurface = false;
    fp.BoundaryFlips = false;
    fp.RemoveBoundarySlivers = false;
    fp.RelabelInterfaceSlivers = false;
    fp.BoundaryEnhancement = false;
    const FlipOptimizerResult r = FlipOptimizer(fp).Run(dual.Mesh, &classes, &grid, progress);
    EXPECT_TRUE(CheckTetMesh(r.Mesh).Valid()) << CheckTetMesh(r.Mesh).Summary();
    const std::vector<double> before = MaterialVolumes(dual.Mesh, materials);
    const std::vector<double> after = MaterialVolumes(r.Mesh, materials);
    std::size_t moved = 0;
    for (std::size_t v = 0; v < r.Mesh.Points.size(); ++v)
    {
      moved += !(r.Mesh.Points[v] == dual.Mesh.Points[v]);
    }
    std::cout << (split ? "split ball" : "ball") << ", slides only: " << moved
              << " vertices moved; min dihedral " << r.After.Q1.Min << "; volumes";
    for (int m = 0; m < materials; ++m)
    {
      std::cout << " " << before[m] << " -> " << after[m];
    }
    std::cout << "\n";
    EXPECT_GT(moved, 100u);
    // Measured: the ball within rounding; the split ball -0.038 % and -0.027 % (-0.64 % and
    // -1.87 % when the patch vertices slid uncorrected).
    for (int m = 0; m < materials; ++m)
    {
      EXPECT_LT(std::abs(after[m] - before[m]), (split ? 0.001 : 1e-9) * before[m])
        << "material " << m;
    }
  }
}

TEST(SurfaceFitting, CurveVerticesCompensateTheirChords)
{
  // The split ball at N 2000 with the optimizer's defaults: each half's volume against its
  // voxels'. The equator's curve vertices take the chord compensation of their surface
  // triangles (each on its own patch) as patch vertices do: measured here -0.040 % and
  // -0.015 %; through the CLI (one thread) -0.11 % and -0.09 % without it, -0.04 % and -0.02 %
  // with it (Algorithm.md section 5.1). Since the thickness-adaptive scale (session 20), which
  // lowers sigma at the half balls' poles where the interface meets the boundary (a 90 degree
  // wedge is thin near its edge): -0.042 % / +0.015 % -> -0.075 % / -0.020 % (bound 0.06 % ->
  // 0.08 %), misclassified 0.083 -> 0.104 %, min dihedral 22.63 -> 22.72 deg. With the stalled
  // queue passes and the final sweep's four passes (session 20) beside it: -0.0817 % / -0.0185 %,
  // 0.083 % misclassified, 22.31 deg (bound 0.08 % -> 0.09 %).
  const LabelGrid grid = SplitBall();
  const Chain c = RunChain(grid, 2000, true);
  const TetMesh& mesh = c.Optimized.Mesh;
  EXPECT_TRUE(CheckTetMesh(mesh).Valid()) << CheckTetMesh(mesh).Summary();
  const std::vector<double> voxels = VoxelVolumes(grid);
  const std::vector<double> volumes = MaterialVolumes(mesh, 2);
  const MeshLabelAgreement a = MeasureLabelAgreement(grid, mesh, 1);
  std::cout << "split ball 2000: volume errors " << 100 * (volumes[0] / voxels[0] - 1) << " %, "
            << 100 * (volumes[1] / voxels[1] - 1) << " %; misclassified "
            << 100 * a.Misclassification << " %; min dihedral " << c.Optimized.After.Q1.Min << "\n";
  for (int m = 0; m < 2; ++m)
  {
    EXPECT_LT(std::abs(volumes[m] / voxels[m] - 1), 0.0009) << "material " << m;
  }
  EXPECT_GE(c.Optimized.After.Q1.Min, 15.0); // 17.44 deg with or without it
}

TEST(SurfaceFitting, SlidesAlongTheTargetKeepEachVertexOffset)
{
  // SurfaceFit::BeginSlides (Algorithm.md section 5, mean quality): on the split ball after the
  // optimizer, every patch or curve vertex x whose target point q is found slides: a trial p
  // goes to the target's point near p plus x - q, checked here against the same target asked
  // directly; p = x stays x; an interior vertex is refused (-1); after EndSlides a patch vertex
  // is left alone (0) as before.
  const LabelGrid grid = SplitBall();
  const Chain c = RunChain(grid, 2000, true);
  TetTopology topo(c.Optimized.Mesh);
  const double scale = FlipOptimizerParameters{}.SurfaceSmoothingScale;
  SurfaceFit fit(nullptr, &grid, scale);
  const SmoothLabelSurface target(grid, scale, true);
  const double radius = 2.0 * grid.Geometry.Spacing[0];
  const auto project = [&](const std::vector<std::int32_t>& m, const Vec3& p, Vec3& out)
  {
    return m.size() == 2 ? target.ProjectOntoPatch(m[0], m[1], p, radius, out)
                         : target.ProjectOntoCurve(m, p, radius, out);
  };
  fit.BeginSlides(topo);
  std::size_t patch = 0, curve = 0, interior = 0;
  int somePatch = -1;
  for (int v = 0; v < topo.NumberOfPoints(); ++v)
  {
    if (topo.VertexTets(v).empty())
    {
      continue;
    }
    const std::vector<std::int32_t> m = MaterialsAround(topo, v);
    const Vec3 x = topo.Point(v);
    Vec3 p = x;
    if (m.size() == 1)
    {
      interior += 1;
      EXPECT_EQ(fit.KeepOnTarget(topo, v, p), -1);
      continue;
    }
    Vec3 q;
    if (m.size() > 3 || !project(m, x, q))
    {
      continue;
    }
    ASSERT_EQ(fit.KeepOnTarget(topo, v, p), 1);
    EXPECT_LT(Distance(p, x), 1e-9) << "vertex " << v;
    // A trial a third of a voxel away: the target's point there, plus the vertex's offset.
    Vec3 trial = { x[0] + 0.2, x[1] - 0.15, x[2] + 0.2 }, there;
    Vec3 moved = trial;
    ASSERT_EQ(fit.KeepOnTarget(topo, v, moved), project(m, trial, there) ? 1 : -1);
    if (project(m, trial, there))
    {
      const Vec3 expected = Axpy(1.0, Sub(x, q), there);
      EXPECT_LT(Distance(moved, expected), 1e-9) << "vertex " << v;
    }
    (m.size() == 2 ? patch : curve) += 1;
    somePatch = m.size() == 2 ? v : somePatch;
  }
  fit.EndSlides();
  std::cout << "slides: " << patch << " patch, " << curve << " curve vertices; " << interior
            << " interior\n";
  EXPECT_GT(patch, 500u);
  EXPECT_GT(curve, 20u);
  ASSERT_GE(somePatch, 0);
  Vec3 p = Axpy(1.0, Vec3{ 0.2, 0.0, 0.0 }, topo.Point(somePatch));
  EXPECT_EQ(fit.KeepOnTarget(topo, somePatch, p), 0);
}
