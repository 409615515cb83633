// The optimizer's contraction (Documentation/Algorithm.md section 5, "contraction"): where many
// materials meet, a flat tet whose vertices lie on interfaces, junction curves and corners is
// often left by every flip, peel, relabel and relocation. Contracting one of its edges removes
// it with the other tets around that edge, onto one end or onto a point between the ends (or
// along the kept end's curve) where the kept vertex may slide; the removed vertex is put back
// at the midpoint of a long interface edge elsewhere (every tet around it split in two), so the
// vertex count stays the user's N. Together the two are one move of the vertex "through" the
// mesh; the optimizer takes it only when it raises the worst quality of the tets it replaces.
#pragma once

#include "Common/LabelGrid.h"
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
  /// Onto a point between the ends (ProposeContractionBetween): Kept goes to At, and Moved
  /// are its tets not around the edge (sorted), which stay, with Kept there.
  bool Moves = false;
  Vec3 At{ 0, 0, 0 };
  std::vector<int> Moved;
};

/// The contraction of a onto b, if b is a's neighbour and every new tet is exactly positive
/// (out is unspecified otherwise). TetTopology::IsValidContraction then says whether the mesh
/// stays valid (on the domain boundary, whether the surface stays embedded).
bool ProposeContraction(const TetTopology& topo, int a, int b, EdgeContraction& out);

/// Whether the contraction keeps every material's topology: a's materials are the edge's (a
/// patch vertex goes along its patch, a curve vertex along its curve, a corner only onto a
/// vertex of the same materials), and around every vertex of the star the materials are the
/// same, every material stays a 2-manifold, every edge keeps the materials of the edges it
/// replaces, and the junction curves are those of before with the edge contracted (no curve
/// edge made of interface edges, no two curve edges merged).
bool ContractionKeepsMaterials(const TetTopology& topo, const EdgeContraction& c);

/// Whether the contraction's new tets cover at least as many voxels of their own material, and
/// at most as many of the background, as its old tets: no voxel more is misclassified (up to
/// `slack` voxels fewer of their own and as many more of the background: a rescue's allowance,
/// RelocationBudget::AllowVoxelLoss).
bool ContractionKeepsVoxels(const LabelGrid& labels,
  const TetTopology& topo,
  const EdgeContraction& c,
  int slack = 0);

/// The voxel test of a re-triangulation that moves the domain boundary (a boundary 2-2 within
/// a tolerance): the new tets cover at least as many voxels of their own material as the old
/// ones, and at most as many more of the background as they gained of their own (the rule of
/// RelocationBudget::KeepVoxels).
bool ReplacementKeepsVoxels(const LabelGrid& labels,
  const TetTopology& topo,
  const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets);
/// The voxels by which a re-triangulation fails that test: own voxels lost, or background
/// ones gained beyond the own ones gained (0 when it passes).
int ReplacementVoxelLoss(const LabelGrid& labels,
  const TetTopology& topo,
  const std::vector<int>& oldTets,
  const std::vector<NewTet>& newTets);

/// Where on the segment from b to `to` (toward a along the edge, or along b's curve) the
/// contraction of a and b onto one vertex is best: the worst rank of the tets around a or b
/// but not the edge, with a and b at p = b + s (to - b), sampled at s = k / 16 (0 < k < 16)
/// and refined twice around the best. Returns that worst (InvalidRank if every sample
/// flattens a tet) and p in at.
double BestContractionPoint(const TetTopology& topo,
  QualityMeasure measure,
  int a,
  int b,
  const Vec3& to,
  Vec3& at);

/// The contraction of a and b onto at (BestContractionPoint): b moved there, then a contracted onto
/// b, with the checks of ProposeContraction, ContractionKeepsMaterials and
/// TetTopology::IsValidContraction, b's other tets exactly positive at at and, with the guard,
/// its domain-boundary faces embedded there; with labels, no voxel more misclassified over both
/// stars (ContractionKeepsVoxels). The caller checks that b may move to at (at on b's patch or
/// curve, b not fixed). topo is left as it was (b is moved for the checks only).
bool ProposeContractionBetween(TetTopology& topo,
  const LabelGrid* labels,
  int a,
  int b,
  const Vec3& at,
  EdgeContraction& out);

/// The ranks of c's tets once applied: New's, then Moved's (Kept at At).
std::vector<double> ContractionRanks(const TetTopology& topo,
  QualityMeasure measure,
  const EdgeContraction& c);

/// Whether tet t has no face neighbour and each of its vertices is in another tet: an island
/// of its material hanging on the mesh by edges or vertices, which can go whole (the mesh stays
/// valid, no vertex is left unused).
bool IsIsland(const TetTopology& topo, int t);

/// Vertex v put back into the mesh: edge (P, Q) split at its midpoint Point, each tet of Old
/// (the tets around the edge) into two of New (v the new vertex).
struct VertexInsertion
{
  int P = -1, Q = -1;
  Vec3 Point{ 0, 0, 0 };
  std::vector<int> Old;
  std::vector<NewTet> New;
  std::vector<double> Quality; // per new tet (FastQuality.h ranks)
};

/// The edge split, with v as the new vertex, among the `candidates` longest edges off the
/// domain boundary (a closed ring) with no tet in `excluded` (sorted slots) and every tet at or
/// above `floor` (quality: per slot, the FastQuality.h rank), and only interface edges (two
/// materials or more around) when surfaceOnly: the one whose worst new tet is best
/// (ties: the longer edge, then the lower ids). The new vertex has the edge's materials, so
/// every material keeps its topology, and the split keeps every volume. False when no split
/// has all its tets exactly positive.
bool ProposeInsertion(const TetTopology& topo,
  int v,
  const std::vector<int>& excluded,
  const std::vector<double>& quality,
  double floor,
  QualityMeasure measure,
  int candidates,
  bool surfaceOnly,
  VertexInsertion& out);
} // namespace voxeltet
