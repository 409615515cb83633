#include "RawVolume.h"

#include "FileNames.h"

#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkType.h>
#include <vtk_zlib.h>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <new>
#include <sstream>
#include <vector>

namespace voxeltet
{
namespace
{
/// Far above any image that fits in memory, far below an overflow of the byte count.
constexpr long long MaximumVoxels = 1LL << 34;
/// zlib cannot expand data by more than about 1032:1.
constexpr long long MaximumInflation = 1100;

std::string Trim(const std::string& s)
{
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos)
  {
    return std::string();
  }
  const auto last = s.find_last_not_of(" \t\r\n");
  return s.substr(first, last - first + 1);
}

std::vector<std::string> Words(const std::string& s)
{
  std::istringstream in(s);
  std::vector<std::string> words;
  std::string w;
  while (in >> w)
  {
    words.push_back(w);
  }
  return words;
}

/// A decimal integer and nothing else ("002" is 2; "1e5" and "32.5" are not integers).
bool ToInteger(const std::string& text, long long& value)
{
  const std::string t = Trim(text);
  if (t.empty() || t.size() > 18)
  {
    return false;
  }
  char* end = nullptr;
  errno = 0;
  value = std::strtoll(t.c_str(), &end, 10);
  return *end == '\0' && errno == 0;
}

bool ToReal(const std::string& text, double& value)
{
  const std::string t = Trim(text);
  if (t.empty())
  {
    return false;
  }
  char* end = nullptr;
  errno = 0;
  value = std::strtod(t.c_str(), &end);
  return *end == '\0' && errno != ERANGE;
}

/// n reals separated by blanks; finite unless allowNonFinite.
bool ToReals(const std::string& text, std::size_t n, std::vector<double>& values)
{
  const std::vector<std::string> words = Words(text);
  if (words.size() != n)
  {
    return false;
  }
  values.assign(n, 0.0);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!ToReal(words[i], values[i]))
    {
      return false;
    }
  }
  return true;
}

std::string Join(const std::vector<double>& values)
{
  std::ostringstream s;
  for (std::size_t i = 0; i < values.size(); ++i)
  {
    s << (i ? " " : "") << values[i];
  }
  return s.str();
}

int TypeSize(int scalarType)
{
  switch (scalarType)
  {
    case VTK_UNSIGNED_CHAR:
    case VTK_SIGNED_CHAR:
      return 1;
    case VTK_SHORT:
    case VTK_UNSIGNED_SHORT:
      return 2;
    case VTK_INT:
    case VTK_UNSIGNED_INT:
    case VTK_FLOAT:
      return 4;
    case VTK_LONG_LONG:
    case VTK_UNSIGNED_LONG_LONG:
    case VTK_DOUBLE:
      return 8;
    default:
      return 0;
  }
}

/// The directory of a header, for the data file names relative to it.
std::string RelativeTo(const std::string& header, const std::string& name)
{
  if (vtksys::SystemTools::FileIsFullPath(name))
  {
    return name;
  }
  std::string dir = vtksys::SystemTools::GetFilenamePath(header);
  return dir.empty() ? name : dir + "/" + name;
}

/// Checks what every format shares: positive sizes of sane product, a 3D image, a known
/// type, finite positive spacing, finite origin, an orthonormal direction.
bool CheckGeometry(const std::string& path, RawVolumeHeader& h, std::string& error)
{
  const std::string where = "'" + path + "' (" + h.Format + "): ";
  long long voxels = 1;
  for (int a = 0; a < 3; ++a)
  {
    if (h.Dims[a] <= 0 || h.Dims[a] > VTK_INT_MAX)
    {
      error = where + "the image size " + std::to_string(h.Dims[0]) + " x " +
              std::to_string(h.Dims[1]) + " x " + std::to_string(h.Dims[2]) +
              " is not a positive voxel count on every axis";
      return false;
    }
    voxels = voxels > MaximumVoxels / h.Dims[a] ? MaximumVoxels + 1 : voxels * h.Dims[a];
  }
  const std::string size = std::to_string(h.Dims[0]) + " x " + std::to_string(h.Dims[1]) + " x " +
                           std::to_string(h.Dims[2]);
  if (voxels > MaximumVoxels)
  {
    error = where + "the image size " + size + " is too large (more than 2^34 voxels)";
    return false;
  }
  if (h.Dims[0] == 1 || h.Dims[1] == 1 || h.Dims[2] == 1)
  {
    error = where + "the image is 2D (" + size + " voxels): VoxelTet meshes 3D volumes";
    return false;
  }
  if (TypeSize(h.ScalarType) == 0)
  {
    error = where + "unsupported voxel type";
    return false;
  }
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(h.Spacing[a]) || h.Spacing[a] <= 0)
    {
      error = where + "the voxel spacing " + Join({ h.Spacing[0], h.Spacing[1], h.Spacing[2] }) +
              " is not finite and positive on every axis";
      return false;
    }
    if (!std::isfinite(h.Origin[a]))
    {
      error =
        where + "the origin " + Join({ h.Origin[0], h.Origin[1], h.Origin[2] }) + " is not finite";
      return false;
    }
  }
  std::string why;
  if (!CheckDirection(h.Direction, why))
  {
    error = where + why;
    return false;
  }
  return true;
}

