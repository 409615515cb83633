// The flip kinds of Flips.h, each a Propose: FaceFlip23, EdgeRemovalFlip, MultiFaceRemovalFlip,
// SliverFlip54 (interior), BoundaryPeel and its InterfaceAreaBudget; ProposeFlips calls those
// the selection allows (SurfaceFlip and its MaterialVolumeBudget: SurfaceFlips.cxx).
#include "Flips/Flips.h"

#include "Common/MeshValidity.h"
#include "Common/Vec3.h"
#include "Flips/FastQuality.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace voxeltet
{
const char* ToString(FlipKind kind)
{
  static const char* names[NumberOfFlipKinds] = { "2-3",
    "3-2",
    "4-4",
    "edge-removal",
    "multi-face",
    "5-4",
    "boundary-2-2",
    "interface-4-4",
    "boundary-peel",
    "lens-peel",
    "interface-relabel",
    "edge-contraction" };
  const int k = static_cast<int>(kind);
  return k >= 0 && k < NumberOfFlipKinds ? names[k] : "unknown";
}

double FlipContext::Quality(int a, int b, int c, int d) const
{
  const TetTopology& t = this->Topology;
  return QualityRank(this->Measure, t.Point(a), t.Point(b), t.Point(c), t.Point(d));
}

double FlipContext::TetQuality(int t) const
{
  if (this->Cached)
  {
    return (*this->Cached)[t];
  }
  const auto& v = this->Topology.Tet(t);
  return this->Quality(v[0], v[1], v[2], v[3]);
}

bool FlipContext::Add(std::vector<NewTet>& tets, int a, int b, int c, int d, std::int32_t m) const
{
  std::array<int, 4> v{ a, b, c, d };
  if (!OrientPositive(this->Topology, v))
  {
    return false;
  }
  tets.push_back({ v, m });
  return true;
}

namespace
{
bool Contains(const std::array<int, 4>& tet, int v)
{
  return std::find(tet.begin(), tet.end(), v) != tet.end();
}

/// The vertex of tet n that is not in tet t's face f (the apex across that face).
int ApexAcross(const TetTopology& topo, int t, int f, int n)
{
  const auto& face = topo.Tet(t);
  for (int v : topo.Tet(n))
  {
    if (v != face[TetFaces[f][0]] && v != face[TetFaces[f][1]] && v != face[TetFaces[f][2]])
    {
      return v;
    }
  }
  return -1;
}

/// The two faces of tet t that contain its edge e (the faces opposite the other vertices).
std::array<int, 2> FacesAtEdge(const int e[2])
{
  std::array<int, 2> faces{};
  int n = 0;
  for (int f = 0; f < 4; ++f)
  {
    if (f != e[0] && f != e[1])
    {
      faces[n++] = f;
    }
  }
  return faces;
}

/// Neighbour of t across face f when it exists and has the same material (any material
/// in the boundary enhancement, which relabels the new tets).
int FlipNeighbor(const FlipContext& c, int t, int f)
{
  const int n = c.Topology.Neighbor(t, f);
  const bool sameMaterial = n >= 0 && c.Topology.Material(n) == c.Topology.Material(t);
  return n >= 0 && (sameMaterial || c.AcrossMaterials) ? n : -1;
}
} // namespace

void FaceFlip23::Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out)
{
  const TetTopology& topo = c.Topology;
  for (int f = 0; f < 4; ++f)
  {
    const int n = FlipNeighbor(c, tet, f);
    if (n < 0)
    {
      continue;
    }
    const auto& v = topo.Tet(tet);
    const int d = v[f], e = ApexAcross(topo, tet, f, n);
    FlipCandidate cand;
    cand.Kind = FlipKind::Flip23;
    cand.Old = { tet, n };
    bool ok = true;
    for (int i = 0; i < 3 && ok; ++i)
    {
      const int a = v[TetFaces[f][i]], b = v[TetFaces[f][(i + 1) % 3]];
      ok = c.Add(cand.New, d, a, b, e, topo.Material(tet));
    }
    if (ok)
    {
      out.push_back(std::move(cand));
    }
  }
}

