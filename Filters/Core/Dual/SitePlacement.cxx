// PushBoundarySites (SitePlacement.h): two scans of the background faces of the domain voxels
// (ForEachBackgroundFace), the first summing each cluster's outward normal, the second finding
// its face farthest along that normal (and keeping the faces of the protrusion candidates).
//
// Why (Documentation/Algorithm.md section 4): a boundary site is the mean of beta_p over its
// cluster (paper eq. 11), and on a convex part that mean lies inside the voxels: by half a voxel
// for a cluster of 2-3 voxels round an edge of a tube 2 voxels thick. The dual's boundary
// triangles join the sites, so the voxel centres next to the background fell outside the mesh:
// on JHU 2 mm at N 5000, 12.6 % of the foreground voxels were in no tet of the dual, 18 % of
// the voxels with a background face and 45 % of those with three. On a flat part the faces lie
// on one plane through the mean and nothing moves. The faces on the image border do not count:
// the border cuts the domain along exact planes, not a sampled surface, and a site pushed off
// them at the box's edges left flat tets there (a sandwich of labels filling the image,
// TestInterfaceFlips: min dihedral 10.98 -> 1.88 deg).
//
// A cluster across a part thinner than itself (a sheet of 1-3 voxels) has faces on both sides
// that cancel in its net normal: when the net normal is under a quarter of the face area, it
// goes to one of the two faces of the axis with the most area on both sides, the + face for an
// even cluster id, the - face for an odd one, so that the sheet's sites lie on both faces and
// its tets span it. Before, every site of such a sheet lay on its mid-plane: no tet there, the
// sites left out (a 1-voxel sheet beside a ball: the sheet at 0.21-0.28 of its volume), or no
// tetrahedron at all (fuzz seed 3 volume 309: a slab 3 voxels thick, all 39 sites coplanar).
//
// A cluster that wraps a protrusion's end (the armadillo's tail tip, 41 voxels round a rod 5
// voxels across) has its site, the mean of its boundary points, a voxel and a half back from
// the end, and the dual's triangles from it to the rod's next sites cut the end off; the push
// of one voxel's chord stops short, and the end's normals nearly cancel (0.20 of the area), so
// the thin-part rule sent it one voxel sideways. Such a cluster (normals over a cone, faces
// reaching beyond the push, no sheet) puts its site at its faces farthest along its mean normal.
// An end split between two or more such clusters, none reaching beyond the push along its own
// normal, slides them along the group's normal onto the end (SharedEnds).
#include "Dual/SitePlacement.h"

#include "Common/Vec3.h"

#include <algorithm>
#include <array>
#include <cmath>