/// Sets Direction and Spacing from three axis vectors (NRRD space directions, scaled columns).
bool FromAxisVectors(const std::array<std::array<double, 3>, 3>& axes, RawVolumeHeader& h)
{
  for (int a = 0; a < 3; ++a)
  {
    const double n =
      std::sqrt(axes[a][0] * axes[a][0] + axes[a][1] * axes[a][1] + axes[a][2] * axes[a][2]);
    if (!std::isfinite(n) || n <= 0)
    {
      return false;
    }
    h.Spacing[a] = n;
    for (int r = 0; r < 3; ++r)
    {
      h.Direction[3 * r + a] = axes[a][r] / n;
    }
  }
  return true;
}

// ------------------------------------------------------------------------------------------
// MetaImage

bool MetaType(const std::string& name, int& type)
{
  static const std::map<std::string, int> types = { { "MET_UCHAR", VTK_UNSIGNED_CHAR },
    { "MET_CHAR", VTK_SIGNED_CHAR },
    { "MET_SHORT", VTK_SHORT },
    { "MET_USHORT", VTK_UNSIGNED_SHORT },
    { "MET_INT", VTK_INT },
    { "MET_UINT", VTK_UNSIGNED_INT },
    { "MET_LONG", VTK_INT },
    { "MET_ULONG", VTK_UNSIGNED_INT },
    { "MET_LONG_LONG", VTK_LONG_LONG },
    { "MET_ULONG_LONG", VTK_UNSIGNED_LONG_LONG },
    { "MET_FLOAT", VTK_FLOAT },
    { "MET_DOUBLE", VTK_DOUBLE } };
  const auto it = types.find(name);
  if (it == types.end())
  {
    return false;
  }
  type = it->second;
  return true;
}

bool IsTrue(const std::string& value)
{
  const std::string v = LowerCase(Trim(value));
  return v == "true" || v == "1" || v == "yes";
}

