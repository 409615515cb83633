// The raw-data volume formats of the voxeltet tool, read here rather than by VTK's readers
// (which abort on a negative size, read a truncated file or a missing data file as zeros and
// drop the MetaImage TransformMatrix and the NRRD space directions): MetaImage (.mha, .mhd),
// NRRD (.nrrd, .nhdr) and INRIMAGE-4 (.inr, .inr.gz). The header is checked in full (sizes,
// element type, spacing, origin, direction, the data file and its length) before any voxel
// memory is allocated; the data may be raw or zlib/gzip compressed, either byte order.
#pragma once

#include <vtkSmartPointer.h>

#include <array>
#include <string>

class vtkImageData;

namespace voxeltet
{
/// What a header says: where the voxels are, their type and the image's physical geometry
/// (world = Origin + Direction * (index * Spacing), Direction column a = image axis a).
struct RawVolumeHeader
{
  std::string Format; // "MetaImage", "NRRD", "INRIMAGE"
  std::array<long long, 3> Dims{ 0, 0, 0 };
  int ScalarType = 0; // VTK_UNSIGNED_CHAR, VTK_SHORT, VTK_FLOAT, ...
  bool BigEndian = false;
  std::string DataFile;     // the file holding the voxels (the header itself for LOCAL / .nrrd)
  long long DataOffset = 0; // byte offset of the voxels in DataFile; -1: they end the file
  enum class Compression
  {
    None,
    Zlib,     // a zlib or gzip stream from DataOffset (MetaImage CompressedData, NRRD gzip)
    WholeFile // the whole file is gzipped, the header inside it (.inr.gz)
  };
  Compression Encoding = Compression::None;
  std::array<double, 3> Spacing{ 1, 1, 1 };
  std::array<double, 3> Origin{ 0, 0, 0 };
  std::array<double, 9> Direction{ 1, 0, 0, 0, 1, 0, 0, 0, 1 }; // row-major
  std::string Frame; // the world frame of the coordinates: "LPS", "RAS" or "" (unknown)
};

/// True when the file name (lower case) is one of the formats read here.
bool IsRawVolumeFile(const std::string& lowerCaseName);

/// Parses and checks the header of a .mha/.mhd/.nrrd/.nhdr/.inr/.inr.gz file. False with a
/// one-line message when the header is malformed or describes no readable 3D volume.
bool ReadRawVolumeHeader(const std::string& path, RawVolumeHeader& header, std::string& error);

/// Reads the voxels the header describes into an image with its geometry (one scalar
/// component named "ImageScalars"). False with a message when the data are missing,
/// truncated or corrupt.
bool ReadRawVolume(const RawVolumeHeader& header,
  vtkSmartPointer<vtkImageData>& image,
  std::string& error);

/// Checks that a direction matrix is a finite orthonormal basis (within 1e-4): the geometry
/// the filters accept. False with a message naming what is wrong.
bool CheckDirection(const std::array<double, 9>& direction, std::string& error);
} // namespace voxeltet
