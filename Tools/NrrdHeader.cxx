// The NRRD (.nrrd, .nhdr) header parser: the NRRD000x magic, "field: value" lines up to a blank
// line, attached or detached data.
#include "RawVolumeFormats.h"

#include "FileNames.h"

#include <vtkType.h>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <fstream>

namespace voxeltet
{
namespace rawvolume
{
namespace
{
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

/// The magic line, then the "field: value" lines up to the blank line (at most 1 MiB; comments
/// and key/value pairs skipped); read: the bytes they take.
bool ReadNrrdFields(const std::string& path,
  const std::string& where,
  Fields& fields,
  long long& read,
  std::string& error)
{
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
  read = static_cast<long long>(line.size()) + 1;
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
  return true;
}

/// type, dimension, sizes, encoding, endian.
bool ReadNrrdLayout(Fields& fields,
  const std::string& where,
  RawVolumeHeader& h,
  std::string& error)
{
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
  return true;
}

/// space, space directions (or spacings), space origin.
bool ReadNrrdGeometry(Fields& fields,
  const std::string& where,
  RawVolumeHeader& h,
  std::string& error)
{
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
  return true;
}

/// line skip, byte skip and the data file (the header's own or a detached one).
bool ReadNrrdData(const std::string& path,
  Fields& fields,
  long long read,
  const std::string& where,
  RawVolumeHeader& h,
  std::string& error)
{
  std::string line;
  const bool detached = fields.count("data file") || fields.count("datafile");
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
  return true;
}
} // namespace

bool ReadNrrdHeader(const std::string& path, RawVolumeHeader& h, std::string& error)
{
  h.Format = "NRRD";
  const std::string where = "'" + path + "' (NRRD): ";
  Fields fields;
  long long read = 0;
  return ReadNrrdFields(path, where, fields, read, error) &&
         ReadNrrdLayout(fields, where, h, error) && ReadNrrdGeometry(fields, where, h, error) &&
         ReadNrrdData(path, fields, read, where, h, error) && CheckGeometry(path, h, error);
}
} // namespace rawvolume
} // namespace voxeltet
