// CheckTetMesh (MeshValidity.h) as one Checker pass after another: CheckTets (indices, exact
// orientation), CheckFaces (conforming, over-shared, misoriented), CheckUsage (unused vertices),
// CheckMaterialBoundaries (closed 2-manifolds: CountFans), CheckOverlap (a tet's centroid strictly
// inside another).
#include "Common/MeshValidity.h"

#include <CGAL/Exact_predicates_inexact_constructions_kernel.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <sstream>
#include <unordered_map>

namespace voxeltet
{
namespace
{
using Kernel = CGAL::Exact_predicates_inexact_constructions_kernel;

Kernel::Point_3 P(const Vec3& v)
{
  return { v[0], v[1], v[2] };
}

struct FaceRecord
{
  std::array<int, 3> Sorted; // vertex ids ascending: the key
  bool Even;                 // orientation parity relative to the sorted order
  int Tet;
};

// Parity of the permutation that sorts (a,b,c): true when the cyclic order equals the sorted one.
FaceRecord MakeFace(int a, int b, int c, int tet)
{
  FaceRecord f{ { a, b, c }, true, tet };
  auto& s = f.Sorted;
  if (s[0] > s[1])
  {
    std::swap(s[0], s[1]);
    f.Even = !f.Even;
  }
  if (s[1] > s[2])
  {
    std::swap(s[1], s[2]);
    f.Even = !f.Even;
  }
  if (s[0] > s[1])
  {
    std::swap(s[0], s[1]);
    f.Even = !f.Even;
  }
  return f;
}

class Checker
{
public:
  Checker(const TetMesh& mesh, const ValidityOptions& options, ValidityReport& report)
    : Mesh(mesh)
    , Options(options)
    , Report(report)
  {
  }

  void Run()
  {
    CheckTets();
    if (Report.BadIndices > 0)
    {
      return; // topology below would index out of range
    }
    CheckFaces();
    if (Options.RequireAllVerticesUsed)
    {
      CheckUsage();
    }
    if (Options.CheckMaterialBoundaries)
    {
      CheckMaterialBoundaries();
    }
    if (Options.CheckOverlap && Report.NonPositiveTets == 0)
    {
      CheckOverlap();
    }
  }

private:
  template<typename... T>
  void Say(T&&... parts)
  {
    if (Report.Messages.size() < Options.MaximumMessages)
    {
      std::ostringstream s;
      (s << ... << parts);
      Report.Messages.push_back(s.str());
    }
  }

  void CheckTets()
  {
    const int n = static_cast<int>(Mesh.Points.size());
    for (std::size_t t = 0; t < Mesh.Tets.size(); ++t)
    {
      const auto& v = Mesh.Tets[t];
      bool ok = true;
      for (int i = 0; i < 4; ++i)
      {
        ok = ok && v[i] >= 0 && v[i] < n;
        for (int j = 0; j < i; ++j)
        {
          ok = ok && v[i] != v[j];
        }
      }
      if (!ok)
      {
        ++Report.BadIndices;
        Say("tet ", t, " has a bad or repeated vertex index");
        continue;
      }
      if (ExactOrientation(
            Mesh.Points[v[0]], Mesh.Points[v[1]], Mesh.Points[v[2]], Mesh.Points[v[3]]) <= 0)
      {
        ++Report.NonPositiveTets;
        Say("tet ", t, " is inverted or flat");
      }
    }
  }

  void CheckFaces()
  {
    Faces.reserve(Mesh.Tets.size() * 4);
    for (std::size_t t = 0; t < Mesh.Tets.size(); ++t)
    {
      const auto& v = Mesh.Tets[t];
      for (const auto& f : TetFaces)
      {
        Faces.push_back(MakeFace(v[f[0]], v[f[1]], v[f[2]], static_cast<int>(t)));
      }
    }
    std::sort(Faces.begin(),
      Faces.end(),
      [](const FaceRecord& a, const FaceRecord& b) { return a.Sorted < b.Sorted; });
    for (std::size_t i = 0; i < Faces.size();)
    {
      std::size_t j = i + 1;
      while (j < Faces.size() && Faces[j].Sorted == Faces[i].Sorted)
      {
        ++j;
      }
      if (j - i > 2)
      {
        ++Report.OverSharedFaces;
        Say("triangle (",
          Faces[i].Sorted[0],
          ",",
          Faces[i].Sorted[1],
          ",",
          Faces[i].Sorted[2],
          ") is shared by ",
          j - i,
          " tets");
      }
      else if (j - i == 2)
      {
        if (Faces[i].Even == Faces[i + 1].Even)
        {
          ++Report.MisorientedFaces;
          Say("tets ", Faces[i].Tet, " and ", Faces[i + 1].Tet, " overlap across a face");
        }
        const bool sameMaterial =
          Mesh.Material.empty() || Mesh.Material[Faces[i].Tet] == Mesh.Material[Faces[i + 1].Tet];
        if (!sameMaterial)
        {
          ++Report.InterfaceFaces;
          MaterialFaces.push_back(Faces[i]);
          MaterialFaces.push_back(Faces[i + 1]);
        }
      }
      else
      {
        ++Report.BoundaryFaces;
        MaterialFaces.push_back(Faces[i]);
      }
      i = j;
    }
  }

