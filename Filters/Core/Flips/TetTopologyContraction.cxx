// TetTopology::IsValidContraction (TetTopology.h): the validity of an edge contraction's
// replacement, whose new tets drop a vertex and may have fewer domain-boundary faces than the
// old ones (Documentation/Algorithm.md section 5, "contraction").
#include "Flips/TetTopology.h"

#include "Common/MeshValidity.h"
#include "Flips/SurfaceGuard.h"

#include <algorithm>

namespace voxeltet
{
bool TetTopology::IsValidContraction(const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets) const
{
  struct Face
  {
    std::array<int, 3> Key;
    bool Even;
  };
  std::vector<Face> faces; // of the new tets, sorted by key
  for (const NewTet& n : newTets)
  {
    const auto& v = n.V;
    if (ExactOrientation(
          this->Point(v[0]), this->Point(v[1]), this->Point(v[2]), this->Point(v[3])) <= 0)
    {
      return false;
    }
    for (int f = 0; f < 4; ++f)
    {
      Face face;
      OrientedFaceKey(v[TetFaces[f][0]], v[TetFaces[f][1]], v[TetFaces[f][2]], face.Key, face.Even);
      faces.push_back(face);
    }
  }
  std::sort(faces.begin(), faces.end(), [](const Face& a, const Face& b) { return a.Key < b.Key; });
  std::vector<OuterFace> outer = this->CavityFaces(oldTets);
  std::vector<char> used(outer.size(), 0);
  std::vector<std::array<int, 3>> boundary; // the new domain-boundary faces
  for (std::size_t i = 0; i < faces.size(); ++i)
  {
    if (i + 1 < faces.size() && faces[i + 1].Key == faces[i].Key)
    {
      if (faces[i + 1].Even == faces[i].Even ||
          (i + 2 < faces.size() && faces[i + 2].Key == faces[i].Key))
      {
        return false; // two new tets on the same side of a face, or three on one
      }
      ++i;
      continue;
    }
    std::size_t o = 0;
    while (o < outer.size() && (used[o] || outer[o].Key != faces[i].Key))
    {
      ++o;
    }
    if (o < outer.size())
    {
      if (outer[o].Even != faces[i].Even)
      {
        return false;
      }
      used[o] = 1;
      continue;
    }
    boundary.push_back(faces[i].Key);
  }
  for (std::size_t o = 0; o < outer.size(); ++o)
  {
    if (!used[o] && outer[o].Outside >= 0)
    {
      return false; // a face toward a tet left open
    }
  }
  for (const auto& key : boundary)
  {
    // Not a face of a tet outside the cavity already (the two would not be linked).
    for (int t : this->Incident[key[0]])
    {
      if (std::find(oldTets.begin(), oldTets.end(), t) == oldTets.end() &&
          this->IndexOf(t, key[1]) >= 0 && this->IndexOf(t, key[2]) >= 0)
      {
        return false;
      }
    }
  }
  return boundary.empty() || !this->Surface ||
         this->Surface->FacesKeepSurfaceEmbedded(*this, boundary, oldTets);
}
} // namespace voxeltet