bool ReadMetaImageHeader(const std::string& path, RawVolumeHeader& h, std::string& error)
{
  h.Format = "MetaImage";
  h.Frame = "LPS"; // MetaImage and ITK: DICOM patient coordinates
  const std::string where = "'" + path + "' (MetaImage): ";
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    error = "cannot open '" + path + "'";
    return false;
  }
  std::map<std::string, std::string> fields;
  std::string line;
  bool ended = false;
  long long read = 0;
  while (std::getline(in, line))
  {
    read += static_cast<long long>(line.size()) + 1;
    if (read > (1 << 20))
    {
      break;
    }
    const auto eq = line.find('=');
    if (eq == std::string::npos)
    {
      if (Trim(line).empty())
      {
        continue;
      }
      error = where + "not a MetaImage header line: '" + Trim(line).substr(0, 60) + "'";
      return false;
    }
    const std::string key = Trim(line.substr(0, eq));
    fields[key] = Trim(line.substr(eq + 1));
    if (key == "ElementDataFile")
    {
      ended = true;
      break;
    }
  }
  if (!ended)
  {
    error = where + "the header has no ElementDataFile line (not a MetaImage file?)";
    return false;
  }
  const long long headerEnd = read;
  auto field = [&fields](const char* a, const char* b = nullptr, const char* c = nullptr)
  {
    for (const char* k : { a, b, c })
    {
      if (k && fields.count(k))
      {
        return fields[k];
      }
    }
    return std::string();
  };
  if (fields.count("ObjectType") && LowerCase(fields["ObjectType"]) != "image")
  {
    error = where + "ObjectType is '" + fields["ObjectType"] + "', not Image";
    return false;
  }
  long long ndims = 0;
  if (!ToInteger(field("NDims"), ndims))
  {
    error = where + "no valid NDims";
    return false;
  }
  if (ndims == 2)
  {
    error = where + "the image is 2D (NDims = 2): VoxelTet meshes 3D volumes";
    return false;
  }
  if (ndims != 3)
  {
    error = where + "NDims = " + std::to_string(ndims) + ": only 3D images are meshed";
    return false;
  }
  const std::vector<std::string> dims = Words(field("DimSize"));
  if (dims.size() != 3 || !ToInteger(dims[0], h.Dims[0]) || !ToInteger(dims[1], h.Dims[1]) ||
      !ToInteger(dims[2], h.Dims[2]))
  {
    error = where + "DimSize '" + field("DimSize") + "' is not three integers";
    return false;
  }
  const std::string type = field("ElementType");
  if (!MetaType(type, h.ScalarType))
  {
    error = where + "unknown ElementType '" + type +
            "' (expected MET_UCHAR, MET_CHAR, MET_SHORT, MET_USHORT, MET_INT, MET_UINT, "
            "MET_LONG_LONG, MET_ULONG_LONG, MET_FLOAT or MET_DOUBLE)";
    return false;
  }
  const std::string channels = field("ElementNumberOfChannels");
  if (!channels.empty() && Trim(channels) != "1")
  {
    error = where + "ElementNumberOfChannels = " + channels + ": a label image has one";
    return false;
  }
  if (fields.count("BinaryData") && !IsTrue(fields["BinaryData"]))
  {
    error = where + "ASCII MetaImage data (BinaryData = False) is not supported";
    return false;
  }
  std::vector<double> v;
  const std::string spacing = field("ElementSpacing", "ElementSize");
  if (!spacing.empty())
  {
    if (!ToReals(spacing, 3, v))
    {
      error = where + "ElementSpacing '" + spacing + "' is not three numbers";
      return false;
    }
    h.Spacing = { v[0], v[1], v[2] };
  }
  const std::string origin = field("Offset", "Origin", "Position");
  if (!origin.empty())
  {
    if (!ToReals(origin, 3, v))
    {
      error = where + "Offset '" + origin + "' is not three numbers";
      return false;
    }
    h.Origin = { v[0], v[1], v[2] };
  }
  const std::string matrix = field("TransformMatrix", "Rotation", "Orientation");
  if (!matrix.empty())
  {
    if (!ToReals(matrix, 9, v))
    {
      error = where + "TransformMatrix '" + matrix + "' is not nine numbers";
      return false;
    }
    // As ITK reads it: the values i*3 .. i*3+2 are the direction of image axis i.
    for (int a = 0; a < 3; ++a)
    {
      for (int r = 0; r < 3; ++r)
      {
        h.Direction[3 * r + a] = v[3 * a + r];
      }
    }
  }
  h.BigEndian = IsTrue(field("BinaryDataByteOrderMSB", "ElementByteOrderMSB"));
  const bool compressed = IsTrue(field("CompressedData"));
  h.Encoding = compressed ? RawVolumeHeader::Compression::Zlib : RawVolumeHeader::Compression::None;
  const std::string file = fields["ElementDataFile"];
  long long headerSize = 0;
  const std::string skip = field("HeaderSize");
  if (!skip.empty() && (!ToInteger(skip, headerSize) || headerSize < -1))
  {
    error = where + "HeaderSize '" + skip + "' is not an integer >= -1";
    return false;
  }
  if (file.empty())
  {
    error = where + "ElementDataFile is empty";
    return false;
  }
  if (file == "LOCAL")
  {
    h.DataFile = path;
    h.DataOffset = headerEnd + std::max(0LL, headerSize);
  }
  else
  {
    if (file.find('%') != std::string::npos || LowerCase(Words(file)[0]) == "list")
    {
      error = where + "ElementDataFile '" + file + "' (a list of slice files) is not supported";
      return false;
    }
    h.DataFile = RelativeTo(path, file);
    h.DataOffset = headerSize;
    if (!vtksys::SystemTools::FileExists(h.DataFile, true))
    {
      error = where + "its data file '" + h.DataFile + "' (ElementDataFile) does not exist";
      return false;
    }
  }
  if (compressed && h.DataOffset < 0)
  {
    error = where + "HeaderSize = -1 with CompressedData is not supported";
    return false;
  }
  return CheckGeometry(path, h, error);
}

// ------------------------------------------------------------------------------------------
// NRRD

bool NrrdType(const std::string& name, int& type)
{
  static const std::map<std::string, int> types = { { "uchar", VTK_UNSIGNED_CHAR },
    { "unsigned char", VTK_UNSIGNED_CHAR },
    { "uint8", VTK_UNSIGNED_CHAR },
    { "uint8_t", VTK_UNSIGNED_CHAR },
    { "signed char", VTK_SIGNED_CHAR },
    { "int8", VTK_SIGNED_CHAR },
    { "int8_t", VTK_SIGNED_CHAR },
    { "short", VTK_SHORT },
    { "short int", VTK_SHORT },
    { "signed short", VTK_SHORT },
    { "signed short int", VTK_SHORT },
    { "int16", VTK_SHORT },
    { "int16_t", VTK_SHORT },
    { "ushort", VTK_UNSIGNED_SHORT },
    { "unsigned short", VTK_UNSIGNED_SHORT },
    { "unsigned short int", VTK_UNSIGNED_SHORT },
    { "uint16", VTK_UNSIGNED_SHORT },
    { "uint16_t", VTK_UNSIGNED_SHORT },
    { "int", VTK_INT },
    { "signed int", VTK_INT },
    { "int32", VTK_INT },
    { "int32_t", VTK_INT },
    { "uint", VTK_UNSIGNED_INT },
    { "unsigned int", VTK_UNSIGNED_INT },
    { "uint32", VTK_UNSIGNED_INT },
    { "uint32_t", VTK_UNSIGNED_INT },
    { "longlong", VTK_LONG_LONG },
    { "long long", VTK_LONG_LONG },
    { "long long int", VTK_LONG_LONG },
    { "signed long long", VTK_LONG_LONG },
    { "signed long long int", VTK_LONG_LONG },
    { "int64", VTK_LONG_LONG },
    { "int64_t", VTK_LONG_LONG },
    { "ulonglong", VTK_UNSIGNED_LONG_LONG },
    { "unsigned long long", VTK_UNSIGNED_LONG_LONG },
    { "unsigned long long int", VTK_UNSIGNED_LONG_LONG },
    { "uint64", VTK_UNSIGNED_LONG_LONG },
    { "uint64_t", VTK_UNSIGNED_LONG_LONG },
    { "float", VTK_FLOAT },
    { "double", VTK_DOUBLE } };
  const auto it = types.find(LowerCase(Trim(name)));
  if (it == types.end())
  {
    return false;
  }
  type = it->second;
  return true;
}