  void CheckUsage()
  {
    std::vector<char> used(Mesh.Points.size(), 0);
    for (const auto& t : Mesh.Tets)
    {
      for (int v : t)
      {
        used[v] = 1;
      }
    }
    Report.UnusedVertices = static_cast<std::size_t>(std::count(used.begin(), used.end(), 0));
    if (Report.UnusedVertices > 0)
    {
      Say(Report.UnusedVertices, " vertices are used by no tet");
    }
  }

  bool Exempt(int material) const
  {
    return std::find(Options.ExemptMaterials.begin(), Options.ExemptMaterials.end(), material) !=
           Options.ExemptMaterials.end();
  }

  // Each material's boundary faces: every edge on exactly two faces, and around every vertex
  // the faces form one fan (a single cycle), i.e. a closed 2-manifold.
  void CheckMaterialBoundaries()
  {
    std::map<int, std::vector<const FaceRecord*>> byMaterial;
    for (const auto& f : MaterialFaces)
    {
      const int m = Mesh.Material.empty() ? 0 : Mesh.Material[f.Tet];
      if (!Exempt(m))
      {
        byMaterial[m].push_back(&f);
      }
    }
    for (const auto& [material, faces] : byMaterial)
    {
      std::map<std::pair<int, int>, int> edgeCount;
      std::unordered_map<int, std::vector<std::pair<int, int>>> link; // vertex -> opposite edges
      for (const FaceRecord* f : faces)
      {
        const auto& s = f->Sorted;
        for (int e = 0; e < 3; ++e)
        {
          const int a = s[e], b = s[(e + 1) % 3], c = s[(e + 2) % 3];
          ++edgeCount[{ std::min(a, b), std::max(a, b) }];
          link[a].push_back({ b, c });
        }
      }
      for (const auto& [edge, count] : edgeCount)
      {
        if (count != 2)
        {
          ++Report.NonManifoldEdges;
          Say("material ",
            material,
            ": boundary edge (",
            edge.first,
            ",",
            edge.second,
            ") is on ",
            count,
            " faces");
        }
      }
      for (auto& [vertex, edges] : link)
      {
        if (CountFans(edges) != 1)
        {
          ++Report.NonManifoldVertices;
          Say("material ", material, ": boundary vertex ", vertex, " is pinched");
        }
      }
    }
  }

  // Number of connected components of the link graph of a vertex.
  static int CountFans(const std::vector<std::pair<int, int>>& edges)
  {
    std::unordered_map<int, int> parent;
    auto find = [&parent](int x)
    {
      while (parent[x] != x)
      {
        x = parent[x] = parent[parent[x]];
      }
      return x;
    };
    for (const auto& e : edges)
    {
      parent.emplace(e.first, e.first);
      parent.emplace(e.second, e.second);
    }
    int components = static_cast<int>(parent.size());
    for (const auto& e : edges)
    {
      const int a = find(e.first), b = find(e.second);
      if (a != b)
      {
        parent[a] = b;
        --components;
      }
    }
    return components;
  }

