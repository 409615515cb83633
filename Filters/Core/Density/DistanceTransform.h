// Exact Euclidean distance transforms with feature transform on a voxel grid
// (Documentation/Algorithm.md section 2): separable, linear time (Felzenszwalb-Huttenlocher lower
// envelopes, the same construction as Maurer et al. 2003), in parallel over slabs
// (Common/Parallel.h): the passes that stay within a slab run slab by slab, in cache (see
// BoundaryDistanceTransform).
#pragma once

#include "Common/LabelGrid.h"
#include "Common/Parallel.h"

#include <cstdint>
#include <vector>

namespace voxeltet
{
/// A boundary face is identified by its midpoint on the doubled grid: voxel (i,j,k) is at
/// (2i, 2j, 2k) and the face between (i,j,k) and (i+1,j,k) at (2i+1, 2j, 2k) (one odd
/// coordinate). FaceIndexer packs these doubled coordinates into 32 bits, each in a bit field
/// (so that decoding is shifts and masks: the medial axis decodes every feature 6 times).
class FaceIndexer
{
public:
  explicit FaceIndexer(const GridGeometry& geometry);
  /// False when the three bit fields need more than 32 bits: each axis of n voxels takes
  /// ceil(log2(2n - 1)) bits (1024 x 1024 x 512 and 512 x 512 x 2048 voxels fit).
  bool Fits() const { return this->FitsInt32; }
  std::uint32_t Pack(int x2, int y2, int z2) const
  {
    return static_cast<std::uint32_t>(x2) | (static_cast<std::uint32_t>(y2) << this->ShiftY) |
           (static_cast<std::uint32_t>(z2) << this->ShiftZ);
  }
  /// The doubled coordinates of a face (or voxel) id.
  void Decode(std::uint32_t id, int& x2, int& y2, int& z2) const
  {
    x2 = static_cast<int>(id & this->MaskX);
    y2 = static_cast<int>((id >> this->ShiftY) & this->MaskY);
    z2 = static_cast<int>(id >> this->ShiftZ);
  }
  /// Midpoint of a face (or a voxel centre, all coordinates even) in grid coordinates.
  Vec3 Position(std::uint32_t id) const
  {
    int x, y, z;
    this->Decode(id, x, y, z);
    return { x * HalfSpacing[0], y * HalfSpacing[1], z * HalfSpacing[2] };
  }

private:
  Vec3 HalfSpacing;
  int ShiftY = 0, ShiftZ = 0;
  std::uint32_t MaskX = 0, MaskY = 0;
  bool FitsInt32 = false;
};

constexpr std::uint32_t NoFeature = 0xFFFFFFFFu;

/// Distance from each voxel centre to the nearest boundary-face midpoint, with that face.
struct DistanceField
{
  std::vector<float> Distance;        // physical units; meaningless where Feature == NoFeature
  std::vector<std::uint32_t> Feature; // FaceIndexer id of the nearest face, or NoFeature
  std::size_t NumberOfBoundaryFaces = 0;
};

/// Scratch arrays (one float and one 32-bit value per voxel) that the steps of one run hand on
/// to each other: fresh memory is expensive on first touch (see LargeArray.h), reused memory
/// not. The density stage frees F once its last user is done.
struct DistanceWorkspace
{
  std::vector<float> G;
  std::vector<std::uint32_t> F;
};

/// The boundary set dO: every face between two 6-neighbours of different Material
/// (Outside included). The image frame is not a boundary: the volume is cut there.
/// threads: as ResolveThreads. Exact: equals the brute-force minimum over all boundary faces.
/// stop (optional): polled before each slab or plane of work; once set the passes skip the
/// rest and the field is incomplete (the caller checks stop->Requested()).
/// Per-voxel memory: the field's 8 bytes per voxel, and 4 bytes per z face.
DistanceField BoundaryDistanceTransform(const LabelGrid& grid,
  int threads,
  StopFlag* stop = nullptr);

/// Squared distance (physical) from each voxel centre to the nearest voxel with site[p] != 0,
/// and that voxel's index (or NoFeature when there is no site at all).
void SiteDistanceTransform(const GridGeometry& geometry,
  const std::vector<std::uint8_t>& site,
  int threads,
  std::vector<float>& squaredDistance,
  std::vector<std::uint32_t>& nearest,
  StopFlag* stop = nullptr);
} // namespace voxeltet
