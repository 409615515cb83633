// The optimizer's contraction (Documentation/Algorithm.md section 5, "contraction"): where many
// materials meet, a flat tet whose vertices lie on interfaces, junction curves and corners is
// often left by every flip, peel, relabel and relocation. Contracting one of its edges removes
// it with the other tets around that edge; the removed vertex is put back at the centroid of a
// large tet elsewhere (a 1-4 split), so the vertex count stays the user's N, and the vertex,
// interior there, is free for the smoother. Together the two are one move of the vertex
// "through" the mesh; the optimizer takes it only when it raises the worst quality of the tets
// it replaces.
#pragma once

#include "Common/TetQuality.h"
#include "Common/Vec3.h"
#include "Flips/TetTopology.h"

#include <vector>

namespace voxeltet
{
/// Contracting vertex Removed onto its neighbour Kept: Old are the tets around Removed, New
/// those of them not around the edge, with Removed replaced by Kept (positively oriented).
struct EdgeContraction
{
  int Removed = -1, Kept = -1;
  std::vector<int> Old;
  std::vector<NewTet> New;
};

/// The contraction of a onto b when it is a valid re-triangulation of a's star: a not on the
/// domain boundary (its star is a closed ball, so every new tet exactly positive means the new
/// tets tile it) and every new tet positive. False otherwise (out is then unspecified).
bool ProposeContraction(const TetTopology& topo, int a, int b, EdgeContraction& out);

/// Whether the contraction keeps every material's topology: a's materials are the edge's (a
/// patch vertex goes along its patch, a curve vertex along its curve, a corner only onto a
/// vertex of the same materials), and around every vertex of the star the materials are the
/// same, every material stays a 2-manifold, every edge keeps the materials of the edges it
/// replaces, and the junction curves are those of before with the edge contracted (no curve
/// edge made of interface edges, no two curve edges merged).
bool ContractionKeepsMaterials(const TetTopology& topo, const EdgeContraction& c);

/// Vertex v put back into the mesh: tet Tet split at Point into New (v the new vertex).
struct VertexInsertion
{
  int Tet = -1;
  Vec3 Point{ 0, 0, 0 };
  std::vector<NewTet> New;
  std::vector<double> Quality; // per new tet (FastQuality.h ranks)
};

/// The 1-4 split at the centroid, with v as the new vertex, among the `candidates` largest
/// alive tets not in `excluded` (sorted slots): the one whose worst new tet is best (ties: the
/// larger tet, then the lower slot). False when no split has four exactly positive tets.
bool ProposeInsertion(const TetTopology& topo,
  int v,
  const std::vector<int>& excluded,
  QualityMeasure measure,
  int candidates,
  VertexInsertion& out);
} // namespace voxeltet