  // A tet whose centroid lies strictly inside another tet overlaps it. Bucket grid on bboxes.
  void CheckOverlap()
  {
    const std::size_t nt = Mesh.Tets.size();
    if (nt < 2)
    {
      return;
    }
    Vec3 lo{ HUGE_VAL, HUGE_VAL, HUGE_VAL }, hi{ -HUGE_VAL, -HUGE_VAL, -HUGE_VAL };
    for (const auto& p : Mesh.Points)
    {
      for (int i = 0; i < 3; ++i)
      {
        lo[i] = std::min(lo[i], p[i]);
        hi[i] = std::max(hi[i], p[i]);
      }
    }
    const int res = std::max(1, static_cast<int>(std::cbrt(static_cast<double>(nt)) / 1.5));
    auto cell = [&](double x, int axis)
    {
      const double extent = hi[axis] - lo[axis];
      const int c = extent > 0 ? static_cast<int>((x - lo[axis]) / extent * res) : 0;
      return std::clamp(c, 0, res - 1);
    };
    std::vector<std::vector<int>> buckets(static_cast<std::size_t>(res) * res * res);
    for (std::size_t t = 0; t < nt; ++t)
    {
      std::array<int, 3> cmin{ res, res, res }, cmax{ 0, 0, 0 };
      for (int v : Mesh.Tets[t])
      {
        for (int a = 0; a < 3; ++a)
        {
          const int c = cell(Mesh.Points[v][a], a);
          cmin[a] = std::min(cmin[a], c);
          cmax[a] = std::max(cmax[a], c);
        }
      }
      for (int z = cmin[2]; z <= cmax[2]; ++z)
        for (int y = cmin[1]; y <= cmax[1]; ++y)
          for (int x = cmin[0]; x <= cmax[0]; ++x)
            buckets[(static_cast<std::size_t>(z) * res + y) * res + x].push_back(
              static_cast<int>(t));
    }
    for (std::size_t t = 0; t < nt; ++t)
    {
      const auto& v = Mesh.Tets[t];
      Vec3 c{ 0, 0, 0 };
      for (int i : v)
      {
        for (int a = 0; a < 3; ++a)
        {
          c[a] += 0.25 * Mesh.Points[i][a];
        }
      }
      if (!StrictlyInside(c, v))
      {
        continue; // a near-flat tet's rounded centroid may fall outside it: it proves nothing
      }
      const auto& bucket =
        buckets[(static_cast<std::size_t>(cell(c[2], 2)) * res + cell(c[1], 1)) * res +
                cell(c[0], 0)];
      for (int other : bucket)
      {
        if (other != static_cast<int>(t) && StrictlyInside(c, Mesh.Tets[other]))
        {
          ++Report.OverlappingTets;
          Say("tets ", t, " and ", other, " overlap");
          break;
        }
      }
    }
  }

  bool StrictlyInside(const Vec3& c, const std::array<int, 4>& v) const
  {
    const auto& p = Mesh.Points;
    // Strictly inside a tet is strictly inside its bounding box: most of a bucket's tets fail
    // this cheap test, not the exact predicates below (the same answers).
    for (int a = 0; a < 3; ++a)
    {
      const double x0 = p[v[0]][a], x1 = p[v[1]][a], x2 = p[v[2]][a], x3 = p[v[3]][a];
      if (!(c[a] > std::min({ x0, x1, x2, x3 }) && c[a] < std::max({ x0, x1, x2, x3 })))
      {
        return false;
      }
    }
    for (const auto& f : TetFaces)
    {
      // c must be strictly on the inner side of each outward face.
      if (ExactOrientation(p[v[f[0]]], p[v[f[1]]], p[v[f[2]]], c) >= 0)
      {
        return false;
      }
    }
    return true;
  }

  const TetMesh& Mesh;
  const ValidityOptions& Options;
  ValidityReport& Report;
  std::vector<FaceRecord> Faces;
  std::vector<FaceRecord> MaterialFaces; // faces on a material's boundary, one per side
};
} // namespace

int ExactOrientation(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d)
{
  return static_cast<int>(CGAL::orientation(P(a), P(b), P(c), P(d)));
}

std::string ValidityReport::Summary() const
{
  std::ostringstream s;
  s << (Valid() ? "valid" : "INVALID") << ": " << NonPositiveTets << " inverted/flat, "
    << OverSharedFaces << " over-shared faces, " << MisorientedFaces << " misoriented faces, "
    << OverlappingTets << " overlapping, " << UnusedVertices << " unused vertices, "
    << NonManifoldEdges << " non-manifold edges, " << NonManifoldVertices
    << " non-manifold vertices, " << BadIndices << " bad indices; " << BoundaryFaces
    << " boundary faces, " << InterfaceFaces << " interface faces";
  for (const auto& m : Messages)
  {
    s << "\n  " << m;
  }
  return s.str();
}

ValidityReport CheckTetMesh(const TetMesh& mesh, const ValidityOptions& options)
{
  ValidityReport report;
  Checker(mesh, options, report).Run();
  return report;
}
} // namespace voxeltet