/// Klincsek's dynamic programme over the ring polygon: the triangulation maximising the worst
/// quality of the tets (a, ri, rj, rk) and (b, ri, rk, rj) (Shewchuk 2002, edge removal).
bool BestRingTriangulation(const FlipContext& c,
  int a,
  int b,
  const std::vector<int>& ring,
  double bound,
  std::vector<std::array<int, 3>>& triangles)
{
  const int m = static_cast<int>(ring.size());
  constexpr int MaximumRing = 11; // MaximumRingSize is at most 10 (+1 for an open ring)
  if (m > MaximumRing)
  {
    return false;
  }
  const double none = -std::numeric_limits<double>::infinity();
  double best[MaximumRing * MaximumRing];
  int split[MaximumRing * MaximumRing];
  std::fill(best, best + m * m, none);
  std::fill(split, split + m * m, -1);
  auto tri = [&](int i, int j, int k)
  {
    const TetTopology& t = c.Topology;
    const int ri = ring[i], rj = ring[j], rk = ring[k];
    // Only triangulations whose worst tet beats the bound matter: prune the others early.
    const double qa = c.Quality(a, ri, rj, rk);
    const double qb = qa > bound ? c.Quality(b, ri, rk, rj) : none;
    if (!(std::min(qa, qb) > bound) ||
        ExactOrientation(t.Point(a), t.Point(ri), t.Point(rj), t.Point(rk)) <= 0 ||
        ExactOrientation(t.Point(b), t.Point(ri), t.Point(rk), t.Point(rj)) <= 0)
    {
      return none;
    }
    return std::min(qa, qb);
  };
  for (int i = 0; i + 1 < m; ++i)
  {
    best[i * m + i + 1] = std::numeric_limits<double>::infinity();
  }
  for (int len = 2; len < m; ++len)
  {
    for (int i = 0; i + len < m; ++i)
    {
      const int k = i + len;
      for (int j = i + 1; j < k; ++j)
      {
        const double lower = std::min(best[i * m + j], best[j * m + k]);
        if (lower <= best[i * m + k])
        {
          continue;
        }
        const double q = std::min(lower, tri(i, j, k));
        if (q > best[i * m + k])
        {
          best[i * m + k] = q;
          split[i * m + k] = j;
        }
      }
    }
  }
  if (best[m - 1] == none)
  {
    return false;
  }
  std::vector<std::pair<int, int>> stack{ { 0, m - 1 } };
  while (!stack.empty())
  {
    const auto [i, k] = stack.back();
    stack.pop_back();
    const int j = split[i * m + k];
    if (j < 0)
    {
      continue;
    }
    triangles.push_back({ ring[i], ring[j], ring[k] });
    stack.push_back({ i, j });
    stack.push_back({ j, k });
  }
  return true;
}
void EdgeRemovalFlip::Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out)
{
  const TetTopology& topo = c.Topology;
  std::vector<int> tets, ring;
  for (const auto& e : TetEdges)
  {
    const int a = topo.Tet(tet)[e[0]], b = topo.Tet(tet)[e[1]];
    const auto faces = FacesAtEdge(e);
    if (FlipNeighbor(c, tet, faces[0]) < 0 || FlipNeighbor(c, tet, faces[1]) < 0)
    {
      continue; // cheap test before the ring: an edge on a surface face is not removable
    }
    if (!topo.EdgeRing(a, b, tets, ring, tet) || static_cast<int>(tets.size()) > c.MaximumRingSize)
    {
      continue; // boundary edges keep their surface: only closed rings
    }
    const std::int32_t m = topo.Material(tet);
    if (!c.AcrossMaterials &&
        std::any_of(tets.begin(), tets.end(), [&](int t) { return topo.Material(t) != m; }))
    {
      continue; // interface edge
    }
    double bound = c.ImprovingOnly ? std::numeric_limits<double>::infinity()
                                   : -std::numeric_limits<double>::infinity();
    for (int t : tets)
    {
      bound = c.ImprovingOnly ? std::min(bound, c.TetQuality(t)) : bound;
    }
    std::vector<std::array<int, 3>> triangles;
    if (!BestRingTriangulation(c, a, b, ring, bound, triangles))
    {
      continue;
    }
    FlipCandidate cand;
    const std::size_t n = tets.size();
    cand.Kind = n == 3 ? FlipKind::Flip32 : n == 4 ? FlipKind::Flip44 : FlipKind::EdgeRemoval;
    cand.Old = tets;
    for (const auto& t : triangles)
    {
      cand.New.push_back({ { a, t[0], t[1], t[2] }, m });
      cand.New.push_back({ { b, t[0], t[2], t[1] }, m });
    }
    out.push_back(std::move(cand));
  }
}