/// "(1,0,0)" -> three numbers; "none" is not a vector.
bool NrrdVector(const std::string& text, std::array<double, 3>& v)
{
  std::string t = Trim(text);
  if (t.size() < 2 || t.front() != '(' || t.back() != ')')
  {
    return false;
  }
  t = t.substr(1, t.size() - 2);
  std::replace(t.begin(), t.end(), ',', ' ');
  std::vector<double> values;
  if (!ToReals(t, 3, values))
  {
    return false;
  }
  v = { values[0], values[1], values[2] };
  return true;
}

/// "(a,b,c) (d,e,f) (g,h,i)" -> the vectors (blanks inside the parentheses allowed).
bool NrrdVectors(const std::string& text, std::vector<std::array<double, 3>>& vectors)
{
  vectors.clear();
  std::size_t pos = 0;
  while (true)
  {
    pos = text.find_first_not_of(" \t", pos);
    if (pos == std::string::npos)
    {
      return true;
    }
    const auto close = text.find(')', pos);
    if (text[pos] != '(' || close == std::string::npos)
    {
      return false;
    }
    std::array<double, 3> v;
    if (!NrrdVector(text.substr(pos, close - pos + 1), v))
    {
      return false;
    }
    vectors.push_back(v);
    pos = close + 1;
  }
}

std::string NrrdFrame(const std::string& space)
{
  const std::string s = LowerCase(Trim(space));
  if (s == "left-posterior-superior" || s == "lps" || s == "scanner-xyz")
  {
    return "LPS";
  }
  if (s == "right-anterior-superior" || s == "ras")
  {
    return "RAS";
  }
  if (s == "left-anterior-superior" || s == "las")
  {
    return "LAS";
  }
  return "";
}

