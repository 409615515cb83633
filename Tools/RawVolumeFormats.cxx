// The field readers and checks the header parsers share (RawVolumeFormats.h).
#include "RawVolumeFormats.h"

#include <vtkType.h>
#include <vtksys/SystemTools.hxx>

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <sstream>

namespace voxeltet
{
namespace rawvolume
{
std::string FirstField(const Fields& fields, std::initializer_list<const char*> keys)
{
  for (const char* k : keys)
  {
    const auto it = fields.find(k);
    if (it != fields.end())
    {
      return it->second;
    }
  }
  return std::string();
}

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

std::string RelativeTo(const std::string& header, const std::string& name)
{
  if (vtksys::SystemTools::FileIsFullPath(name))
  {
    return name;
  }
  std::string dir = vtksys::SystemTools::GetFilenamePath(header);
  return dir.empty() ? name : dir + "/" + name;
}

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
} // namespace rawvolume
} // namespace voxeltet