namespace
{
struct SandwichedFace
{
  std::array<int, 3> V;
  int UTet, WTet;
};

/// Grows, breadth first, the set of faces sandwiched between apexes u and w, starting from
/// the face f of tet.
std::vector<SandwichedFace> SandwichedFaces(const FlipContext& c, int tet, int f, int maxFaces)
{
  const TetTopology& topo = c.Topology;
  std::vector<SandwichedFace> faces;
  const int n = FlipNeighbor(c, tet, f);
  if (n < 0)
  {
    return faces;
  }
  const int w = ApexAcross(topo, tet, f, n);
  const auto& v = topo.Tet(tet);
  faces.push_back({ { v[TetFaces[f][0]], v[TetFaces[f][1]], v[TetFaces[f][2]] }, tet, n });
  for (std::size_t head = 0; head < faces.size() && faces.size() < std::size_t(maxFaces); ++head)
  {
    const SandwichedFace s = faces[head];
    for (int z : s.V)
    {
      // Across the edge opposite z: the u-side and w-side tets must share their fourth vertex.
      const int nu = FlipNeighbor(c, s.UTet, topo.IndexOf(s.UTet, z));
      const int nw = FlipNeighbor(c, s.WTet, topo.IndexOf(s.WTet, z));
      if (nu < 0 || nw < 0 || Contains(topo.Tet(nu), w))
      {
        continue;
      }
      const int p = ApexAcross(topo, s.UTet, topo.IndexOf(s.UTet, z), nu);
      const int q = ApexAcross(topo, s.WTet, topo.IndexOf(s.WTet, z), nw);
      const bool known = std::any_of(
        faces.begin(), faces.end(), [nu](const SandwichedFace& g) { return g.UTet == nu; });
      if (p != q || known || faces.size() >= std::size_t(maxFaces))
      {
        continue;
      }
      std::array<int, 3> nv{};
      int k = 0;
      for (int x : s.V)
      {
        nv[k++] = x == z ? p : x;
      }
      faces.push_back({ nv, nu, nw });
    }
  }
  return faces;
}
} // namespace

