#include "DICOMSeries.h"

#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkType.h>
#include <vtksys/Directory.hxx>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <new>
#include <set>
#include <sstream>
#include <vector>

namespace voxeltet
{
namespace
{
struct Slice
{
  std::string File;
  std::string SeriesUID;
  int Rows = 0, Columns = 0, BitsAllocated = 0, PixelRepresentation = 0, Samples = 1;
  long long Frames = 1;
  long long InstanceNumber = 0;
  bool HasPosition = false, HasOrientation = false;
  std::array<double, 3> Position{ 0, 0, 0 };
  std::array<double, 6> Orientation{ 1, 0, 0, 0, 1, 0 };
  std::array<double, 2> PixelSpacing{ 1, 1 }; // between rows, between columns
  double SliceThickness = 0, SpacingBetweenSlices = 0;
  double Slope = 1, Intercept = 0;
  long long PixelOffset = -1, PixelLength = 0;
  double Location = 0; // along the slice normal
};

using Bytes = std::vector<unsigned char>;

unsigned U16(const Bytes& b, std::size_t p)
{
  return static_cast<unsigned>(b[p]) | (static_cast<unsigned>(b[p + 1]) << 8);
}

std::uint32_t U32(const Bytes& b, std::size_t p)
{
  return static_cast<std::uint32_t>(U16(b, p)) | (static_cast<std::uint32_t>(U16(b, p + 2)) << 16);
}

constexpr std::uint32_t Undefined = 0xFFFFFFFFu;

struct Element
{
  unsigned Group = 0, Number = 0;
  std::string VR;
  std::uint32_t Length = 0;
  std::size_t Value = 0; // offset of the value
};

/// One element header at p; false when the file ends inside it.
bool ReadElement(const Bytes& b, std::size_t p, bool explicitVR, Element& e)
{
  if (p + 8 > b.size())
  {
    return false;
  }
  e.Group = U16(b, p);
  e.Number = U16(b, p + 2);
  e.VR.clear();
  if (e.Group == 0xFFFE || !explicitVR) // items and delimiters have no VR
  {
    e.Length = U32(b, p + 4);
    e.Value = p + 8;
    return true;
  }
  e.VR = std::string(reinterpret_cast<const char*>(&b[p + 4]), 2);
  static const std::set<std::string> longForm = {
    "OB", "OW", "OF", "SQ", "UT", "UN", "OD", "OL", "OV", "UC", "UR", "SV", "UV"
  };
  if (longForm.count(e.VR))
  {
    if (p + 12 > b.size())
    {
      return false;
    }
    e.Length = U32(b, p + 8);
    e.Value = p + 12;
  }
  else
  {
    e.Length = U16(b, p + 6);
    e.Value = p + 8;
  }
  return true;
}

/// Skips the items of a sequence of undefined length whose first item starts at p; returns
/// the offset after its delimiter, or 0 when the file ends first.
std::size_t SkipSequence(const Bytes& b, std::size_t p, bool explicitVR, int depth = 0)
{
  if (depth > 16)
  {
    return 0;
  }
  Element e;
  while (ReadElement(b, p, explicitVR, e))
  {
    if (e.Group == 0xFFFE && e.Number == 0xE0DD) // sequence delimiter
    {
      return e.Value;
    }
    if (e.Group != 0xFFFE || e.Number != 0xE000) // not an item
    {
      return 0;
    }
    if (e.Length != Undefined)
    {
      p = e.Value + e.Length;
      continue;
    }
    // An item of undefined length: elements up to the item delimiter.
    p = e.Value;
    while (true)
    {
      Element inner;
      if (!ReadElement(b, p, explicitVR, inner))
      {
        return 0;
      }
      if (inner.Group == 0xFFFE && inner.Number == 0xE00D)
      {
        p = inner.Value;
        break;
      }
      if (inner.Length == Undefined)
      {
        p = SkipSequence(b, inner.Value, explicitVR && inner.VR != "UN", depth + 1);
        if (p == 0)
        {
          return 0;
        }
      }
      else
      {
        p = inner.Value + inner.Length;
      }
    }
  }
  return 0;
}

std::string Text(const Bytes& b, const Element& e)
{
  std::string s(reinterpret_cast<const char*>(&b[e.Value]), e.Length);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\0'))
  {
    s.pop_back();
  }
  const auto first = s.find_first_not_of(' ');
  return first == std::string::npos ? std::string() : s.substr(first);
}

/// "a\b\c" -> n numbers; false when there are not n finite ones.
bool Numbers(const std::string& text, std::size_t n, double* out)
{
  std::string t = text;
  std::replace(t.begin(), t.end(), '\\', ' ');
  std::istringstream in(t);
  for (std::size_t i = 0; i < n; ++i)
  {
    if (!(in >> out[i]) || !std::isfinite(out[i]))
    {
      return false;
    }
  }
  return true;
}

/// The transfer syntax of the file meta information (group 2, always explicit VR little
/// endian) from p = 132; p is left on the first element after it. False on a truncated header.
bool ReadTransferSyntax(const Bytes& b, std::size_t& p, std::string& syntax)
{
  Element e;
  while (ReadElement(b, p, true, e) && e.Group == 0x0002)
  {
    if (e.Value + e.Length > b.size())
    {
      return false;
    }
    if (e.Number == 0x0010)
    {
      syntax = Text(b, e);
    }
    p = e.Value + e.Length;
  }
  return true;
}

/// Stores the value of one element the slice needs (the others are ignored). False with error
/// set on an invalid PixelSpacing.
bool StoreElement(const Bytes& b, const Element& e, Slice& s, std::string& error)
{
  const unsigned tag = (e.Group << 16) | e.Number;
  const bool us = e.Length >= 2;
  switch (tag)
  {
    case 0x0020000Eu:
      s.SeriesUID = Text(b, e);
      break;
    case 0x00200013u:
      s.InstanceNumber = std::atoll(Text(b, e).c_str());
      break;
    case 0x00200032u:
      s.HasPosition = Numbers(Text(b, e), 3, s.Position.data());
      break;
    case 0x00200037u:
      s.HasOrientation = Numbers(Text(b, e), 6, s.Orientation.data());
      break;
    case 0x00280030u:
      if (!Numbers(Text(b, e), 2, s.PixelSpacing.data()))
      {
        error = "'" + s.File + "': PixelSpacing '" + Text(b, e) + "' is not two numbers";
        return false;
      }
      break;
    case 0x00180050u:
      Numbers(Text(b, e), 1, &s.SliceThickness);
      break;
    case 0x00180088u:
      Numbers(Text(b, e), 1, &s.SpacingBetweenSlices);
      break;
    case 0x00281052u:
      Numbers(Text(b, e), 1, &s.Intercept);
      break;
    case 0x00281053u:
      Numbers(Text(b, e), 1, &s.Slope);
      break;
    case 0x00280008u:
      s.Frames = std::atoll(Text(b, e).c_str());
      break;
    case 0x00280002u:
      s.Samples = us ? static_cast<int>(U16(b, e.Value)) : 0;
      break;
    case 0x00280010u:
      s.Rows = us ? static_cast<int>(U16(b, e.Value)) : 0;
      break;
    case 0x00280011u:
      s.Columns = us ? static_cast<int>(U16(b, e.Value)) : 0;
      break;
    case 0x00280100u:
      s.BitsAllocated = us ? static_cast<int>(U16(b, e.Value)) : 0;
      break;
    case 0x00280103u:
      s.PixelRepresentation = us ? static_cast<int>(U16(b, e.Value)) : 0;
      break;
    default:
      break;
  }
  return true;
}

/// The elements of the data set up to the pixel data, stored in s. False with error set.
bool ReadDataSet(const Bytes& b, std::size_t p, bool explicitVR, Slice& s, std::string& error)
{
  const std::string& path = s.File;
  Element e;
  while (true)
  {
    if (!ReadElement(b, p, explicitVR, e))
    {
      error = "'" + path + "' is truncated: it ends before its pixel data";
      return false;
    }
    if (((e.Group << 16) | e.Number) == 0x7FE00010u)
    {
      if (e.Length == Undefined)
      {
        error = "'" + path + "': encapsulated (compressed) pixel data are not supported";
        return false;
      }
      s.PixelOffset = static_cast<long long>(e.Value);
      s.PixelLength = e.Length;
      if (e.Value + static_cast<std::size_t>(e.Length) > b.size())
      {
        error = "'" + path + "' is truncated: its pixel data have " +
                std::to_string(b.size() - std::min(b.size(), e.Value)) + " of " +
                std::to_string(e.Length) + " bytes";
        return false;
      }
      return true;
    }
    if (e.Length == Undefined)
    {
      p = SkipSequence(b, e.Value, explicitVR && e.VR != "UN");
      if (p == 0)
      {
        error = "'" + path + "' is truncated or corrupt inside a sequence";
        return false;
      }
      continue;
    }
    if (e.Value + e.Length > b.size())
    {
      error = "'" + path + "' is truncated: it ends before its pixel data";
      return false;
    }
    if (!StoreElement(b, e, s, error))
    {
      return false;
    }
    p = e.Value + e.Length;
  }
}

/// What the reader supports and the geometry needs: a single-frame, one-sample image of 8, 16
/// or 32 bits with its pixel data complete, positive spacing, a finite non-zero rescale.
bool CheckSlice(const Slice& s, std::string& error)
{
  const std::string where = "'" + s.File + "': ";
  if (s.Rows <= 0 || s.Columns <= 0)
  {
    error = where + "no valid Rows/Columns";
    return false;
  }
  if (s.Samples != 1 || s.Frames > 1)
  {
    error = where + "only single-frame images of one sample per pixel are read (" +
            std::to_string(s.Samples) + " samples, " + std::to_string(s.Frames) + " frames)";
    return false;
  }
  if (s.BitsAllocated != 8 && s.BitsAllocated != 16 && s.BitsAllocated != 32)
  {
    error = where + "BitsAllocated " + std::to_string(s.BitsAllocated) + " is not supported";
    return false;
  }
  const long long needed = static_cast<long long>(s.Rows) * s.Columns * (s.BitsAllocated / 8);
  if (s.PixelLength < needed)
  {
    error = where + "the pixel data have " + std::to_string(s.PixelLength) +
            " bytes where Rows x Columns x BitsAllocated needs " + std::to_string(needed);
    return false;
  }
  if (s.PixelSpacing[0] <= 0 || s.PixelSpacing[1] <= 0 || !std::isfinite(s.Slope) ||
      !std::isfinite(s.Intercept) || s.Slope == 0)
  {
    error = where + "PixelSpacing or RescaleSlope/Intercept is not valid";
    return false;
  }
  return true;
}

/// 1: a slice was parsed; 0: the file is not DICOM (no DICM signature); -1: error.
int ParseSlice(const std::string& path, Slice& s, std::string& error)
{
  s = Slice();
  s.File = path;
  std::ifstream in(path, std::ios::binary);
  Bytes b((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (b.size() < 132 || std::memcmp(&b[128], "DICM", 4) != 0)
  {
    return 0;
  }
  std::size_t p = 132;
  std::string syntax;
  if (!ReadTransferSyntax(b, p, syntax))
  {
    error = "'" + path + "' is truncated in its DICOM header";
    return -1;
  }
  if (syntax != "1.2.840.10008.1.2" && syntax != "1.2.840.10008.1.2.1")
  {
    error = "'" + path + "': DICOM transfer syntax '" + syntax +
            "' is not supported (uncompressed little endian only)";
    return -1;
  }
  const bool explicitVR = syntax == "1.2.840.10008.1.2.1";
  return ReadDataSet(b, p, explicitVR, s, error) && CheckSlice(s, error) ? 1 : -1;
}

int ScalarType(const Slice& s)
{
  const bool sign = s.PixelRepresentation == 1;
  switch (s.BitsAllocated)
  {
    case 8:
      return sign ? VTK_SIGNED_CHAR : VTK_UNSIGNED_CHAR;
    case 16:
      return sign ? VTK_SHORT : VTK_UNSIGNED_SHORT;
    default:
      return sign ? VTK_INT : VTK_UNSIGNED_INT;
  }
}

template<typename T>
double ValueAt(const unsigned char* data, std::size_t i)
{
  T v;
  std::memcpy(&v, data + i * sizeof(T), sizeof(T));
  return static_cast<double>(v);
}

double StoredValue(const Slice& s, const unsigned char* data, std::size_t i)
{
  switch (ScalarType(s))
  {
    case VTK_SIGNED_CHAR:
      return ValueAt<std::int8_t>(data, i);
    case VTK_UNSIGNED_CHAR:
      return ValueAt<std::uint8_t>(data, i);
    case VTK_SHORT:
      return ValueAt<std::int16_t>(data, i);
    case VTK_UNSIGNED_SHORT:
      return ValueAt<std::uint16_t>(data, i);
    case VTK_INT:
      return ValueAt<std::int32_t>(data, i);
    default:
      return ValueAt<std::uint32_t>(data, i);
  }
}
/// The files of a series folder (sorted, folders and DICOMDIR left out), or the one file.
bool ListSeriesFiles(const std::string& path, std::vector<std::string>& files, std::string& error)
{
  if (vtksys::SystemTools::FileIsDirectory(path))
  {
    vtksys::Directory dir;
    if (!dir.Load(path))
    {
      error = "cannot list the folder '" + path + "'";
      return false;
    }
    for (unsigned long i = 0; i < dir.GetNumberOfFiles(); ++i)
    {
      const std::string name = dir.GetFile(i);
      const std::string file = path + "/" + name;
      if (!vtksys::SystemTools::FileIsDirectory(file) && name != "DICOMDIR")
      {
        files.push_back(file);
      }
    }
    std::sort(files.begin(), files.end());
  }
  else
  {
    files.push_back(path);
  }
  return true;
}

/// The DICOM slices of the files (non-DICOM files skipped): one series whose slices agree in
/// size, type, rescale, pixel spacing and orientation. placed: every slice has a position and
/// an orientation.
bool ParseSeries(const std::string& path,
  const std::vector<std::string>& files,
  std::vector<Slice>& slices,
  bool& placed,
  std::string& error)
{
  for (const std::string& file : files)
  {
    Slice s;
    const int status = ParseSlice(file, s, error);
    if (status < 0)
    {
      return false;
    }
    if (status > 0)
    {
      slices.push_back(s);
    }
  }
  if (slices.empty())
  {
    error = "'" + path + "' holds no DICOM file (no DICM signature)";
    return false;
  }
  std::set<std::string> series;
  for (const Slice& s : slices)
  {
    series.insert(s.SeriesUID);
  }
  if (series.size() > 1)
  {
    error = "'" + path + "' holds " + std::to_string(series.size()) +
            " DICOM series: give a folder with one";
    return false;
  }
  const Slice& first = slices.front();
  placed = true;
  for (const Slice& s : slices)
  {
    placed = placed && s.HasPosition && s.HasOrientation;
    bool same = s.Rows == first.Rows && s.Columns == first.Columns &&
                s.BitsAllocated == first.BitsAllocated &&
                s.PixelRepresentation == first.PixelRepresentation && s.Slope == first.Slope &&
                s.Intercept == first.Intercept &&
                std::abs(s.PixelSpacing[0] - first.PixelSpacing[0]) < 1e-4 &&
                std::abs(s.PixelSpacing[1] - first.PixelSpacing[1]) < 1e-4;
    for (int i = 0; i < 6; ++i)
    {
      same = same && std::abs(s.Orientation[i] - first.Orientation[i]) < 1e-4;
    }
    if (!same)
    {
      error = "'" + s.File +
              "' does not match the other slices of the series (size, type, "
              "rescale, pixel spacing or orientation)";
      return false;
    }
  }
  return true;
}

/// Sorts the slices along the normal of their orientation (placed) or by instance number, and
/// sets step to the median distance between them; false when they are not evenly spaced.
bool OrderSlices(const std::string& path,
  bool placed,
  const std::array<double, 3>& normal,
  std::vector<Slice>& slices,
  double& step,
  std::string& error)
{
  if (placed)
  {
    for (Slice& s : slices)
    {
      s.Location =
        s.Position[0] * normal[0] + s.Position[1] * normal[1] + s.Position[2] * normal[2];
    }
    std::stable_sort(slices.begin(),
      slices.end(),
      [](const Slice& a, const Slice& b) { return a.Location < b.Location; });
    if (slices.size() > 1)
    {
      std::vector<double> steps;
      for (std::size_t k = 1; k < slices.size(); ++k)
      {
        steps.push_back(slices[k].Location - slices[k - 1].Location);
      }
      std::vector<double> sorted = steps;
      std::sort(sorted.begin(), sorted.end());
      step = sorted[sorted.size() / 2];
      for (std::size_t k = 0; k < steps.size(); ++k)
      {
        if (steps[k] < 1e-3 * step || std::abs(steps[k] - step) > 0.05 * step + 1e-4)
        {
          std::ostringstream s;
          s << "the slices of '" << path << "' are not evenly spaced: " << steps[k] << " between '"
            << vtksys::SystemTools::GetFilenameName(slices[k].File) << "' and '"
            << vtksys::SystemTools::GetFilenameName(slices[k + 1].File) << "' where the step is "
            << step << (steps[k] > step ? " (a missing slice?)" : " (a duplicate slice?)");
          error = s.str();
          return false;
        }
      }
    }
  }
  else
  {
    std::stable_sort(slices.begin(),
      slices.end(),
      [](const Slice& a, const Slice& b) { return a.InstanceNumber < b.InstanceNumber; });
  }
  return true;
}

/// The voxels of the ordered slices, rescaled to float when a slice says so (slope, intercept).
bool ReadPixels(const std::string& path,
  const std::vector<Slice>& slices,
  vtkSmartPointer<vtkDataArray>& array,
  std::string& error)
{
  const Slice& first = slices.front();
  const bool rescale = first.Slope != 1.0 || first.Intercept != 0.0;
  const int type = rescale ? VTK_FLOAT : ScalarType(first);
  const std::size_t perSlice = static_cast<std::size_t>(first.Rows) * first.Columns;
  try
  {
    array.TakeReference(vtkDataArray::CreateDataArray(type));
    array->SetName("ImageScalars");
    const vtkIdType n = static_cast<vtkIdType>(perSlice * slices.size());
    if (!array->SetNumberOfValues(n) || array->GetNumberOfTuples() != n)
    {
      throw std::bad_alloc();
    }
  }
  catch (const std::bad_alloc&)
  {
    error = "not enough memory for the DICOM series '" + path + "'";
    return false;
  }
  const std::size_t bytes = perSlice * static_cast<std::size_t>(first.BitsAllocated / 8);
  for (std::size_t k = 0; k < slices.size(); ++k)
  {
    std::ifstream in(slices[k].File, std::ios::binary);
    std::vector<unsigned char> data(bytes);
    in.seekg(slices[k].PixelOffset);
    in.read(reinterpret_cast<char*>(data.data()), static_cast<std::streamsize>(bytes));
    if (!in)
    {
      error = "cannot read the pixel data of '" + slices[k].File + "'";
      return false;
    }
    if (rescale)
    {
      auto* out = static_cast<float*>(array->GetVoidPointer(0)) + k * perSlice;
      for (std::size_t i = 0; i < perSlice; ++i)
      {
        out[i] =
          static_cast<float>(StoredValue(first, data.data(), i) * first.Slope + first.Intercept);
      }
    }
    else
    {
      std::memcpy(static_cast<char*>(array->GetVoidPointer(0)) + k * bytes, data.data(), bytes);
    }
  }
  return true;
}
} // namespace

bool ReadDICOMSeries(const std::string& path,
  vtkSmartPointer<vtkImageData>& image,
  std::string& error)
{
  std::vector<std::string> files;
  std::vector<Slice> slices;
  bool placed = false;
  if (!ListSeriesFiles(path, files, error) || !ParseSeries(path, files, slices, placed, error))
  {
    return false;
  }
  const Slice& first = slices.front();
  const double* r = first.Orientation.data(); // row direction, then column direction
  const std::array<double, 3> normal = {
    r[1] * r[5] - r[2] * r[4], r[2] * r[3] - r[0] * r[5], r[0] * r[4] - r[1] * r[3]
  };
  double step = first.SpacingBetweenSlices > 0 ? first.SpacingBetweenSlices
                : first.SliceThickness > 0     ? first.SliceThickness
                                               : 1.0;
  vtkSmartPointer<vtkDataArray> array;
  if (!OrderSlices(path, placed, normal, slices, step, error) ||
      !ReadPixels(path, slices, array, error))
  {
    return false;
  }
  image = vtkSmartPointer<vtkImageData>::New();
  image->SetDimensions(first.Columns, first.Rows, static_cast<int>(slices.size()));
  // Column index i moves along the row direction by the column spacing (PixelSpacing[1]).
  image->SetSpacing(first.PixelSpacing[1], first.PixelSpacing[0], step);
  if (placed)
  {
    image->SetOrigin(slices.front().Position.data());
    const double direction[9] = {
      r[0], r[3], normal[0], r[1], r[4], normal[1], r[2], r[5], normal[2]
    };
    image->SetDirectionMatrix(direction);
  }
  image->GetPointData()->SetScalars(array);
  return true;
}
} // namespace voxeltet
