// Names of the arrays VoxelTet writes, shared by filters, tests and the command-line tool.
#pragma once

namespace voxeltet
{
namespace ArrayNames
{
// Clustering (vtkDiscreteCVDClustering)
constexpr const char* ClusterId = "ClusterId";   // per voxel, -1 outside the domain
constexpr const char* SiteClass = "SiteClass";   // per site: 0 interior .. 3 junction point
constexpr const char* SiteLabels = "SiteLabels"; // per site: labels around the site (4 comps)
constexpr const char* SiteEnergy = "SiteEnergy"; // per site: energy of its cluster
constexpr const char* VoxelClass = "VoxelClass"; // per voxel: 1 interior .. 4 junction point
// Field data of the clustered image: the sites, so that the next stage needs only this image.
constexpr const char* SitePosition = "SitePosition";     // per site: world coordinates
constexpr const char* LabelArrayName = "LabelArrayName"; // the label array the clusters came from
constexpr const char* BackgroundLabel = "BackgroundLabel";
// Density (vtkVoxelMedialAxisDensity)
constexpr const char* Distance = "Distance";
constexpr const char* MedialAxis = "MedialAxis";
constexpr const char* LocalFeatureSize = "LocalFeatureSize";
constexpr const char* Size = "Size";
constexpr const char* Density = "Density";
// Meshes (vtkCVDDualTetrahedralizer, vtkTetFlipOptimizer)
constexpr const char* MaterialId = "MaterialId";   // per tet: the object label
constexpr const char* VertexClass = "VertexClass"; // per vertex: 0 interior .. 3 junction point
// per tet, 4 float components Q1..Q4 (named MinDihedral, MaxDihedral, RadiusRatio, MeanRatio)
constexpr const char* TetQuality = "TetQuality";
// Field data of vtkTetFlipOptimizer's output: what the optimisation did.
constexpr const char* FlipKinds = "FlipKinds";   // strings: the flip kinds, in FlipCounts order
constexpr const char* FlipCounts = "FlipCounts"; // flips applied, one value per kind
constexpr const char* QualityStatisticNames = "QualityStatisticNames"; // strings: rows below
constexpr const char* QualityBefore = "QualityBefore";         // quality statistics of the input
constexpr const char* QualityAfter = "QualityAfter";           // the same for the output
constexpr const char* VertexMoves = "VertexMoves";             // accepted smoothing moves
constexpr const char* EnhancementFlips = "EnhancementFlips";   // boundary enhancement changes
constexpr const char* MisassignedVoxels = "MisassignedVoxels"; // before, after the enhancement
constexpr const char* OptimizerStopReason = "OptimizerStopReason"; // string
// Field data of the dual mesh (vtkCVDDualTetrahedralizer), one tuple each.
constexpr const char* DualAgreement = "DualAgreement"; // tets whose clusters meet at a grid vertex
constexpr const char* DualCoverage = "DualCoverage";   // such quadruples that are tets
constexpr const char* MisplacedVoxelFraction = "MisplacedVoxelFraction";
constexpr const char* FallbackRepairs = "FallbackRepairs"; // pinched stars fixed by the fallback
constexpr const char* DroppedSites = "DroppedSites";       // sites the repair left out
// Field data of a mesh against its image (Common/Misclassification, MeasureLabelAgreement).
constexpr const char* Misclassification = "Misclassification";   // foreground wrong or in no tet
constexpr const char* BackgroundFraction = "BackgroundFraction"; // background in tets / foreground
constexpr const char* MedianVolumeError = "MedianVolumeError";   // median |per-label error|
constexpr const char* ForegroundVoxels = "ForegroundVoxels";     // voxel centres of the labels
constexpr const char* UncoveredVoxels = "UncoveredVoxels";       // of them, in no tet
// Per label (one tuple per label of the image, in ascending label order).
constexpr const char* LabelValue = "LabelValue";             // the original label
constexpr const char* LabelVoxelVolume = "LabelVoxelVolume"; // its voxels x voxel volume
constexpr const char* LabelMeshVolume = "LabelMeshVolume";   // volume of its tets
constexpr const char* LabelVolumeError = "LabelVolumeError"; // mesh / voxel volume - 1
constexpr const char* LabelVoxelsRight = "LabelVoxelsRight"; // fraction of its voxels in its tets
constexpr const char* LabelVoxels = "LabelVoxels";           // its voxel centres (a count)
} // namespace ArrayNames
} // namespace voxeltet