bool ReadNrrdHeader(const std::string& path, RawVolumeHeader& h, std::string& error)
{
  h.Format = "NRRD";
  const std::string where = "'" + path + "' (NRRD): ";
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    error = "cannot open '" + path + "'";
    return false;
  }
  std::string line;
  if (!std::getline(in, line) || line.compare(0, 7, "NRRD000") != 0)
  {
    error = where + "no NRRD000x magic on the first line";
    return false;
  }
  long long read = static_cast<long long>(line.size()) + 1;
  std::map<std::string, std::string> fields;
  bool ended = false;
  while (std::getline(in, line))
  {
    read += static_cast<long long>(line.size()) + 1;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    if (line.empty())
    {
      ended = true;
      break;
    }
    if (line[0] == '#' || line.find(":=") != std::string::npos)
    {
      continue; // comments, key/value pairs
    }
    const auto colon = line.find(": ");
    if (colon == std::string::npos)
    {
      error = where + "not a NRRD field line: '" + line.substr(0, 60) + "'";
      return false;
    }
    fields[LowerCase(line.substr(0, colon))] = Trim(line.substr(colon + 2));
    if (read > (1 << 20))
    {
      break;
    }
  }
  const bool detached = fields.count("data file") || fields.count("datafile");
  if (!ended && !detached)
  {
    error = where + "the header does not end with a blank line (no data follows it)";
    return false;
  }
  if (!NrrdType(fields["type"], h.ScalarType))
  {
    error = where + "unknown or unsupported type '" + fields["type"] + "'";
    return false;
  }
  long long dimension = 0;
  if (!ToInteger(fields["dimension"], dimension))
  {
    error = where + "no valid dimension field";
    return false;
  }
  if (dimension == 2)
  {
    error = where + "the image is 2D (dimension: 2): VoxelTet meshes 3D volumes";
    return false;
  }
  if (dimension != 3)
  {
    error = where + "dimension: " + std::to_string(dimension) + ": only 3D images are meshed";
    return false;
  }
  const std::vector<std::string> sizes = Words(fields["sizes"]);
  if (sizes.size() != 3 || !ToInteger(sizes[0], h.Dims[0]) || !ToInteger(sizes[1], h.Dims[1]) ||
      !ToInteger(sizes[2], h.Dims[2]))
  {
    error = where + "sizes '" + fields["sizes"] + "' is not three integers";
    return false;
  }
  const std::string encoding = LowerCase(fields["encoding"]);
  if (encoding == "gzip" || encoding == "gz")
  {
    h.Encoding = RawVolumeHeader::Compression::Zlib;
  }
  else if (encoding != "raw")
  {
    error = where + "encoding '" + fields["encoding"] + "' is not supported (raw or gzip)";
    return false;
  }
  const std::string endian = LowerCase(fields["endian"]);
  if (!endian.empty() && endian != "little" && endian != "big")
  {
    error = where + "endian '" + fields["endian"] + "' is neither little nor big";
    return false;
  }
  h.BigEndian = endian == "big";
  h.Frame = NrrdFrame(fields["space"]);
  std::vector<double> v;
  if (fields.count("space directions"))
  {
    std::vector<std::array<double, 3>> axes;
    if (!NrrdVectors(fields["space directions"], axes) || axes.size() != 3)
    {
      error = where + "space directions '" + fields["space directions"] +
              "' are not three (x,y,z) vectors";
      return false;
    }
    if (!FromAxisVectors({ axes[0], axes[1], axes[2] }, h))
    {
      error =
        where + "a space direction '" + fields["space directions"] + "' is zero or not finite";
      return false;
    }
  }
  else if (fields.count("spacings"))
  {
    if (!ToReals(fields["spacings"], 3, v))
    {
      error = where + "spacings '" + fields["spacings"] + "' is not three numbers";
      return false;
    }
    h.Spacing = { v[0], v[1], v[2] };
  }
  if (fields.count("space origin"))
  {
    std::array<double, 3> o;
    if (!NrrdVector(fields["space origin"], o))
    {
      error = where + "space origin '" + fields["space origin"] + "' is not an (x,y,z) vector";
      return false;
    }
    h.Origin = o;
  }
  long long lineSkip = 0, byteSkip = 0;
  if (fields.count("line skip") && (!ToInteger(fields["line skip"], lineSkip) || lineSkip < 0))
  {
    error = where + "line skip '" + fields["line skip"] + "' is not an integer >= 0";
    return false;
  }
  if (fields.count("byte skip") &&
      (!ToInteger(fields["byte skip"], byteSkip) || byteSkip < -1 ||
        (byteSkip == -1 && h.Encoding != RawVolumeHeader::Compression::None)))
  {
    error = where + "byte skip '" + fields["byte skip"] + "' is not supported";
    return false;
  }
  if (detached)
  {
    const std::string file = fields.count("data file") ? fields["data file"] : fields["datafile"];
    if (file.find('%') != std::string::npos || Words(file).size() != 1 ||
        LowerCase(file).compare(0, 4, "list") == 0)
    {
      error = where + "data file '" + file + "' (several data files) is not supported";
      return false;
    }
    h.DataFile = RelativeTo(path, file);
    if (!vtksys::SystemTools::FileExists(h.DataFile, true))
    {
      error = where + "its data file '" + h.DataFile + "' does not exist";
      return false;
    }
    read = 0;
  }
  else
  {
    h.DataFile = path;
  }
  if (lineSkip > 0)
  {
    std::ifstream data(h.DataFile, std::ios::binary);
    data.seekg(read);
    for (long long i = 0; i < lineSkip; ++i)
    {
      if (!std::getline(data, line))
      {
        error = where + "the data file ends within the 'line skip' lines";
        return false;
      }
      read += static_cast<long long>(line.size()) + 1;
    }
  }
  h.DataOffset = byteSkip == -1 ? -1 : read + byteSkip;
  return CheckGeometry(path, h, error);
}

// ------------------------------------------------------------------------------------------
// INRIMAGE-4

/// The whole header of an .inr or .inr.gz: 256-byte blocks up to the one holding "##}".
bool InrHeaderText(const std::string& path, std::string& text, std::string& error)
{
  gzFile file = gzopen(path.c_str(), "rb"); // reads plain files as they are
  if (!file)
  {
    error = "cannot open '" + path + "'";
    return false;
  }
  text.clear();
  char block[256];
  bool ok = false;
  for (int i = 0; i < 64; ++i)
  {
    const int n = gzread(file, block, sizeof(block));
    if (n != static_cast<int>(sizeof(block)))
    {
      break;
    }
    text.append(block, sizeof(block));
    if (text.compare(0, 13, "#INRIMAGE-4#{") != 0)
    {
      break;
    }
    if (text.find("##}") != std::string::npos)
    {
      ok = true;
      break;
    }
  }
  gzclose(file);
  if (!ok)
  {
    error = "'" + path + "' (INRIMAGE): no complete '#INRIMAGE-4#{ ... ##}' header";
    return false;
  }
  return true;
}