void MultiFaceRemovalFlip::Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out)
{
  const TetTopology& topo = c.Topology;
  for (int f = 0; f < 4; ++f)
  {
    const std::vector<SandwichedFace> faces = SandwichedFaces(c, tet, f, c.MaximumFaces);
    if (faces.size() < 2)
    {
      continue;
    }
    const int u = topo.Tet(tet)[f];
    const int w = ApexAcross(topo, tet, f, faces[0].WTet);
    // Every breadth-first prefix is a connected face set: one candidate each.
    for (std::size_t k = 2; k <= faces.size(); ++k)
    {
      FlipCandidate cand;
      cand.Kind = k == 2 ? FlipKind::Flip44 : FlipKind::MultiFace;
      std::vector<std::pair<int, int>> edges;
      for (std::size_t i = 0; i < k; ++i)
      {
        cand.Old.push_back(faces[i].UTet);
        cand.Old.push_back(faces[i].WTet);
        for (int j = 0; j < 3; ++j)
        {
          const int x = faces[i].V[j], y = faces[i].V[(j + 1) % 3];
          edges.push_back({ std::min(x, y), std::max(x, y) });
        }
      }
      std::sort(edges.begin(), edges.end());
      bool ok = true;
      for (std::size_t i = 0; i < edges.size() && ok; ++i)
      {
        const bool shared =
          (i + 1 < edges.size() && edges[i + 1] == edges[i]) || (i > 0 && edges[i - 1] == edges[i]);
        if (!shared)
        {
          ok = c.Add(cand.New, u, w, edges[i].first, edges[i].second, topo.Material(tet));
        }
      }
      if (ok)
      {
        out.push_back(std::move(cand));
      }
    }
  }
}

namespace
{
/// Outer faces (vertex triples, outward) of a set of tets.
std::vector<std::array<int, 3>> OuterFaces(const TetTopology& topo, const std::vector<int>& tets)
{
  std::vector<std::array<int, 3>> faces;
  for (int t : tets)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int n = topo.Neighbor(t, f);
      if (n < 0 || std::find(tets.begin(), tets.end(), n) == tets.end())
      {
        const auto& v = topo.Tet(t);
        faces.push_back({ v[TetFaces[f][0]], v[TetFaces[f][1]], v[TetFaces[f][2]] });
      }
    }
  }
  return faces;
}
} // namespace

void SliverFlip54::Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out)
{
  const TetTopology& topo = c.Topology;
  std::vector<int> old{ tet };
  std::vector<int> vertices(topo.Tet(tet).begin(), topo.Tet(tet).end());
  for (int f = 0; f < 4; ++f)
  {
    const int n = FlipNeighbor(c, tet, f);
    if (n < 0)
    {
      return;
    }
    old.push_back(n);
    const int apex = ApexAcross(topo, tet, f, n);
    if (std::find(vertices.begin(), vertices.end(), apex) == vertices.end())
    {
      vertices.push_back(apex);
    }
  }
  const std::vector<std::array<int, 3>> faces = OuterFaces(topo, old);
  if (vertices.size() != 6 || faces.size() != 8)
  {
    return; // not an octahedron
  }
  auto boundaryEdge = [&faces](int x, int y)
  {
    return std::any_of(faces.begin(),
      faces.end(),
      [x, y](const std::array<int, 3>& g)
      { return std::count(g.begin(), g.end(), x) && std::count(g.begin(), g.end(), y); });
  };
  for (std::size_t i = 0; i < vertices.size(); ++i)
  {
    for (std::size_t j = i + 1; j < vertices.size(); ++j)
    {
      const int u = vertices[i], w = vertices[j];
      if (boundaryEdge(u, w))
      {
        continue;
      }
      // The diagonal (u,w): one tet per boundary edge of u's link.
      FlipCandidate cand;
      cand.Kind = FlipKind::Flip54;
      cand.Old = old;
      bool ok = true;
      for (const auto& g : faces)
      {
        for (int k = 0; k < 3 && ok; ++k)
        {
          if (g[k] == u)
          {
            ok = c.Add(cand.New, u, w, g[(k + 1) % 3], g[(k + 2) % 3], topo.Material(tet));
          }
        }
      }
      if (ok && cand.New.size() == 4)
      {
        out.push_back(std::move(cand));
      }
    }
  }
}