namespace voxeltet
{
namespace dual
{
namespace
{
// The fraction of the way to the farthest face that a site moves (a site of a thin part's
// cluster: all of it, to one face). The farthest face of a cluster on a smooth oblique surface
// is a tip of the staircase, about 0.3 voxel beyond the surface: with the whole way the dual of
// the 100-unit sphere (4000 sites) lay 0.34 voxel outside it on average and its fitted volume
// was 0.87 % short (the optimizer's fit then misjudged it); 0.45 keeps it at 0.09 voxel and
// 0.41 % (SurfaceFitting tests), 0.5 gave 0.55 % on the nested spheres' shell.
constexpr double PushFraction = 0.45;
// A cluster whose background faces' normals sum to less than this fraction of their area lies
// across a thin part (faces on both sides).
constexpr double ThinPartRatio = 0.25;
// A cluster whose background faces' normals sum to less than this fraction of their area spans
// a half ball of normals or more (a spherical cap of half-angle t: (1 + cos t) / 2): where the
// faces also reach beyond one voxel's chord along the mean normal, it holds a protrusion's end.
// A block's corner (0.58) is none: with 0.7 TestEdgeContraction's block cube went worse.
constexpr double TipRatio = 0.5;
// A cluster with at least this share of its background face area on the two opposed sides of
// one axis lies across a sheet or a tube (a tube's middle: 0.5), not on a protrusion's end (the
// armadillo's tail tip: 0.33).
constexpr double SheetShare = 0.4;
// A group of clusters sharing a protrusion's end (SharedEnds) slides only when its clusters hold
// at least this many voxels on average: the armadillo's tail and left ear (12-17), not the thin
// tracts of the 2 mm JHU atlas at N 5000 (4-7 voxels per cluster: at 8, two of its groups slid
// and it lost 0.22 point of misclassification, at no limit 0.54).
constexpr std::int32_t SharedEndVoxels = 10;

// Calls f(cluster, voxel centre (grid coordinates), axis, side) for every face of a domain voxel
// whose neighbour across it is outside the domain, or beyond the grid when border is set.
template<typename F>
void ForEachBackgroundFace(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  bool border,
  F f)
{
  const GridGeometry& geo = grid.Geometry;
  std::size_t p = 0;
  for (int k = 0; k < geo.Dims[2]; ++k)
    for (int j = 0; j < geo.Dims[1]; ++j)
      for (int i = 0; i < geo.Dims[0]; ++i, ++p)
      {
        if (clusterId[p] < 0 || grid.Material[p] < 0)
        {
          continue;
        }
        const int ijk[3] = { i, j, k };
        for (int a = 0; a < 3; ++a)
        {
          for (int side = -1; side <= 1; side += 2)
          {
            int n[3] = { i, j, k };
            n[a] += side;
            const bool inside = n[a] >= 0 && n[a] < geo.Dims[a];
            if (inside ? grid.Material[geo.Index(n[0], n[1], n[2])] != Outside : !border)
            {
              continue;
            }
            f(clusterId[p], geo.Centre(ijk[0], ijk[1], ijk[2]), a, side);
          }
        }
      }
}

// The length of the chord of a voxel through its centre along the unit vector n.
double VoxelExtent(const Vec3& spacing, const Vec3& n)
{
  double extent = HUGE_VAL;
  for (int a = 0; a < 3; ++a)
  {
    if (n[a] != 0)
    {
      extent = std::min(extent, spacing[a] / std::abs(n[a]));
    }
  }
  return extent;
}

// The unit vector of a ThinAxis code: 2 axis + (1 for the + direction).
Vec3 AxisDirection(std::int8_t code)
{
  Vec3 v{ 0, 0, 0 };
  v[code / 2] = code % 2 == 1 ? 1.0 : -1.0;
  return v;
}

// Per cluster, from its background faces: Normal, the unit area-weighted mean outward normal
// (0 without any faces); ThinAxis, for a cluster whose normals nearly cancel (under
// ThinPartRatio of their area), the + or - direction (even or odd id) of the axis with the most
// area on both sides, as 2 axis + (1 for +), else -1; Tip, set for a cluster whose normals
// spread over a cone (TipRatio) and that is no sheet (SheetShare): its Normal stays the mean
// normal, and ThinAxis is the fallback when it is no protrusion after all (PushBoundarySites).
struct FaceSummary
{
  std::vector<Vec3> Normal;
  std::vector<std::int8_t> ThinAxis;
  std::vector<char> Tip;
  // What a group of clusters sharing a protrusion's end sums (SharedEnds): the net normal, the
  // face area per side (2 axis + (1 for +)), the face and voxel counts.
  std::vector<Vec3> Net;
  std::vector<std::array<double, 6>> SideArea;
  std::vector<std::int32_t> Faces, Voxels;
};

// A protrusion's end (TipRatio, SheetShare and the skin rule) from the summed net normal, the
// face area per side and the face and voxel counts of a cluster or a group of clusters.
bool IsTip(const Vec3& net,
  const std::array<double, 6>& sideArea,
  std::int32_t faces,
  std::int32_t voxels)
{
  double total = 0, opposed = 0;
  for (int a = 0; a < 3; ++a)
  {
    total += sideArea[2 * a] + sideArea[2 * a + 1];
    opposed = std::max(opposed, std::min(sideArea[2 * a], sideArea[2 * a + 1]));
  }
  const double length = Norm(net);
  // A protrusion's end is a skin of boundary voxels: at least one face per two voxels (a
  // gyrus crown's block of 300 voxels is none: with it aal N 5000 left 6 sites out).
  return length > 0 && length < TipRatio * total && 2 * opposed < SheetShare * total &&
         2 * faces >= voxels;
}

FaceSummary SummarizeFaces(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  std::size_t n)
{
  const Vec3& s = grid.Geometry.Spacing;
  const Vec3 area{ s[1] * s[2], s[0] * s[2], s[0] * s[1] };
  FaceSummary f{ std::vector<Vec3>(n, Vec3{ 0, 0, 0 }),
    std::vector<std::int8_t>(n, -1),
    std::vector<char>(n, 0),
    {},
    std::vector<std::array<double, 6>>(n, std::array<double, 6>{}),
    std::vector<std::int32_t>(n, 0),
    std::vector<std::int32_t>(n, 0) };
  std::vector<std::array<double, 6>>& sideArea = f.SideArea;
  std::vector<std::int32_t>&faces = f.Faces, &voxels = f.Voxels;
  ForEachBackgroundFace(grid,
    clusterId,
    false,
    [&](int c, const Vec3&, int a, int side)
    {
      f.Normal[c][a] += side * area[a];
      sideArea[c][2 * a + (side > 0)] += area[a];
      ++faces[c];
    });
  for (std::size_t p = 0; p < clusterId.size(); ++p)
  {
    if (clusterId[p] >= 0 && grid.Material[p] >= 0)
    {
      ++voxels[clusterId[p]];
    }
  }
  f.Net = f.Normal;
  for (std::size_t c = 0; c < n; ++c)
  {
    double total = 0, opposed = 0;
    int axis = -1;
    for (int a = 0; a < 3; ++a)
    {
      total += sideArea[c][2 * a] + sideArea[c][2 * a + 1];
      const double both = std::min(sideArea[c][2 * a], sideArea[c][2 * a + 1]);
      if (both > opposed)
      {
        opposed = both;
        axis = a;
      }
    }
    const double net = Norm(f.Normal[c]);
    f.Tip[c] = IsTip(f.Normal[c], sideArea[c], faces[c], voxels[c]);
    f.Normal[c] = Normalized(f.Normal[c]);
    if (axis >= 0 && net < ThinPartRatio * total)
    {
      f.ThinAxis[c] = static_cast<std::int8_t>(2 * axis + (c % 2 == 0));
      if (!f.Tip[c])
      {
        f.Normal[c] = AxisDirection(f.ThinAxis[c]);
      }
    }
  }
  return f;
}

// The farthest of the faces (centres on the background side, grid coordinates) along the unit
// n from the site.
double Reach(const std::vector<Vec3>& faces, const Vec3& site, const Vec3& n)
{
  double reach = 0;
  for (const Vec3& face : faces)
  {
    reach = std::max(reach, Dot(Sub(face, site), n));
  }
  return reach;
}

// The largest group of the faces (centres) that are linked by steps of at most sqrt 2 of the
// largest spacing (neighbours across an edge or a corner of the staircase; the first group in
// their order on a tie): the faces of one crown, not of two crowns a gap apart.
std::vector<Vec3> LargestGroup(const std::vector<Vec3>& faces, const Vec3& spacing)
{
  const double h = std::max({ spacing[0], spacing[1], spacing[2] });
  const double link = 2.0 * h * h * (1 + 1e-9); // squared, with room for rounding
  std::vector<int> group(faces.size(), -1);
  std::vector<Vec3> best;
  std::vector<std::size_t> front;
  for (std::size_t f = 0; f < faces.size(); ++f)
  {
    if (group[f] >= 0)
    {
      continue;
    }
    std::vector<Vec3> members;
    group[f] = static_cast<int>(f);
    front.assign(1, f);
    while (!front.empty())
    {
      const std::size_t a = front.back();
      front.pop_back();
      members.push_back(faces[a]);
      for (std::size_t b = 0; b < faces.size(); ++b)
      {
        if (group[b] < 0 && SquaredDistance(faces[a], faces[b]) <= link)
        {
          group[b] = static_cast<int>(f);
          front.push_back(b);
        }
      }
    }
    if (members.size() > best.size())
    {
      best = std::move(members);
    }
  }
  return best;
}

// Where a protrusion's site goes (grid coordinates): the mean of its faces within half the
// finest spacing of the farthest along n (reach, from the site), its end; of those, the largest
// linked group (LargestGroup): a cluster over a sulcus or a fold reaches about as far on both
// of its sides, and the mean of both crowns lay in the background between them (aal N 5000: 4
// of the 149 ends 2.4-3.3 voxels from the nearest of their faces, the dual's vertex 3.38 voxels
// off the foreground). Returns false (the site unchanged) when the faces reach no farther along
// n than one voxel's chord: the push gets there, no protrusion.
bool TipSite(const std::vector<Vec3>& faces,
  const Vec3& spacing,
  const Vec3& n,
  double reach,
  Vec3& site)
{
  if (!(reach > VoxelExtent(spacing, n)))
  {
    return false;
  }
  const double band = 0.5 * std::min({ spacing[0], spacing[1], spacing[2] });
  std::vector<Vec3> end;
  for (const Vec3& face : faces)
  {
    if (Dot(Sub(face, site), n) >= reach - band)
    {
      end.push_back(face);
    }
  }
  end = LargestGroup(end, spacing);
  Vec3 sum{ 0, 0, 0 };
  for (const Vec3& face : end)
  {
    sum = Axpy(1.0, face, sum);
  }
  const double count = static_cast<double>(end.size());
  site = Vec3{ sum[0] / count, sum[1] / count, sum[2] / count };
  return true;
}

// How far the point p (grid coordinates) goes along the unit n before it leaves the domain's
// voxels (steps of 1/32 of the finest spacing, at most limit); 0 when p is not in the domain.
double ExitAlong(const LabelGrid& grid, const Vec3& p, const Vec3& n, double limit)
{
  const GridGeometry& geo = grid.Geometry;
  const double step = std::min({ geo.Spacing[0], geo.Spacing[1], geo.Spacing[2] }) / 32;
  double t = 0;
  for (double next = 0; next <= limit; next += step)
  {
    const Vec3 q = Axpy(next, n, p);
    int ijk[3];
    for (int a = 0; a < 3; ++a)
    {
      ijk[a] = static_cast<int>(std::lround(q[a] / geo.Spacing[a]));
      if (ijk[a] < 0 || ijk[a] >= geo.Dims[a])
      {
        return t;
      }
    }
    if (grid.Material[geo.Index(ijk[0], ijk[1], ijk[2])] < 0)
    {
      return t;
    }
    t = next;
  }
  return t;
}

// The root of c in a union-find forest (path halving).
std::int32_t Root(std::vector<std::int32_t>& parent, std::int32_t c)
{
  while (parent[c] != c)
  {
    parent[c] = parent[parent[c]];
    c = parent[c];
  }
  return c;
}

// An end split between clusters: Tip clusters whose own faces reach no farther than a voxel's
// chord along their own mean normals (TipSite refuses them) but that touch each other (voxels
// across a face) and together wrap a protrusion's end (IsTip of their sums, SharedEndVoxels).
// The armadillo's tail: three clusters of 14-19 voxels at the apex, each normal about 50
// degrees off the rod; their sites stayed 1.1 voxels back and the dual cut the end off. When
// the group's faces reach beyond a chord along its net normal from the mean of its sites, each
// member slides along that normal to where its line leaves the domain. (Only the member with
// the most faces at the end moving to the end's mean, TipSite's point: the dual's tail 1.52 ->
// 1.61 voxels, its side left without a vertex.) Returns, per cluster, 1 for the members that
// slid (site set).
// The groups of refused Tip clusters that touch each other (voxels across a face), as a union-find
// forest over the clusters; false if no two touch.
bool GroupTouchingClusters(const GridGeometry& geo,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<char>& refused,
  std::vector<std::int32_t>& parent)
{
  for (std::size_t c = 0; c < parent.size(); ++c)
  {
    parent[c] = static_cast<std::int32_t>(c);
  }
  bool any = false;
  std::size_t p = 0;
  for (int k = 0; k < geo.Dims[2]; ++k)
    for (int j = 0; j < geo.Dims[1]; ++j)
      for (int i = 0; i < geo.Dims[0]; ++i, ++p)
      {
        const std::int32_t c = clusterId[p];
        if (c < 0 || !refused[c])
        {
          continue;
        }
        const int ijk[3] = { i, j, k };
        for (int a = 0; a < 3; ++a)
        {
          if (ijk[a] + 1 >= geo.Dims[a])
          {
            continue;
          }
          int q[3] = { i, j, k };
          ++q[a];
          const std::int32_t d = clusterId[geo.Index(q[0], q[1], q[2])];
          if (d >= 0 && d != c && refused[d])
          {
            parent[Root(parent, c)] = Root(parent, d);
            any = true;
          }
        }
      }
  return any;
}

// One group of SharedEnds: if together its members wrap a protrusion's end beyond a chord, each
// slides (site set, took 1) along the group's net normal to where its line leaves the domain.
void SlideSharedEnd(const LabelGrid& grid,
  const std::vector<std::int32_t>& group,
  const FaceSummary& summary,
  const std::vector<std::vector<Vec3>>& tipFaces,
  std::vector<Vec3>& site,
  std::vector<char>& took)
{
  const GridGeometry& geo = grid.Geometry;
  {
    Vec3 net{ 0, 0, 0 }, centre{ 0, 0, 0 };
    std::array<double, 6> sideArea{};
    std::int32_t faces = 0, voxels = 0;
    std::vector<Vec3> all;
    for (const std::int32_t c : group)
    {
      net = Axpy(1.0, summary.Net[c], net);
      centre = Axpy(1.0 / static_cast<double>(group.size()), site[c], centre);
      for (int side = 0; side < 6; ++side)
      {
        sideArea[side] += summary.SideArea[c][side];
      }
      faces += summary.Faces[c];
      voxels += summary.Voxels[c];
      all.insert(all.end(), tipFaces[c].begin(), tipFaces[c].end());
    }
    if (!IsTip(net, sideArea, faces, voxels) ||
        voxels < SharedEndVoxels * static_cast<std::int32_t>(group.size()))
    {
      return;
    }
    // The group's end lies beyond one voxel's chord along its axis from the mean of its sites
    // (the push would not get there); each member slides along the axis to where its line
    // leaves the domain, onto the end's staircase on its own side of the apex.
    const Vec3 axis = Normalized(net);
    if (!(Reach(all, centre, axis) > VoxelExtent(geo.Spacing, axis)))
    {
      return;
    }
    const double h = std::max({ geo.Spacing[0], geo.Spacing[1], geo.Spacing[2] });
    for (const std::int32_t c : group)
    {
      const double t = ExitAlong(grid, site[c], axis, Reach(all, site[c], axis));
      const Vec3 exit = Axpy(t, axis, site[c]);
      double own = HUGE_VAL;
      for (const Vec3& face : tipFaces[c])
      {
        own = std::min(own, SquaredDistance(face, exit));
      }
      // Only onto its own cluster's staircase (its faces within a voxel of the exit): a line that
      // leaves through another cluster's faces ran past the end (the skull at N 4000: 94.84 ->
      // 94.44 % of its vertices within 0.25 voxel of the iso-surface without this, 95.06 % with
      // it; the armadillo's min dihedral 30.21 / 33.49 deg, its Hausdorff 1.16 voxels both).
      if (t > 0 && own <= h * h)
      {
        site[c] = Axpy(t, axis, site[c]);
        took[c] = 1;
      }
    }
  }
}

std::vector<char> SharedEnds(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const FaceSummary& summary,
  const std::vector<char>& refused,
  const std::vector<std::vector<Vec3>>& tipFaces,
  std::vector<Vec3>& site)
{
  const std::size_t n = site.size();
  std::vector<std::int32_t> parent(n);
  std::vector<char> took(n, 0);
  if (!GroupTouchingClusters(grid.Geometry, clusterId, refused, parent))
  {
    return took;
  }
  std::vector<std::vector<std::int32_t>> members(n);
  for (std::size_t c = 0; c < n; ++c)
  {
    if (refused[c])
    {
      members[Root(parent, static_cast<std::int32_t>(c))].push_back(static_cast<std::int32_t>(c));
    }
  }
  for (const std::vector<std::int32_t>& group : members)
  {
    if (group.size() >= 2)
    {
      SlideSharedEnd(grid, group, summary, tipFaces, site, took);
    }
  }
  return took;
}
} // namespace

std::size_t PushBoundarySites(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  std::vector<Vec3>& points)
{
  const GridGeometry& geo = grid.Geometry;
  const Vec3& s = geo.Spacing;
  const std::size_t n = points.size();
  std::vector<Vec3> site(n);
  for (std::size_t c = 0; c < n; ++c)
  {
    site[c] = geo.ToGrid(points[c]);
  }
  FaceSummary summary = SummarizeFaces(grid, clusterId, n);
  std::vector<double> reach(n, 0.0); // farthest face centre along the normal, from the site
  std::vector<std::vector<Vec3>> tipFaces(n); // the faces of the Tip candidates only
  ForEachBackgroundFace(grid,
    clusterId,
    false,
    [&](int c, const Vec3& centre, int a, int side)
    {
      Vec3 face = centre;
      face[a] += 0.5 * side * s[a];
      reach[c] = std::max(reach[c], Dot(Sub(face, site[c]), summary.Normal[c]));
      if (summary.Tip[c])
      {
        tipFaces[c].push_back(face);
      }
    });
  std::vector<char> refused(n, 0);
  for (std::size_t c = 0; c < n; ++c)
  {
    refused[c] = summary.Tip[c] && !(reach[c] > VoxelExtent(s, summary.Normal[c]));
  }
  const std::vector<char> shared = SharedEnds(grid, clusterId, summary, refused, tipFaces, site);
  std::size_t moved = 0;
  for (std::size_t c = 0; c < n; ++c)
  {
    const std::int8_t thin = summary.ThinAxis[c];
    if (shared[c])
    {
      points[c] = geo.ToWorld(site[c]);
      ++moved;
      continue;
    }
    if (summary.Tip[c])
    {
      if (TipSite(tipFaces[c], s, summary.Normal[c], reach[c], site[c]))
      {
        points[c] = geo.ToWorld(site[c]);
        ++moved;
        continue;
      }
      if (thin >= 0) // no protrusion: a thin part's cluster after all
      {
        summary.Normal[c] = AxisDirection(thin);
        reach[c] = Reach(tipFaces[c], site[c], summary.Normal[c]);
      }
    }
    const double t =
      (thin >= 0 ? 1.0 : PushFraction) * std::min(reach[c], VoxelExtent(s, summary.Normal[c]));
    if (!(t > 0))
    {
      continue;
    }
    site[c] = Axpy(t, summary.Normal[c], site[c]);
    points[c] = geo.ToWorld(site[c]);
    ++moved;
  }
  return moved;
}

std::vector<char> ClustersOnBackground(const LabelGrid& grid,
  const std::vector<std::int32_t>& clusterId,
  const std::vector<Vec3>& points,
  double reach)
{
  const GridGeometry& geo = grid.Geometry;
  std::vector<Vec3> site(points.size());
  for (std::size_t c = 0; c < points.size(); ++c)
  {
    site[c] = geo.ToGrid(points[c]);
  }
  std::vector<char> on(points.size(), 0);
  ForEachBackgroundFace(grid,
    clusterId,
    true,
    [&](int c, const Vec3& centre, int a, int side)
    {
      Vec3 face = centre;
      face[a] += 0.5 * side * geo.Spacing[a];
      on[c] = on[c] || SquaredDistance(face, site[c]) <= reach * reach;
    });
  return on;
}
} // namespace dual
} // namespace voxeltet
