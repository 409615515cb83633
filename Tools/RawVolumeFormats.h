// What the header parsers of the voxeltet tool's raw-data formats share (RawVolume.h): the
// field readers, the checks every format ends with, and the three parsers, one file each
// (MetaImageHeader.cxx, NrrdHeader.cxx, InrHeader.cxx). Internal to Tools/.
#pragma once

#include "RawVolume.h"

#include <array>
#include <map>
#include <string>
#include <vector>

namespace voxeltet
{
namespace rawvolume
{
/// Far above any image that fits in memory, far below an overflow of the byte count.
constexpr long long MaximumVoxels = 1LL << 34;

/// The key = value (or key: value) fields of a header, keys as the format spells them.
using Fields = std::map<std::string, std::string>;

/// The value of the first of the keys that is present; empty if none is.
std::string FirstField(const Fields& fields, std::initializer_list<const char*> keys);

std::string Trim(const std::string& s);
std::vector<std::string> Words(const std::string& s);
/// A decimal integer and nothing else ("002" is 2; "1e5" and "32.5" are not integers).
bool ToInteger(const std::string& text, long long& value);
/// A finite or infinite real and nothing else (out of range is not a real).
bool ToReal(const std::string& text, double& value);
/// Exactly n reals separated by blanks.
bool ToReals(const std::string& text, std::size_t n, std::vector<double>& values);
std::string Join(const std::vector<double>& values);
/// Bytes per voxel of a VTK scalar type (0 for a type not read here).
int TypeSize(int scalarType);
/// A data file name relative to its header's directory, unless it is absolute.
std::string RelativeTo(const std::string& header, const std::string& name);
/// Checks what every format shares: positive sizes of sane product, a 3D image, a known
/// type, finite positive spacing, finite origin, an orthonormal direction.
bool CheckGeometry(const std::string& path, RawVolumeHeader& h, std::string& error);
/// Sets Direction and Spacing from three axis vectors (NRRD space directions, scaled columns).
bool FromAxisVectors(const std::array<std::array<double, 3>, 3>& axes, RawVolumeHeader& h);

/// The parsers: each fills h (Format, Frame, sizes, type, geometry, where the voxels are) and
/// ends with CheckGeometry; false with a one-line message naming the file and the field.
bool ReadMetaImageHeader(const std::string& path, RawVolumeHeader& h, std::string& error);
bool ReadNrrdHeader(const std::string& path, RawVolumeHeader& h, std::string& error);
bool ReadInrHeader(const std::string& path, RawVolumeHeader& h, std::string& error);
} // namespace rawvolume
} // namespace voxeltet