namespace
{
/// Whether v has a face on the domain boundary.
bool OnDomainBoundary(const TetTopology& topo, int v)
{
  for (int t : topo.VertexTets(v))
  {
    for (int f = 0; f < 4; ++f)
    {
      if (topo.Tet(t)[f] != v && topo.Neighbor(t, f) < 0)
      {
        return true;
      }
    }
  }
  return false;
}

/// Whether removing the flat tet makes the domain boundary around it strictly smoother: the
/// sharpest crease (smallest cosine between adjacent boundary faces) over the edges of the
/// removed faces, before, against the same over the edges of the exposed faces, after. A flat
/// fin whose two boundary faces fold onto each other goes; a removal that would open a crease
/// stays.
bool SmoothsTheSurface(const FlipContext& c, int tet, const Vec3 n[4], const bool boundary[4])
{
  const TetTopology& topo = c.Topology;
  const auto& v = topo.Tet(tet);
  double before = 1.0, after = 1.0;
  std::vector<int> tets, ring;
  for (int f = 0; f < 4; ++f)
  {
    for (int g = f + 1; g < 4; ++g)
    {
      // Faces f and g meet at the edge of the two other vertices.
      int e[2], k = 0;
      for (int i = 0; i < 4; ++i)
      {
        if (i != f && i != g)
        {
          e[k++] = v[i];
        }
      }
      if (boundary[f] == boundary[g])
      {
        // Both removed (a crease before) or both exposed (after, normals reversed).
        double& side = boundary[f] ? before : after;
        side = std::min(side, Dot(n[f], n[g]));
        continue;
      }
      // On the rim: the removed face meets, across the edge, the boundary face H outside the
      // tet (the other end of the edge's open ring); the exposed face will meet H instead.
      const int removed = boundary[f] ? f : g, exposed = boundary[f] ? g : f;
      if (topo.EdgeRing(e[0], e[1], tets, ring, tet) || tets.size() < 2)
      {
        return false;
      }
      if (tets.front() != tet && tets.back() != tet)
      {
        return false;
      }
      const bool front = tets.back() == tet;
      const int end = front ? tets.front() : tets.back();
      const int opposite = front ? ring[1] : ring[ring.size() - 2];
      const Vec3 h = OutwardUnitNormal(topo, end, topo.IndexOf(end, opposite));
      before = std::min(before, Dot(n[removed], h));
      after = std::min(after, -Dot(n[exposed], h));
    }
  }
  return after > before;
}
} // namespace

void BoundaryPeel::Propose(const FlipContext& c, int tet, std::vector<FlipCandidate>& out)
{
  const TetTopology& topo = c.Topology;
  if (c.PeelCosine > 1.0)
  {
    return;
  }
  const auto& v = topo.Tet(tet);
  Vec3 n[4];
  bool boundary[4];
  int removed = 0, interfaces = 0;
  for (int f = 0; f < 4; ++f)
  {
    // The exposed faces' new outward normal is the opposite of n[f].
    n[f] = OutwardUnitNormal(topo, tet, f);
    boundary[f] = topo.Neighbor(tet, f) < 0;
    removed += boundary[f];
    interfaces += !boundary[f] && topo.Material(topo.Neighbor(tet, f)) != topo.Material(tet);
  }
  if (removed == 0 || removed == 4)
  {
    return;
  }
  // Flatness and volume only where a test needs them (most proposals are gentle peels).
  const double flatAngle = std::acos(std::clamp(c.PeelCosine, -1.0, 1.0)) * 180.0 / M_PI;
  auto flat = [&]
  {
    return !(ComputeQuality(QualityMeasure::MinDihedral,
               topo.Point(v[0]),
               topo.Point(v[1]),
               topo.Point(v[2]),
               topo.Point(v[3])) >= flatAngle);
  };
  double dv = 0;
  if (interfaces > 0)
  {
    // An interface face may become domain boundary only for a flat tet whose volume fits its
    // material's budget (the interface flips' one) and whose interface faces fit their pairs'
    // area budget (Algorithm.md section 5).
    dv = topo.Volume(tet);
    const std::int32_t m = topo.Material(tet);
    if (!c.Budget || !c.Areas || c.CoplanarCosine >= 1.0 || !flat() ||
        (!c.Unsupported &&
          (!c.Budget->Allows(m, dv, c.Budget->Volume(m)) || !c.Areas->AllowsPeel(topo, tet))))
    {
      return;
    }
  }
  for (int f = 0; f < 4 && removed == 1; ++f)
  {
    if (boundary[f] && !OnDomainBoundary(topo, v[f]))
    {
      return; // it would expose an interior vertex: a pit the surface fit cannot close
    }
  }
  bool gentle = true;
  for (int g = 0; g < 4; ++g)
  {
    double best = -1.0;
    for (int f = 0; f < 4 && !boundary[g]; ++f)
    {
      best = boundary[f]
               ? std::max(best, -(n[f][0] * n[g][0] + n[f][1] * n[g][1] + n[f][2] * n[g][2]))
               : best;
    }
    gentle = gentle && (boundary[g] || best >= c.PeelCosine);
  }
  // Only a tet flatter than the allowed turn may go on the smoothness test.
  if (!gentle && (!flat() || !SmoothsTheSurface(c, tet, n, boundary)))
  {
    return; // the surface would turn too much
  }
  FlipCandidate cand;
  cand.Kind = FlipKind::BoundaryPeel;
  cand.Old = { tet };
  cand.Change = SurfaceChange::Peel;
  cand.VolumeChange = dv; // charged to the tet's material alone (the domain shrinks)
  out.push_back(std::move(cand));
}

