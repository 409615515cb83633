// EdgeContraction.h: the contraction's new tets (ProposeContraction), its topology test on the
// stars of the vertices it touches, before and after, built locally without changing the mesh
// (ContractionKeepsMaterials), and the vertex's re-insertion (ProposeInsertion).
#include "Flips/EdgeContraction.h"

#include "Common/LabelGrid.h"
#include "Common/MeshValidity.h"
#include "Flips/BoundaryEnhancement.h"
#include "Flips/FastQuality.h"

#include <algorithm>
#include <utility>

namespace voxeltet
{
namespace
{
struct LocalTet
{
  std::array<int, 4> V;
  std::int32_t M;
};

using Materials = std::vector<std::int32_t>; // sorted, unique; Outside for the domain boundary

/// What the topology test compares around one vertex w: the materials around it, around each
/// of its edges (w, x), and whether every material is a 2-manifold there.
struct StarSummary
{
  Materials Around;
  std::vector<std::pair<int, Materials>> Edges; // sorted by x
  bool Manifold = true;
};

void AddTo(Materials& m, std::int32_t label)
{
  const auto it = std::lower_bound(m.begin(), m.end(), label);
  if (it == m.end() || *it != label)
  {
    m.insert(it, label);
  }
}

Materials& EdgeOf(StarSummary& s, int x)
{
  auto it = std::lower_bound(s.Edges.begin(),
    s.Edges.end(),
    x,
    [](const std::pair<int, Materials>& e, int key) { return e.first < key; });
  if (it == s.Edges.end() || it->first != x)
  {
    it = s.Edges.insert(it, { x, {} });
  }
  return it->second;
}

const Materials* FindEdge(const StarSummary& s, int x)
{
  const auto it = std::lower_bound(s.Edges.begin(),
    s.Edges.end(),
    x,
    [](const std::pair<int, Materials>& e, int key) { return e.first < key; });
  return it != s.Edges.end() && it->first == x ? &it->second : nullptr;
}

/// True when the link edges form one cycle (every vertex twice, connected).
bool OneCycle(const std::vector<std::array<int, 2>>& link)
{
  std::vector<std::pair<int, int>> ends; // (vertex, edge)
  for (std::size_t e = 0; e < link.size(); ++e)
  {
    ends.push_back({ link[e][0], int(e) });
    ends.push_back({ link[e][1], int(e) });
  }
  std::sort(ends.begin(), ends.end());
  for (std::size_t i = 0; i < ends.size(); i += 2)
  {
    if (ends[i].first != ends[i + 1].first ||
        (i + 2 < ends.size() && ends[i + 2].first == ends[i].first))
    {
      return false; // a vertex not on exactly two link edges
    }
  }
  // Walk the cycle from edge 0: it must visit every edge.
  std::size_t visited = 1;
  int edge = 0, at = link[0][1];
  while (at != link[0][0] && visited <= link.size())
  {
    const auto it = std::lower_bound(ends.begin(), ends.end(), std::make_pair(at, -1));
    edge = it->second == edge ? (it + 1)->second : it->second;
    at = link[edge][0] == at ? link[edge][1] : link[edge][0];
    ++visited;
  }
  return visited == link.size();
}

/// The summary of the star `tets` of w (every tet holds w). A face through w in one tet only
/// is on the domain boundary.
StarSummary Summarize(const std::vector<LocalTet>& tets, int w)
{
  struct Face
  {
    std::array<int, 3> Key;
    int Tet, X, Y;
  };
  std::vector<Face> faces;
  StarSummary s;
  for (std::size_t i = 0; i < tets.size(); ++i)
  {
    AddTo(s.Around, tets[i].M);
    for (int f = 0; f < 4; ++f)
    {
      const auto& v = tets[i].V;
      if (v[f] == w)
      {
        continue;
      }
      Face face{ {}, int(i), -1, -1 };
      for (int k : TetFaces[f])
      {
        if (v[k] != w)
        {
          (face.X < 0 ? face.X : face.Y) = v[k];
        }
      }
      face.Key = { w, face.X, face.Y };
      std::sort(face.Key.begin(), face.Key.end());
      faces.push_back(face);
    }
    for (int x : tets[i].V)
    {
      if (x != w)
      {
        AddTo(EdgeOf(s, x), tets[i].M);
      }
    }
  }
  std::sort(faces.begin(),
    faces.end(),
    [](const Face& p, const Face& q) { return p.Key != q.Key ? p.Key < q.Key : p.Tet < q.Tet; });
  std::vector<int> partner(faces.size(), -1);
  for (std::size_t i = 0; i + 1 < faces.size(); ++i)
  {
    if (faces[i].Key == faces[i + 1].Key)
    {
      partner[i] = faces[i + 1].Tet;
      partner[i + 1] = faces[i].Tet;
    }
  }
  for (std::size_t i = 0; i < faces.size(); ++i)
  {
    if (partner[i] < 0)
    {
      AddTo(s.Around, Outside);
      AddTo(EdgeOf(s, faces[i].X), Outside);
      AddTo(EdgeOf(s, faces[i].Y), Outside);
    }
  }
  std::vector<std::array<int, 2>> link;
  for (std::int32_t m : s.Around)
  {
    link.clear();
    for (std::size_t i = 0; i < faces.size(); ++i)
    {
      if (tets[faces[i].Tet].M == m && (partner[i] < 0 || tets[partner[i]].M != m))
      {
        link.push_back({ faces[i].X, faces[i].Y });
      }
    }
    s.Manifold = s.Manifold && (link.empty() || OneCycle(link));
  }
  return s;
}

std::vector<LocalTet> StarBefore(const TetTopology& topo, int w)
{
  std::vector<LocalTet> star;
  for (int t : topo.VertexTets(w))
  {
    star.push_back({ topo.Tet(t), topo.Material(t) });
  }
  return star;
}

std::vector<LocalTet> StarAfter(const TetTopology& topo, const EdgeContraction& c, int w)
{
  std::vector<LocalTet> star;
  for (int t : topo.VertexTets(w))
  {
    if (!std::binary_search(c.Old.begin(), c.Old.end(), t))
    {
      star.push_back({ topo.Tet(t), topo.Material(t) });
    }
  }
  for (const NewTet& n : c.New)
  {
    if (std::find(n.V.begin(), n.V.end(), w) != n.V.end())
    {
      star.push_back({ n.V, n.Material });
    }
  }
  return star;
}

/// Whether edge (w, x) after the contraction has the union of the materials of the edges it
/// replaces, and is a junction-curve edge (three materials or more) exactly when one of them
/// was.
bool EdgeKept(const Materials& after, const std::vector<const Materials*>& before)
{
  Materials all;
  int curves = 0;
  for (const Materials* m : before)
  {
    if (m)
    {
      for (std::int32_t label : *m)
      {
        AddTo(all, label);
      }
      curves += m->size() >= 3;
    }
  }
  return !all.empty() && all == after && curves <= 1 && (after.size() >= 3) == (curves == 1);
}

using EdgeKey = std::pair<double, std::pair<int, int>>; // (-length^2, (p, q))

/// The `count` longest edges (squared length descending, then ids) of alive tets not in
/// excluded whose ring is closed (off the domain boundary), has no excluded tet nor any below
/// floor and, when surfaceOnly, two materials or more. An edge with an end whose tets are all
/// of one material has a ring of one material: surfaceOnly skips it before walking its ring
/// (aal N 5000: 320 k of 2.64 M walks in 447 searches).
std::vector<EdgeKey> LongestEdges(const TetTopology& topo,
  const std::vector<int>& excluded,
  const std::vector<double>& quality,
  double floor,
  int count,
  bool surfaceOnly)
{
  // Per vertex: 1 when its tets have two materials or more, 0 when one, -1 not yet known.
  std::vector<signed char> multi(static_cast<std::size_t>(topo.NumberOfPoints()), -1);
  const auto manyMaterials = [&](int v)
  {
    if (multi[v] < 0)
    {
      const auto& star = topo.VertexTets(v);
      multi[v] = std::any_of(star.begin(),
        star.end(),
        [&](int s) { return topo.Material(s) != topo.Material(star.front()); });
    }
    return multi[v] == 1;
  };
  std::vector<EdgeKey> longest;
  std::vector<int> tets, ring;
  for (int t = 0; t < topo.NumberOfSlots(); ++t)
  {
    if (!topo.Alive(t) || quality[t] < floor ||
        std::binary_search(excluded.begin(), excluded.end(), t))
    {
      continue;
    }
    for (int i = 0; i < 4; ++i)
    {
      for (int j = i + 1; j < 4; ++j)
      {
        const int p = std::min(topo.Tet(t)[i], topo.Tet(t)[j]);
        const int q = std::max(topo.Tet(t)[i], topo.Tet(t)[j]);
        const EdgeKey key{ -SquaredDistance(topo.Point(p), topo.Point(q)), { p, q } };
        if (static_cast<int>(longest.size()) == count && !(key < longest.back()))
        {
          continue;
        }
        const auto at = std::lower_bound(longest.begin(), longest.end(), key);
        if ((at != longest.end() && *at == key) ||
            (surfaceOnly && (!manyMaterials(p) || !manyMaterials(q))) ||
            !topo.EdgeRing(p, q, tets, ring, t) ||
            std::any_of(tets.begin(),
              tets.end(),
              [&](int s) {
                return quality[s] < floor ||
                       std::binary_search(excluded.begin(), excluded.end(), s);
              }) ||
            (surfaceOnly && std::all_of(tets.begin(),
                              tets.end(),
                              [&](int s) { return topo.Material(s) == topo.Material(t); })))
        {
          continue;
        }
        longest.insert(at, key);
        if (static_cast<int>(longest.size()) > count)
        {
          longest.pop_back();
        }
      }
    }
  }
  return longest;
}

/// Adds the voxels of its own material m and of the background the tet covers to n (the
/// misclassified ones of a region are its foreground voxels less the own ones).
void CountCover(const LabelGrid& labels,
  const TetTopology& topo,
  const std::array<int, 4>& tet,
  std::int32_t m,
  std::array<int, 2>& n)
{
  const std::array<int, 2> c = OwnAndOutside(labels, CornersOf(topo, tet), m);
  n[0] += c[0];
  n[1] += c[1];
}
} // namespace

bool ProposeContraction(const TetTopology& topo, int a, int b, EdgeContraction& out)
{
  out.Removed = a;
  out.Kept = b;
  out.Old = topo.VertexTets(a);
  std::sort(out.Old.begin(), out.Old.end());
  out.New.clear();
  out.Moves = false;
  out.Moved.clear();
  bool adjacent = false;
  for (int t : out.Old)
  {
    const int ia = topo.IndexOf(t, a);
    if (topo.IndexOf(t, b) >= 0)
    {
      adjacent = true;
      continue; // around the edge: goes
    }
    std::array<int, 4> v = topo.Tet(t);
    v[ia] = b;
    if (ExactOrientation(topo.Point(v[0]), topo.Point(v[1]), topo.Point(v[2]), topo.Point(v[3])) <=
        0)
    {
      return false;
    }
    out.New.push_back({ v, topo.Material(t) });
  }
  return a != b && adjacent;
}

bool ContractionKeepsMaterials(const TetTopology& topo, const EdgeContraction& c)
{
  const int a = c.Removed, b = c.Kept;
  const StarSummary removed = Summarize(StarBefore(topo, a), a);
  const Materials* ab = FindEdge(removed, b);
  if (!ab || *ab != removed.Around)
  {
    return false; // the edge leaves a's patch, curve or corner
  }
  std::vector<int> star; // the vertices of a's star but a
  for (int t : c.Old)
  {
    for (int w : topo.Tet(t))
    {
      star.push_back(w);
    }
  }
  std::sort(star.begin(), star.end());
  star.erase(std::unique(star.begin(), star.end()), star.end());
  star.erase(std::find(star.begin(), star.end(), a));
  for (int w : star)
  {
    const StarSummary before = Summarize(StarBefore(topo, w), w);
    const StarSummary after = Summarize(StarAfter(topo, c, w), w);
    if (after.Around != before.Around || !after.Manifold)
    {
      return false;
    }
    for (const auto& [x, materials] : after.Edges)
    {
      if (!std::binary_search(star.begin(), star.end(), x))
      {
        continue; // an edge of tets the contraction leaves alone
      }
      // (w, x) replaces itself, (w, a) when x is b, (a, x) when w is b.
      const std::vector<const Materials*> replaced = { FindEdge(before, x),
        x == b ? FindEdge(before, a) : nullptr,
        w == b ? FindEdge(removed, x) : nullptr };
      if (!EdgeKept(materials, replaced))
      {
        return false;
      }
    }
  }
  return true;
}

namespace
{
/// The own-material and background voxels of the old tets and of the new ones.
std::array<std::array<int, 2>, 2> CoverBeforeAndAfter(const LabelGrid& labels,
  const TetTopology& topo,
  const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets)
{
  std::array<std::array<int, 2>, 2> n{};
  for (int t : oldTets)
  {
    CountCover(labels, topo, topo.Tet(t), topo.Material(t), n[0]);
  }
  for (const NewTet& t : newTets)
  {
    CountCover(labels, topo, t.V, t.Material, n[1]);
  }
  return n;
}
} // namespace

bool ContractionKeepsVoxels(const LabelGrid& labels,
  const TetTopology& topo,
  const EdgeContraction& c,
  int slack)
{
  const auto [before, after] = CoverBeforeAndAfter(labels, topo, c.Old, c.New);
  return after[0] >= before[0] - slack && after[1] <= before[1] + slack;
}

bool ReplacementKeepsVoxels(const LabelGrid& labels,
  const TetTopology& topo,
  const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets)
{
  return ReplacementVoxelLoss(labels, topo, oldTets, newTets) == 0;
}

int ReplacementVoxelLoss(const LabelGrid& labels,
  const TetTopology& topo,
  const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets)
{
  const auto [before, after] = CoverBeforeAndAfter(labels, topo, oldTets, newTets);
  const int gained = after[0] - before[0];
  return std::max({ 0, -gained, after[1] - before[1] - gained });
}

double BestContractionPoint(const TetTopology& topo,
  QualityMeasure measure,
  int a,
  int b,
  const Vec3& to,
  Vec3& at)
{
  std::vector<int> tets; // around a or b but not both (no tet twice)
  for (int v : { a, b })
  {
    for (int t : topo.VertexTets(v))
    {
      if (topo.IndexOf(t, a) < 0 || topo.IndexOf(t, b) < 0)
      {
        tets.push_back(t);
      }
    }
  }
  const Vec3 from = topo.Point(b), d = Sub(to, from);
  const auto worstAt = [&](double s, Vec3& p)
  {
    p = Axpy(s, d, from);
    double worst = 1e300;
    for (std::size_t k = 0; k < tets.size() && worst > InvalidRank; ++k)
    {
      const auto& v = topo.Tet(tets[k]);
      std::array<const Vec3*, 4> q{};
      for (int i = 0; i < 4; ++i)
      {
        q[i] = v[i] == a || v[i] == b ? &p : &topo.Point(v[i]);
      }
      worst = std::min(worst, QualityRank(measure, *q[0], *q[1], *q[2], *q[3]));
    }
    return worst;
  };
  double best = InvalidRank, bestS = 0.5;
  Vec3 p{ 0, 0, 0 };
  const auto tryAt = [&](double s)
  {
    const double w = worstAt(s, p);
    if (w > best)
    {
      best = w;
      bestS = s;
      at = p;
    }
  };
  for (int k = 1; k < 16; ++k)
  {
    tryAt(k / 16.0);
  }
  for (const double h : { 1.0 / 32, 1.0 / 64 })
  {
    const double centre = bestS;
    tryAt(centre - h);
    tryAt(centre + h);
  }
  return best;
}

bool ProposeContractionBetween(TetTopology& topo,
  const LabelGrid* labels,
  int a,
  int b,
  const Vec3& at,
  EdgeContraction& out)
{
  std::vector<int> moved; // b's tets not around the edge
  std::array<int, 2> before{ 0, 0 }, after{ 0, 0 };
  for (int t : topo.VertexTets(b))
  {
    const auto& v = topo.Tet(t);
    std::array<const Vec3*, 4> q{};
    for (int i = 0; i < 4; ++i)
    {
      q[i] = v[i] == b ? &at : &topo.Point(v[i]);
    }
    if (ExactOrientation(*q[0], *q[1], *q[2], *q[3]) <= 0)
    {
      return false; // the edge's tets too: the guard needs them positive
    }
    if (topo.IndexOf(t, a) < 0)
    {
      moved.push_back(t);
      if (labels)
      {
        CountCover(*labels, topo, v, topo.Material(t), before);
      }
    }
  }
  if (!topo.SurfaceStaysEmbedded(b, at))
  {
    return false;
  }
  for (int t : topo.VertexTets(a))
  {
    if (labels)
    {
      CountCover(*labels, topo, topo.Tet(t), topo.Material(t), before);
    }
  }
  const Vec3 from = topo.Point(b);
  topo.SetPoint(b, at);
  bool ok = ProposeContraction(topo, a, b, out) && ContractionKeepsMaterials(topo, out) &&
            topo.IsValidContraction(out.Old, out.New);
  if (ok && labels)
  {
    for (const NewTet& n : out.New)
    {
      CountCover(*labels, topo, n.V, n.Material, after);
    }
    for (int t : moved)
    {
      CountCover(*labels, topo, topo.Tet(t), topo.Material(t), after);
    }
    ok = after[0] >= before[0] && after[1] <= before[1];
  }
  topo.SetPoint(b, from);
  std::sort(moved.begin(), moved.end());
  out.Moves = true;
  out.At = at;
  out.Moved = std::move(moved);
  return ok;
}

std::vector<double> ContractionRanks(const TetTopology& topo,
  QualityMeasure measure,
  const EdgeContraction& c)
{
  std::vector<double> ranks;
  const auto rank = [&](const std::array<int, 4>& v)
  {
    std::array<const Vec3*, 4> q{};
    for (int i = 0; i < 4; ++i)
    {
      q[i] = c.Moves && v[i] == c.Kept ? &c.At : &topo.Point(v[i]);
    }
    ranks.push_back(QualityRank(measure, *q[0], *q[1], *q[2], *q[3]));
  };
  for (const NewTet& n : c.New)
  {
    rank(n.V);
  }
  for (int t : c.Moved)
  {
    rank(topo.Tet(t));
  }
  return ranks;
}

bool IsIsland(const TetTopology& topo, int t)
{
  for (int f = 0; f < 4; ++f)
  {
    if (topo.Neighbor(t, f) >= 0 || topo.VertexTets(topo.Tet(t)[f]).size() < 2)
    {
      return false;
    }
  }
  return true;
}

bool ProposeInsertion(const TetTopology& topo,
  int v,
  const std::vector<int>& excluded,
  const std::vector<double>& quality,
  double floor,
  QualityMeasure measure,
  int candidates,
  bool surfaceOnly,
  VertexInsertion& out)
{
  const auto longest = LongestEdges(topo, excluded, quality, floor, candidates, surfaceOnly);
  double best = InvalidRank;
  std::vector<int> tets, ring;
  for (const auto& [length, edge] : longest)
  {
    const auto [p, q] = edge;
    topo.EdgeRing(p, q, tets, ring);
    const Vec3 m = Axpy(0.5, Sub(topo.Point(q), topo.Point(p)), topo.Point(p));
    std::vector<NewTet> children;
    std::vector<double> ranks;
    double worst = 1e300;
    for (std::size_t k = 0; k < tets.size() && worst > best; ++k)
    {
      for (int end : { p, q })
      {
        // The tet with one end at the midpoint: the same orientation if m is on the edge.
        NewTet child{ topo.Tet(tets[k]), topo.Material(tets[k]) };
        std::array<const Vec3*, 4> r{};
        for (int i = 0; i < 4; ++i)
        {
          r[i] = child.V[i] == end ? &m : &topo.Point(child.V[i]);
          child.V[i] = child.V[i] == end ? v : child.V[i];
        }
        if (ExactOrientation(*r[0], *r[1], *r[2], *r[3]) <= 0)
        {
          worst = InvalidRank;
          break;
        }
        children.push_back(child);
        ranks.push_back(QualityRank(measure, *r[0], *r[1], *r[2], *r[3]));
        worst = std::min(worst, ranks.back());
      }
    }
    if (worst > best)
    {
      best = worst;
      out.P = p;
      out.Q = q;
      out.Point = m;
      out.Old = tets;
      out.New = std::move(children);
      out.Quality = std::move(ranks);
    }
  }
  return best > InvalidRank;
}
} // namespace voxeltet