bool ReadInrHeader(const std::string& path, RawVolumeHeader& h, std::string& error)
{
  h.Format = "INRIMAGE";
  const std::string where = "'" + path + "' (INRIMAGE): ";
  std::string text;
  if (!InrHeaderText(path, text, error))
  {
    return false;
  }
  std::map<std::string, std::string> fields;
  std::istringstream in(text.substr(0, text.find("##}")));
  std::string line;
  while (std::getline(in, line))
  {
    const auto eq = line.find('=');
    if (eq != std::string::npos && line[0] != '#')
    {
      fields[Trim(line.substr(0, eq))] = Trim(line.substr(eq + 1));
    }
  }
  const char* dimKeys[3] = { "XDIM", "YDIM", "ZDIM" };
  for (int a = 0; a < 3; ++a)
  {
    if (!ToInteger(fields[dimKeys[a]], h.Dims[a]))
    {
      error = where + dimKeys[a] + "='" + fields[dimKeys[a]] + "' is not an integer";
      return false;
    }
  }
  if (fields.count("VDIM") && Trim(fields["VDIM"]) != "1")
  {
    error = where + "VDIM=" + fields["VDIM"] + ": a label image has one value per voxel";
    return false;
  }
  const std::string type = LowerCase(fields["TYPE"]);
  long long bits = 0;
  const std::vector<std::string> pixsize = Words(fields["PIXSIZE"]);
  if (pixsize.empty() || !ToInteger(pixsize[0], bits))
  {
    error = where + "PIXSIZE='" + fields["PIXSIZE"] + "' is not '<n> bits'";
    return false;
  }
  h.ScalarType = 0;
  if (type == "unsigned fixed")
  {
    h.ScalarType = bits == 8    ? VTK_UNSIGNED_CHAR
                   : bits == 16 ? VTK_UNSIGNED_SHORT
                   : bits == 32 ? VTK_UNSIGNED_INT
                   : bits == 64 ? VTK_UNSIGNED_LONG_LONG
                                : 0;
  }
  else if (type == "signed fixed")
  {
    h.ScalarType = bits == 8    ? VTK_SIGNED_CHAR
                   : bits == 16 ? VTK_SHORT
                   : bits == 32 ? VTK_INT
                   : bits == 64 ? VTK_LONG_LONG
                                : 0;
  }
  else if (type == "float")
  {
    h.ScalarType = bits == 32 ? VTK_FLOAT : bits == 64 ? VTK_DOUBLE : 0;
  }
  if (h.ScalarType == 0)
  {
    error = where + "TYPE='" + fields["TYPE"] + "' with PIXSIZE='" + fields["PIXSIZE"] +
            "' is not supported (unsigned fixed, signed fixed or float)";
    return false;
  }
  const std::string cpu = LowerCase(fields["CPU"]);
  if (cpu == "sun" || cpu == "sgi")
  {
    h.BigEndian = true;
  }
  else if (!cpu.empty() && cpu != "decm" && cpu != "alpha" && cpu != "pc")
  {
    error = where + "CPU='" + fields["CPU"] + "' is not decm, alpha, pc, sun or sgi";
    return false;
  }
  const char* spacingKeys[3] = { "VX", "VY", "VZ" };
  const char* originKeys[3] = { "XO", "YO", "ZO" };
  for (int a = 0; a < 3; ++a)
  {
    if (fields.count(spacingKeys[a]) && !ToReal(fields[spacingKeys[a]], h.Spacing[a]))
    {
      error = where + spacingKeys[a] + "='" + fields[spacingKeys[a]] + "' is not a number";
      return false;
    }
    if (fields.count(originKeys[a]) && !ToReal(fields[originKeys[a]], h.Origin[a]))
    {
      error = where + originKeys[a] + "='" + fields[originKeys[a]] + "' is not a number";
      return false;
    }
  }
  h.DataFile = path;
  h.DataOffset = static_cast<long long>(text.size());
  h.Encoding = EndsWith(LowerCase(path), ".gz") ? RawVolumeHeader::Compression::WholeFile
                                                : RawVolumeHeader::Compression::None;
  return CheckGeometry(path, h, error);
}

// ------------------------------------------------------------------------------------------
// The voxels

std::string Describe(const RawVolumeHeader& h)
{
  return std::to_string(h.Dims[0]) + " x " + std::to_string(h.Dims[1]) + " x " +
         std::to_string(h.Dims[2]) + " voxels of " + std::to_string(TypeSize(h.ScalarType)) +
         " bytes";
}

bool ReadPlain(const RawVolumeHeader& h, char* out, long long bytes, std::string& error)
{
  const long long size = static_cast<long long>(vtksys::SystemTools::FileLength(h.DataFile));
  const long long offset = h.DataOffset < 0 ? size - bytes : h.DataOffset;
  const long long available = std::max(0LL, size - std::max(0LL, offset));
  if (offset < 0 || available < bytes)
  {
    error = "'" + h.DataFile + "' is truncated: it has " + std::to_string(available) +
            " bytes of voxel data where the header (" + Describe(h) + ") needs " +
            std::to_string(bytes);
    return false;
  }
  std::ifstream in(h.DataFile, std::ios::binary);
  in.seekg(offset);
  in.read(out, bytes);
  if (!in || in.gcount() != bytes)
  {
    error = "cannot read the voxel data of '" + h.DataFile + "'";
    return false;
  }
  return true;
}

