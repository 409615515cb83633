// TetTopology (TetTopology.h): the adjacency (BuildAdjacency), local queries (EdgeRing,
// MaterialsManifoldAt, CavityFaces), and the cavity replacement every flip goes through:
// IsValidReplacement decides, Replace applies (DetachCavity, AppendTets, relink).
#include "Flips/TetTopology.h"

#include "Common/MeshValidity.h"
#include "Common/Parallel.h"
#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Flips/SurfaceGuard.h"

#include <algorithm>
#include <cmath>
#include <utility>

namespace voxeltet
{
void OrientedFaceKey(int a, int b, int c, std::array<int, 3>& key, bool& even)
{
  key = { a, b, c };
  even = true;
  // Three compare-swaps sort the triple; each swap flips the parity.
  const int pairs[3][2] = { { 0, 1 }, { 1, 2 }, { 0, 1 } };
  for (const auto& p : pairs)
  {
    if (key[p[0]] > key[p[1]])
    {
      std::swap(key[p[0]], key[p[1]]);
      even = !even;
    }
  }
}

bool StarStaysPositive(const TetTopology& topo, int v, const Vec3& p)
{
  for (int t : topo.VertexTets(v))
  {
    const auto& tet = topo.Tet(t);
    const Vec3* q[4];
    for (int i = 0; i < 4; ++i)
    {
      q[i] = tet[i] == v ? &p : &topo.Point(tet[i]);
    }
    if (ExactOrientation(*q[0], *q[1], *q[2], *q[3]) <= 0)
    {
      return false;
    }
  }
  return true;
}

bool OrientPositive(const TetTopology& topo, std::array<int, 4>& v)
{
  const int o =
    ExactOrientation(topo.Point(v[0]), topo.Point(v[1]), topo.Point(v[2]), topo.Point(v[3]));
  if (o < 0)
  {
    std::swap(v[2], v[3]);
  }
  return o != 0;
}

Vec3 OutwardUnitNormal(const TetTopology& topo, int t, int f)
{
  const auto& v = topo.Tet(t);
  const Vec3& a = topo.Point(v[TetFaces[f][0]]);
  return Normalized(
    Cross(Sub(topo.Point(v[TetFaces[f][1]]), a), Sub(topo.Point(v[TetFaces[f][2]]), a)));
}

TetTopology::TetTopology(const TetMesh& mesh, int threads, StopFlag* stop)
  : Points(mesh.Points)
  , Tets(mesh.Tets)
  , Materials(mesh.Material)
{
  this->Materials.resize(this->Tets.size(), 0);
  this->AliveFlag.assign(this->Tets.size(), 1);
  this->Incident.resize(this->Points.size());
  for (std::size_t t = 0; t < this->Tets.size(); ++t)
  {
    for (int v : this->Tets[t])
    {
      this->Incident[v].push_back(static_cast<int>(t));
    }
  }
  this->BuildAdjacency(threads, stop);
}

TetTopology::~TetTopology() = default;

void TetTopology::EnableSurfaceGuard()
{
  this->Surface = std::make_unique<SurfaceGuard>(*this);
}

bool TetTopology::SurfaceStaysEmbedded(int v, const Vec3& p) const
{
  return !this->Surface || this->Surface->MoveKeepsSurfaceEmbedded(*this, v, p);
}

void TetTopology::SetPoint(int v, const Vec3& p)
{
  this->Points[v] = p;
  if (this->Surface)
  {
    this->Surface->VertexMoved(*this, v);
  }
}

void TetTopology::BuildAdjacency(int threads, StopFlag* stop)
{
  // The tet across a face is the other tet around its first vertex holding the two others: a
  // local search per tet (no global sort), independent per tet, so threads give the same.
  this->Neighbors.assign(this->Tets.size(), { -1, -1, -1, -1 });
  ParallelFor(0,
    static_cast<std::int64_t>(this->Tets.size()),
    1024,
    threads,
    stop,
    [this](std::int64_t lo, std::int64_t hi, int)
    {
      for (int t = int(lo); t < int(hi); ++t)
      {
        this->FindNeighbors(t);
      }
    });
}

void TetTopology::FindNeighbors(int t)
{
  const auto& v = this->Tets[t];
  for (int f = 0; f < 4; ++f)
  {
    const int a = v[TetFaces[f][0]], b = v[TetFaces[f][1]], c = v[TetFaces[f][2]];
    // A face shared by more than two tets is invalid input; the filter rejects it earlier.
    for (int s : this->Incident[a])
    {
      if (s != t && this->IndexOf(s, b) >= 0 && this->IndexOf(s, c) >= 0)
      {
        this->Neighbors[t][f] = s;
        break;
      }
    }
  }
}

TetMesh TetTopology::ToMesh() const
{
  TetMesh mesh;
  mesh.Points = this->Points;
  for (std::size_t t = 0; t < this->Tets.size(); ++t)
  {
    if (this->AliveFlag[t])
    {
      mesh.Tets.push_back(this->Tets[t]);
      mesh.Material.push_back(this->Materials[t]);
    }
  }
  return mesh;
}

bool TetTopology::IsSurfaceFace(int t, int f) const
{
  const int n = this->Neighbors[t][f];
  return n < 0 || this->Materials[n] != this->Materials[t];
}

double TetTopology::Volume(int t) const
{
  const auto& v = this->Tets[t];
  return std::abs(
    SignedVolume(this->Point(v[0]), this->Point(v[1]), this->Point(v[2]), this->Point(v[3])));
}

void TetTopology::EdgeLink(int t, int a, int b, int& c, int& d) const
{
  const int pa = this->IndexOf(t, a), pb = this->IndexOf(t, b);
  int rest[2], n = 0;
  for (int i = 0; i < 4; ++i)
  {
    if (i != pa && i != pb)
    {
      rest[n++] = i;
    }
  }
  // Parity of the permutation (pa, pb, rest0, rest1) of (0,1,2,3): count inversions.
  const int perm[4] = { pa, pb, rest[0], rest[1] };
  int inversions = 0;
  for (int i = 0; i < 4; ++i)
  {
    for (int j = i + 1; j < 4; ++j)
    {
      inversions += perm[i] > perm[j];
    }
  }
  c = this->Tets[t][inversions % 2 ? rest[1] : rest[0]];
  d = this->Tets[t][inversions % 2 ? rest[0] : rest[1]];
}

bool TetTopology::EdgeRing(int a,
  int b,
  std::vector<int>& tets,
  std::vector<int>& ring,
  int start) const
{
  tets.clear();
  ring.clear();
  const auto& incident = this->Incident[a];
  for (auto t = incident.rbegin(); start < 0 && t != incident.rend(); ++t)
  {
    start = this->IndexOf(*t, b) >= 0 ? *t : start; // the last such tet, as before
  }
  if (start < 0 || this->IndexOf(start, a) < 0 || this->IndexOf(start, b) < 0)
  {
    return false;
  }
  // Walk forward across the face (a, b, d) of each tet (a, b, c, d): O(ring), no search.
  int c, d;
  bool closed = false;
  for (int t = start; t >= 0;)
  {
    this->EdgeLink(t, a, b, c, d);
    tets.push_back(t);
    ring.push_back(c);
    t = this->Neighbors[t][this->IndexOf(t, c)];
    if (t == start || tets.size() > incident.size())
    {
      closed = t == start;
      break;
    }
  }
  if (!closed)
  {
    ring.push_back(d);
    // Open ring: walk backward from the start across the faces (a, b, c) to the other end.
    std::vector<int> backTets, backRing;
    this->EdgeLink(start, a, b, c, d);
    for (int t = this->Neighbors[start][this->IndexOf(start, d)]; t >= 0;)
    {
      this->EdgeLink(t, a, b, c, d);
      backTets.push_back(t);
      backRing.push_back(c);
      t = this->Neighbors[t][this->IndexOf(t, d)];
    }
    tets.insert(tets.begin(), backTets.rbegin(), backTets.rend());
    ring.insert(ring.begin(), backRing.rbegin(), backRing.rend());
    // Several fans at a non-manifold edge: not a ring.
    const auto around = std::count_if(
      incident.begin(), incident.end(), [&](int t) { return this->IndexOf(t, b) >= 0; });
    if (static_cast<std::size_t>(around) != tets.size())
    {
      tets.clear();
      ring.clear();
    }
  }
  return closed;
}

namespace
{
/// Whether the link edges form exactly one cycle: every vertex of degree 2, one walk visits all.
bool SingleCycle(const std::vector<std::array<int, 2>>& link)
{
  std::vector<int> ends;
  for (const auto& e : link)
  {
    ends.push_back(e[0]);
    ends.push_back(e[1]);
  }
  std::sort(ends.begin(), ends.end());
  for (std::size_t i = 0; i < ends.size(); i += 2)
  {
    if (ends[i] != ends[i + 1] || (i + 2 < ends.size() && ends[i + 2] == ends[i]))
    {
      return false;
    }
  }
  std::size_t visited = 1;
  int previous = link[0][0], current = link[0][1];
  while (current != link[0][0] && visited <= link.size())
  {
    for (const auto& e : link)
    {
      const int other = e[0] == current ? e[1] : e[1] == current ? e[0] : -1;
      if (other >= 0 && other != previous)
      {
        previous = current;
        current = other;
        ++visited;
        break;
      }
    }
  }
  return visited == link.size();
}
} // namespace

bool TetTopology::MaterialsManifoldAt(int v, int excluded) const
{
  return this->MaterialsManifoldAt(
    v, excluded >= 0 ? std::vector<int>{ excluded } : std::vector<int>{});
}

bool TetTopology::MaterialsManifoldAt(int v, const std::vector<int>& excludedSet) const
{
  return this->ManifoldWith(v,
    [&](int t)
    {
      return std::binary_search(excludedSet.begin(), excludedSet.end(), t) ? Absent
                                                                           : this->Materials[t];
    });
}

bool TetTopology::MaterialsManifoldAfterRelabel(int v, int t, std::int32_t material) const
{
  return this->ManifoldWith(v, [&](int s) { return s == t ? material : this->Materials[s]; });
}

bool TetTopology::ManifoldWith(int v, const std::function<std::int32_t(int)>& materialOf) const
{
  std::vector<std::int32_t> materials;
  for (int t : this->Incident[v])
  {
    if (materialOf(t) != Absent)
    {
      materials.push_back(materialOf(t));
    }
  }
  if (materials.empty())
  {
    return false; // v would be used by no tet
  }
  std::sort(materials.begin(), materials.end());
  materials.erase(std::unique(materials.begin(), materials.end()), materials.end());
  std::vector<std::array<int, 2>> link;
  for (std::int32_t m : materials)
  {
    // Material m's boundary faces around v: their edges opposite v must form one cycle.
    link.clear();
    for (int t : this->Incident[v])
    {
      const auto& tet = this->Tets[t];
      const bool in = materialOf(t) == m;
      for (int f = 0; f < 4 && in; ++f)
      {
        const int n = this->Neighbors[t][f];
        if (tet[f] == v || (n >= 0 && materialOf(n) == m))
        {
          continue;
        }
        std::array<int, 2> e{ -1, -1 };
        int count = 0;
        for (int k : TetFaces[f])
        {
          if (tet[k] != v)
          {
            e[count++] = tet[k];
          }
        }
        link.push_back(e);
      }
    }
    if (!link.empty() && !SingleCycle(link))
    {
      return false;
    }
  }
  return true;
}

std::vector<TetTopology::OuterFace> TetTopology::CavityFaces(const std::vector<int>& oldTets) const
{
  std::vector<OuterFace> faces;
  for (int t : oldTets)
  {
    for (int f = 0; f < 4; ++f)
    {
      const int n = this->Neighbors[t][f];
      if (n >= 0 && std::find(oldTets.begin(), oldTets.end(), n) != oldTets.end())
      {
        continue;
      }
      OuterFace face;
      const auto& v = this->Tets[t];
      OrientedFaceKey(v[TetFaces[f][0]], v[TetFaces[f][1]], v[TetFaces[f][2]], face.Key, face.Even);
      face.Outside = n;
      faces.push_back(face);
    }
  }
  return faces;
}

namespace
{
struct NewFace
{
  std::array<int, 3> Key;
  bool Even;
  int Tet, Face;
  int Match = -2; // index of the matching new face, -1 when it is an outer face
};

std::vector<NewFace> NewFaces(const std::vector<NewTet>& newTets)
{
  std::vector<NewFace> faces;
  for (std::size_t t = 0; t < newTets.size(); ++t)
  {
    for (int f = 0; f < 4; ++f)
    {
      NewFace face;
      const auto& v = newTets[t].V;
      OrientedFaceKey(v[TetFaces[f][0]], v[TetFaces[f][1]], v[TetFaces[f][2]], face.Key, face.Even);
      face.Tet = static_cast<int>(t);
      face.Face = f;
      faces.push_back(face);
    }
  }
  // Pair the faces shared by two new tets; they must be seen with opposite orientations.
  for (std::size_t i = 0; i < faces.size(); ++i)
  {
    for (std::size_t j = i + 1; j < faces.size() && faces[i].Match == -2; ++j)
    {
      if (faces[j].Match == -2 && faces[j].Key == faces[i].Key)
      {
        faces[i].Match = static_cast<int>(j);
        faces[j].Match = static_cast<int>(i);
      }
    }
    if (faces[i].Match == -2)
    {
      faces[i].Match = -1;
    }
  }
  return faces;
}

bool AllPositive(const TetTopology& topo, const std::vector<NewTet>& tets)
{
  return std::all_of(tets.begin(),
    tets.end(),
    [&](const NewTet& t)
    {
      return ExactOrientation(
               topo.Point(t.V[0]), topo.Point(t.V[1]), topo.Point(t.V[2]), topo.Point(t.V[3])) > 0;
    });
}

/// Vertices are kept: a vertex whose whole star is in the cavity must stay in use.
bool KeepsEveryVertex(const TetTopology& topo,
  const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets)
{
  for (int t : oldTets)
  {
    for (int v : topo.Tet(t))
    {
      if (std::none_of(newTets.begin(),
            newTets.end(),
            [v](const NewTet& n) { return std::find(n.V.begin(), n.V.end(), v) != n.V.end(); }))
      {
        return false;
      }
    }
  }
  return true;
}
} // namespace

bool TetTopology::IsValidReplacement(const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets,
  SurfaceChange change) const
{
  if (change == SurfaceChange::Peel)
  {
    // One tet removed: its vertices stay in use and every material stays a 2-manifold.
    return oldTets.size() == 1 && newTets.empty() &&
           std::all_of(this->Tets[oldTets[0]].begin(),
             this->Tets[oldTets[0]].end(),
             [&](int v) { return this->MaterialsManifoldAt(v, oldTets[0]); });
  }
  if (!AllPositive(*this, newTets) || !KeepsEveryVertex(*this, oldTets, newTets))
  {
    return false;
  }
  const std::vector<NewFace> faces = NewFaces(newTets);
  std::vector<OuterFace> outer = this->CavityFaces(oldTets);
  std::vector<char> used(outer.size(), 0);
  std::size_t unmatchedNew = 0;
  std::vector<std::array<int, 3>> newBoundary; // new domain-boundary faces (with the guard)
  for (const auto& f : faces)
  {
    if (f.Match >= 0)
    {
      const NewFace& g = faces[f.Match];
      if (g.Even == f.Even || faces[g.Match].Tet != f.Tet)
      {
        return false; // same orientation twice: the two tets overlap
      }
      continue;
    }
    bool found = false;
    for (std::size_t o = 0; o < outer.size() && !found; ++o)
    {
      if (!used[o] && outer[o].Key == f.Key)
      {
        if (outer[o].Even != f.Even)
        {
          return false;
        }
        used[o] = 1;
        found = true;
      }
    }
    unmatchedNew += !found;
    if (!found && this->Surface)
    {
      newBoundary.push_back(f.Key);
    }
  }
  std::size_t unmatchedOld = 0;
  for (std::size_t o = 0; o < outer.size(); ++o)
  {
    if (!used[o])
    {
      if (outer[o].Outside >= 0 || change == SurfaceChange::None)
      {
        return false;
      }
      ++unmatchedOld;
    }
  }
  return unmatchedNew == unmatchedOld &&
         (newBoundary.empty() ||
           this->Surface->FacesKeepSurfaceEmbedded(*this, newBoundary, oldTets));
}

std::vector<std::pair<int, int>> TetTopology::DetachCavity(const std::vector<int>& oldTets,
  const std::vector<OuterFace>& outer)
{
  // The outside tets first see the domain boundary; matching new faces relink them (Replace).
  std::vector<std::pair<int, int>> backLinks(outer.size(), { -1, -1 }); // (outside tet, face)
  for (std::size_t o = 0; o < outer.size(); ++o)
  {
    const int out = outer[o].Outside;
    for (int g = 0; g < 4 && out >= 0; ++g)
    {
      const int n = this->Neighbors[out][g];
      std::array<int, 3> key;
      bool even;
      const auto& v = this->Tets[out];
      OrientedFaceKey(v[TetFaces[g][0]], v[TetFaces[g][1]], v[TetFaces[g][2]], key, even);
      if (n >= 0 && key == outer[o].Key &&
          std::find(oldTets.begin(), oldTets.end(), n) != oldTets.end())
      {
        this->Neighbors[out][g] = -1;
        backLinks[o] = { out, g };
      }
    }
  }
  for (int t : oldTets)
  {
    this->AliveFlag[t] = 0;
    for (int v : this->Tets[t])
    {
      auto& list = this->Incident[v];
      list.erase(std::remove(list.begin(), list.end(), t), list.end());
    }
  }
  return backLinks;
}

std::vector<int> TetTopology::AppendTets(const std::vector<NewTet>& newTets)
{
  std::vector<int> slots;
  for (const auto& t : newTets)
  {
    const int s = static_cast<int>(this->Tets.size());
    slots.push_back(s);
    this->Tets.push_back(t.V);
    this->Materials.push_back(t.Material);
    this->Neighbors.push_back({ -1, -1, -1, -1 });
    this->AliveFlag.push_back(1);
    for (int v : t.V)
    {
      this->Incident[v].push_back(s);
    }
  }
  return slots;
}

std::vector<int> TetTopology::Replace(const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets)
{
  const std::vector<OuterFace> outer = this->CavityFaces(oldTets);
  const std::vector<std::pair<int, int>> backLinks = this->DetachCavity(oldTets, outer);
  std::vector<int> refresh; // the tets whose faces the guard re-indexes
  if (this->Surface)
  {
    refresh = oldTets;
    for (const auto& o : outer)
    {
      if (o.Outside >= 0)
      {
        refresh.push_back(o.Outside);
      }
    }
  }
  const std::vector<int> slots = this->AppendTets(newTets);
  const std::vector<NewFace> faces = NewFaces(newTets);
  for (const auto& f : faces)
  {
    const int s = slots[f.Tet];
    if (f.Match >= 0)
    {
      this->Neighbors[s][f.Face] = slots[faces[f.Match].Tet];
      continue;
    }
    for (std::size_t o = 0; o < outer.size(); ++o)
    {
      if (outer[o].Key == f.Key && backLinks[o].first >= 0)
      {
        this->Neighbors[s][f.Face] = backLinks[o].first;
        this->Neighbors[backLinks[o].first][backLinks[o].second] = s;
      }
    }
  }
  if (this->Surface)
  {
    refresh.insert(refresh.end(), slots.begin(), slots.end());
    this->Surface->Refresh(*this, refresh);
  }
  return slots;
}
} // namespace voxeltet
