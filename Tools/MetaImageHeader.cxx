// The MetaImage (.mha, .mhd) header parser: ITK's key = value lines up to ElementDataFile.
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

/// The key = value lines up to ElementDataFile (at most 1 MiB); headerEnd: the bytes they take.
bool ReadMetaFields(const std::string& path,
  const std::string& where,
  Fields& fields,
  long long& headerEnd,
  std::string& error)
{
  std::ifstream in(path, std::ios::binary);
  if (!in)
  {
    error = "cannot open '" + path + "'";
    return false;
  }
  std::string line;
  headerEnd = 0;
  while (std::getline(in, line))
  {
    headerEnd += static_cast<long long>(line.size()) + 1;
    if (headerEnd > (1 << 20))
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
      return true;
    }
  }
  error = where + "the header has no ElementDataFile line (not a MetaImage file?)";
  return false;
}

/// ObjectType, NDims, DimSize, ElementType, ElementNumberOfChannels, BinaryData.
bool ReadMetaLayout(const Fields& fields,
  const std::string& where,
  RawVolumeHeader& h,
  std::string& error)
{
  const std::string object = FirstField(fields, { "ObjectType" });
  if (fields.count("ObjectType") && LowerCase(object) != "image")
  {
    error = where + "ObjectType is '" + object + "', not Image";
    return false;
  }
  long long ndims = 0;
  if (!ToInteger(FirstField(fields, { "NDims" }), ndims))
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
  const std::string dimSize = FirstField(fields, { "DimSize" });
  const std::vector<std::string> dims = Words(dimSize);
  if (dims.size() != 3 || !ToInteger(dims[0], h.Dims[0]) || !ToInteger(dims[1], h.Dims[1]) ||
      !ToInteger(dims[2], h.Dims[2]))
  {
    error = where + "DimSize '" + dimSize + "' is not three integers";
    return false;
  }
  const std::string type = FirstField(fields, { "ElementType" });
  if (!MetaType(type, h.ScalarType))
  {
    error = where + "unknown ElementType '" + type +
            "' (expected MET_UCHAR, MET_CHAR, MET_SHORT, MET_USHORT, MET_INT, MET_UINT, "
            "MET_LONG_LONG, MET_ULONG_LONG, MET_FLOAT or MET_DOUBLE)";
    return false;
  }
  const std::string channels = FirstField(fields, { "ElementNumberOfChannels" });
  if (!channels.empty() && Trim(channels) != "1")
  {
    error = where + "ElementNumberOfChannels = " + channels + ": a label image has one";
    return false;
  }
  if (fields.count("BinaryData") && !IsTrue(fields.at("BinaryData")))
  {
    error = where + "ASCII MetaImage data (BinaryData = False) is not supported";
    return false;
  }
  return true;
}

/// ElementSpacing, Offset and TransformMatrix (or their older names).
bool ReadMetaGeometry(const Fields& fields,
  const std::string& where,
  RawVolumeHeader& h,
  std::string& error)
{
  std::vector<double> v;
  const std::string spacing = FirstField(fields, { "ElementSpacing", "ElementSize" });
  if (!spacing.empty())
  {
    if (!ToReals(spacing, 3, v))
    {
      error = where + "ElementSpacing '" + spacing + "' is not three numbers";
      return false;
    }
    h.Spacing = { v[0], v[1], v[2] };
  }
  const std::string origin = FirstField(fields, { "Offset", "Origin", "Position" });
  if (!origin.empty())
  {
    if (!ToReals(origin, 3, v))
    {
      error = where + "Offset '" + origin + "' is not three numbers";
      return false;
    }
    h.Origin = { v[0], v[1], v[2] };
  }
  const std::string matrix = FirstField(fields, { "TransformMatrix", "Rotation", "Orientation" });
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
  return true;
}

/// Byte order, compression, ElementDataFile (LOCAL or a file beside the header), HeaderSize.
bool ReadMetaData(const std::string& path,
  const Fields& fields,
  long long headerEnd,
  const std::string& where,
  RawVolumeHeader& h,
  std::string& error)
{
  h.BigEndian = IsTrue(FirstField(fields, { "BinaryDataByteOrderMSB", "ElementByteOrderMSB" }));
  const bool compressed = IsTrue(FirstField(fields, { "CompressedData" }));
  h.Encoding = compressed ? RawVolumeHeader::Compression::Zlib : RawVolumeHeader::Compression::None;
  const std::string file = FirstField(fields, { "ElementDataFile" });
  long long headerSize = 0;
  const std::string skip = FirstField(fields, { "HeaderSize" });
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
  return true;
}
} // namespace

bool ReadMetaImageHeader(const std::string& path, RawVolumeHeader& h, std::string& error)
{
  h.Format = "MetaImage";
  h.Frame = "LPS"; // MetaImage and ITK: DICOM patient coordinates
  const std::string where = "'" + path + "' (MetaImage): ";
  Fields fields;
  long long headerEnd = 0;
  return ReadMetaFields(path, where, fields, headerEnd, error) &&
         ReadMetaLayout(fields, where, h, error) && ReadMetaGeometry(fields, where, h, error) &&
         ReadMetaData(path, fields, headerEnd, where, h, error) && CheckGeometry(path, h, error);
}
} // namespace rawvolume
} // namespace voxeltet