bool ReadZlib(const RawVolumeHeader& h, char* out, long long bytes, std::string& error)
{
  const long long size = static_cast<long long>(vtksys::SystemTools::FileLength(h.DataFile));
  const long long available = size - h.DataOffset;
  if (available <= 0)
  {
    error = "'" + h.DataFile + "' is truncated: it holds no compressed voxel data";
    return false;
  }
  std::vector<unsigned char> packed(static_cast<std::size_t>(available));
  std::ifstream in(h.DataFile, std::ios::binary);
  in.seekg(h.DataOffset);
  in.read(reinterpret_cast<char*>(packed.data()), available);
  if (!in)
  {
    error = "cannot read the voxel data of '" + h.DataFile + "'";
    return false;
  }
  z_stream z;
  std::memset(&z, 0, sizeof(z));
  if (inflateInit2(&z, 15 + 32) != Z_OK) // zlib or gzip, detected from the stream
  {
    error = "zlib failed to start";
    return false;
  }
  long long done = 0;
  int status = Z_OK;
  std::size_t used = 0;
  // In chunks: zlib counts in 32-bit unsigned integers.
  while (done < bytes && status == Z_OK)
  {
    const std::size_t in_chunk = std::min<std::size_t>(packed.size() - used, 1u << 30);
    z.next_in = packed.data() + used;
    z.avail_in = static_cast<uInt>(in_chunk);
    const long long out_chunk = std::min<long long>(bytes - done, 1LL << 30);
    z.next_out = reinterpret_cast<Bytef*>(out + done);
    z.avail_out = static_cast<uInt>(out_chunk);
    status = inflate(&z, Z_NO_FLUSH);
    used += in_chunk - z.avail_in;
    done += out_chunk - static_cast<long long>(z.avail_out);
    if (status == Z_BUF_ERROR && z.avail_out > 0 && used == packed.size())
    {
      break; // the input ended in the middle of the stream
    }
    if (status == Z_BUF_ERROR)
    {
      status = Z_OK;
    }
  }
  inflateEnd(&z);
  if (status != Z_OK && status != Z_STREAM_END)
  {
    if (status != Z_BUF_ERROR)
    {
      error = "'" + h.DataFile + "': the compressed voxel data are corrupt (zlib error " +
              std::to_string(status) + ")";
      return false;
    }
  }
  if (done < bytes)
  {
    error = "'" + h.DataFile + "' is truncated: its compressed data give " + std::to_string(done) +
            " bytes where the header (" + Describe(h) + ") needs " + std::to_string(bytes);
    return false;
  }
  return true;
}

bool ReadWholeFileGzip(const RawVolumeHeader& h, char* out, long long bytes, std::string& error)
{
  gzFile file = gzopen(h.DataFile.c_str(), "rb");
  if (!file)
  {
    error = "cannot open '" + h.DataFile + "'";
    return false;
  }
  gzbuffer(file, 1 << 17);
  std::vector<char> header(static_cast<std::size_t>(h.DataOffset));
  long long done = 0;
  bool ok = gzread(file, header.data(), static_cast<unsigned>(header.size())) ==
            static_cast<int>(header.size());
  while (ok && done < bytes)
  {
    const unsigned chunk = static_cast<unsigned>(std::min<long long>(bytes - done, 1LL << 30));
    const int n = gzread(file, out + done, chunk);
    if (n <= 0)
    {
      break;
    }
    done += n;
  }
  int code = Z_OK;
  const char* message = gzerror(file, &code);
  gzclose(file);
  if (code != Z_OK && code != Z_BUF_ERROR)
  {
    error = "'" + h.DataFile + "': the compressed data are corrupt (" +
            std::string(message ? message : "zlib error") + ")";
    return false;
  }
  if (done < bytes)
  {
    error = "'" + h.DataFile + "' is truncated: it holds " + std::to_string(done) +
            " bytes of voxel data where the header (" + Describe(h) + ") needs " +
            std::to_string(bytes);
    return false;
  }
  return true;
}

void SwapBytes(char* data, long long count, int size)
{
  for (long long i = 0; i < count; ++i)
  {
    std::reverse(data + i * size, data + (i + 1) * size);
  }
}

bool HostIsBigEndian()
{
  const std::uint16_t one = 1;
  unsigned char first = 0;
  std::memcpy(&first, &one, 1);
  return first == 0;
}
} // namespace

