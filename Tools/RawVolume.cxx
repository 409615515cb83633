#include "RawVolume.h"

#include "FileNames.h"
#include "RawVolumeFormats.h"

#include <vtkDataArray.h>
#include <vtkImageData.h>
#include <vtkPointData.h>
#include <vtkType.h>
#include <vtk_zlib.h>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <new>
#include <vector>
namespace voxeltet
{
using namespace rawvolume;

namespace
{
/// zlib cannot expand data by more than about 1032:1.
constexpr long long MaximumInflation = 1100;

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

/// Before any voxel memory is allocated: the data file can hold the header's voxels (raw: at
/// least their bytes; compressed: at least their bytes over zlib's largest inflation).
bool CheckDataSize(const RawVolumeHeader& h, long long bytes, std::string& error)
{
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
  return true;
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
  if (!CheckDataSize(h, bytes, error))
  {
    return false;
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
