// The INRIMAGE-4 (.inr, .inr.gz) header parser: 256-byte blocks of KEY=value lines up to "##}".
#include "RawVolumeFormats.h"

#include "FileNames.h"

#include <vtkType.h>
#include <vtk_zlib.h>

#include <sstream>

namespace voxeltet
{
namespace rawvolume
{
namespace
{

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

/// The KEY=value lines of the header text (comments skipped).
Fields InrFields(const std::string& text)
{
  Fields fields;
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
  return fields;
}

/// XDIM, YDIM, ZDIM, VDIM, TYPE with PIXSIZE, CPU (the byte order).
bool ReadInrLayout(Fields& fields, const std::string& where, RawVolumeHeader& h, std::string& error)
{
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
  return true;
}

/// VX, VY, VZ (spacing) and XO, YO, ZO (origin).
bool ReadInrGeometry(Fields& fields,
  const std::string& where,
  RawVolumeHeader& h,
  std::string& error)
{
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
  return true;
}
} // namespace

bool ReadInrHeader(const std::string& path, RawVolumeHeader& h, std::string& error)
{
  h.Format = "INRIMAGE";
  const std::string where = "'" + path + "' (INRIMAGE): ";
  std::string text;
  if (!InrHeaderText(path, text, error))
  {
    return false;
  }
  Fields fields = InrFields(text);
  if (!ReadInrLayout(fields, where, h, error) || !ReadInrGeometry(fields, where, h, error))
  {
    return false;
  }
  h.DataFile = path;
  h.DataOffset = static_cast<long long>(text.size());
  h.Encoding = EndsWith(LowerCase(path), ".gz") ? RawVolumeHeader::Compression::WholeFile
                                                : RawVolumeHeader::Compression::None;
  return CheckGeometry(path, h, error);
}
} // namespace rawvolume
} // namespace voxeltet