bool CheckDirection(const std::array<double, 9>& d, std::string& error)
{
  for (double x : d)
  {
    if (!std::isfinite(x))
    {
      error = "the direction matrix is not finite";
      return false;
    }
  }
  for (int a = 0; a < 3; ++a)
  {
    for (int b = a; b < 3; ++b)
    {
      const double dot = d[a] * d[b] + d[3 + a] * d[3 + b] + d[6 + a] * d[6 + b];
      if (std::abs(dot - (a == b ? 1.0 : 0.0)) > 1e-4)
      {
        error = "the direction matrix (" + Join(std::vector<double>(d.begin(), d.end())) +
                ") is not orthonormal (a sheared or scaled grid cannot be meshed)";
        return false;
      }
    }
  }
  return true;
}

bool IsRawVolumeFile(const std::string& name)
{
  for (const char* ext : { ".mha", ".mhd", ".nrrd", ".nhdr", ".inr", ".inr.gz" })
  {
    if (EndsWith(name, ext))
    {
      return true;
    }
  }
  return false;
}

bool ReadRawVolumeHeader(const std::string& path, RawVolumeHeader& header, std::string& error)
{
  header = RawVolumeHeader();
  const std::string name = LowerCase(path);
  if (vtksys::SystemTools::FileLength(path) == 0)
  {
    error = "'" + path + "' is empty";
    return false;
  }
  if (EndsWith(name, ".mha") || EndsWith(name, ".mhd"))
  {
    return ReadMetaImageHeader(path, header, error);
  }
  if (EndsWith(name, ".nrrd") || EndsWith(name, ".nhdr"))
  {
    return ReadNrrdHeader(path, header, error);
  }
  if (EndsWith(name, ".inr") || EndsWith(name, ".inr.gz"))
  {
    return ReadInrHeader(path, header, error);
  }
  error = "'" + path + "' is not a MetaImage, NRRD or INRIMAGE file";
  return false;
}

bool ReadRawVolume(const RawVolumeHeader& h,
  vtkSmartPointer<vtkImageData>& image,
  std::string& error)
{
  const int size = TypeSize(h.ScalarType);
  const long long voxels = h.Dims[0] * h.Dims[1] * h.Dims[2];
  const long long bytes = voxels * size;
  if (h.Encoding == RawVolumeHeader::Compression::Zlib)
  {
    const long long packed =
      static_cast<long long>(vtksys::SystemTools::FileLength(h.DataFile)) - h.DataOffset;
    if (packed <= 0 || bytes / MaximumInflation > packed)
    {
      error = "'" + h.DataFile + "' is truncated: " + std::to_string(std::max(0LL, packed)) +
              " compressed bytes cannot hold the " + Describe(h) + " of its header";
      return false;
    }
  }
  else if (h.Encoding == RawVolumeHeader::Compression::WholeFile &&
           bytes / MaximumInflation >
             static_cast<long long>(vtksys::SystemTools::FileLength(h.DataFile)))
  {
    error = "'" + h.DataFile + "' is truncated: it is too small for the " + Describe(h) +
            " of its header";
    return false;
  }
  else if (h.Encoding == RawVolumeHeader::Compression::None)
  {
    const long long fileSize = static_cast<long long>(vtksys::SystemTools::FileLength(h.DataFile));
    const long long available = fileSize - std::max(0LL, h.DataOffset);
    if (available < bytes)
    {
      error = "'" + h.DataFile + "' is truncated: it has " +
              std::to_string(std::max(0LL, available)) + " bytes of voxel data where the header (" +
              Describe(h) + ") needs " + std::to_string(bytes);
      return false;
    }
  }
  vtkSmartPointer<vtkDataArray> array;
  try
  {
    array.TakeReference(vtkDataArray::CreateDataArray(h.ScalarType));
    array->SetName("ImageScalars");
    if (!array->SetNumberOfValues(static_cast<vtkIdType>(voxels)) ||
        array->GetNumberOfTuples() != voxels)
    {
      throw std::bad_alloc();
    }
  }
  catch (const std::bad_alloc&)
  {
    error = "not enough memory for the " + Describe(h) + " of '" + h.DataFile + "'";
    return false;
  }
  char* out = static_cast<char*>(array->GetVoidPointer(0));
  bool ok = false;
  switch (h.Encoding)
  {
    case RawVolumeHeader::Compression::None:
      ok = ReadPlain(h, out, bytes, error);
      break;
    case RawVolumeHeader::Compression::Zlib:
      ok = ReadZlib(h, out, bytes, error);
      break;
    case RawVolumeHeader::Compression::WholeFile:
      ok = ReadWholeFileGzip(h, out, bytes, error);
      break;
  }
  if (!ok)
  {
    return false;
  }
  if (size > 1 && h.BigEndian != HostIsBigEndian())
  {
    SwapBytes(out, voxels, size);
  }
  image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(
    static_cast<int>(h.Dims[0]), static_cast<int>(h.Dims[1]), static_cast<int>(h.Dims[2]));
  image->SetSpacing(h.Spacing.data());
  image->SetOrigin(h.Origin.data());
  image->SetDirectionMatrix(h.Direction.data());
  image->GetPointData()->SetScalars(array);
  return true;
}
} // namespace voxeltet