InterfaceAreaBudget::InterfaceAreaBudget(const TetTopology& topology)
{
  for (int t = 0; t < topology.NumberOfSlots(); ++t)
  {
    if (!topology.Alive(t))
    {
      continue;
    }
    for (const auto& [pair, area] : Faces(topology, t))
    {
      this->Areas[pair][0] += 0.5 * area; // each interface face is seen from both sides
    }
  }
}

std::vector<std::pair<InterfaceAreaBudget::Pair, double>> InterfaceAreaBudget::Faces(
  const TetTopology& topology,
  int t)
{
  std::vector<std::pair<Pair, double>> faces;
  const auto& v = topology.Tet(t);
  for (int f = 0; f < 4; ++f)
  {
    const int n = topology.Neighbor(t, f);
    if (n < 0 || topology.Material(n) == topology.Material(t))
    {
      continue;
    }
    const Vec3& a = topology.Point(v[TetFaces[f][0]]);
    const double area = 0.5 * Norm(Cross(Sub(topology.Point(v[TetFaces[f][1]]), a),
                                Sub(topology.Point(v[TetFaces[f][2]]), a)));
    const std::int32_t m = topology.Material(t), o = topology.Material(n);
    faces.push_back({ { std::min(m, o), std::max(m, o) }, area });
  }
  return faces;
}

bool InterfaceAreaBudget::AllowsPeel(const TetTopology& topology, int t) const
{
  std::map<Pair, double> need;
  for (const auto& [pair, area] : Faces(topology, t))
  {
    need[pair] += area;
  }
  for (const auto& [pair, area] : need)
  {
    const auto it = this->Areas.find(pair);
    if (it == this->Areas.end() ||
        it->second[1] + area > MaterialVolumeBudget::TotalFraction * it->second[0])
    {
      return false;
    }
  }
  return true;
}

void InterfaceAreaBudget::ChargePeel(const TetTopology& topology, int t)
{
  for (const auto& [pair, area] : Faces(topology, t))
  {
    this->Areas[pair][1] += area;
  }
}

void ProposeFlips(const FlipContext& c,
  const FlipSelection& s,
  int tet,
  std::vector<FlipCandidate>& out)
{
  if (s.Interior)
  {
    FaceFlip23::Propose(c, tet, out);
    EdgeRemovalFlip::Propose(c, tet, out);
    MultiFaceRemovalFlip::Propose(c, tet, out);
    SliverFlip54::Propose(c, tet, out);
  }
  if (s.Surface)
  {
    SurfaceFlip::Propose(c, tet, out);
  }
}
} // namespace voxeltet
