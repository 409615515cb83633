#include "VolumeIO.h"

#include "FileNames.h"

#include "DICOMSeries.h"
#include "RawVolume.h"

#include "Common/ArrayNames.h"

#include <vtkCellData.h>
#include <vtkCommand.h>
#include <vtkDataSetReader.h>
#include <vtkImageData.h>
#include <vtkMatrix3x3.h>
#include <vtkNIfTILabelReader.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <array>
#include <cctype>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace voxeltet
{
namespace
{
/// Keeps the first error a reader reports (observed errors are not printed by VTK), without
/// VTK's "ERROR: In file, line N / vtkClass (0x...):" prefix.
class ReaderErrors : public vtkCommand
{
public:
  static ReaderErrors* New() { return new ReaderErrors; }
  void Execute(vtkObject*, unsigned long, void* callData) override
  {
    if (!this->Message.empty())
    {
      return;
    }
    std::string text = callData ? static_cast<const char*>(callData) : "error";
    const auto colon = text.find("): ");
    text = colon == std::string::npos ? text : text.substr(colon + 3);
    while (!text.empty() && (text.back() == '\n' || text.back() == ' '))
    {
      text.pop_back();
    }
    this->Message = text.empty() ? "error" : text;
  }
  std::string Message;
};

std::string Describe(const double v[3])
{
  std::ostringstream s;
  s << v[0] << " " << v[1] << " " << v[2];
  return s.str();
}

/// What the meshing filters need of an image, whatever its reader: voxels on every axis
/// (a 3D image), finite positive spacing, finite origin, an orthonormal direction, and scalar
/// arrays of one value per point (or cell). VTK's readers let all of these through.
bool ValidateImage(vtkImageData* image, const std::string& path, std::string& error)
{
  const std::string where = "'" + path + "': ";
  int dims[3];
  image->GetDimensions(dims);
  const bool cellData = image->GetPointData()->GetNumberOfArrays() == 0 &&
                        image->GetCellData()->GetNumberOfArrays() > 0;
  long long voxels[3];
  for (int a = 0; a < 3; ++a)
  {
    voxels[a] = cellData ? dims[a] - 1 : dims[a];
  }
  const std::string size = std::to_string(voxels[0]) + " x " + std::to_string(voxels[1]) + " x " +
                           std::to_string(voxels[2]);
  if (voxels[0] <= 0 || voxels[1] <= 0 || voxels[2] <= 0)
  {
    error = where + "the image has no voxels (" + size + ")";
    return false;
  }
  if (voxels[0] == 1 || voxels[1] == 1 || voxels[2] == 1)
  {
    error = where + "the image is 2D (" + size + " voxels): VoxelTet meshes 3D volumes";
    return false;
  }
  double spacing[3], origin[3];
  image->GetSpacing(spacing);
  image->GetOrigin(origin);
  for (int a = 0; a < 3; ++a)
  {
    if (!std::isfinite(spacing[a]) || spacing[a] <= 0)
    {
      error = where + "the voxel spacing " + Describe(spacing) +
              " is not finite and positive on every axis";
      return false;
    }
    if (!std::isfinite(origin[a]))
    {
      error = where + "the origin " + Describe(origin) + " is not finite";
      return false;
    }
  }
  std::array<double, 9> direction;
  std::copy(image->GetDirectionMatrix()->GetData(),
    image->GetDirectionMatrix()->GetData() + 9,
    direction.begin());
  std::string why;
  if (!CheckDirection(direction, why))
  {
    error = where + why;
    return false;
  }
  for (vtkDataSetAttributes* data : { static_cast<vtkDataSetAttributes*>(image->GetPointData()),
         static_cast<vtkDataSetAttributes*>(image->GetCellData()) })
  {
    const vtkIdType expected =
      data == image->GetPointData() ? image->GetNumberOfPoints() : image->GetNumberOfCells();
    for (int i = 0; i < data->GetNumberOfArrays(); ++i)
    {
      vtkAbstractArray* array = data->GetAbstractArray(i);
      if (array && array->GetNumberOfTuples() != expected)
      {
        error = where + "the array '" + std::string(array->GetName() ? array->GetName() : "") +
                "' has " + std::to_string(array->GetNumberOfTuples()) + " values for " +
                std::to_string(expected) + (data == image->GetPointData() ? " points" : " cells") +
                " (truncated or corrupt file)";
        return false;
      }
    }
  }
  return true;
}

bool ReadRawFile(const std::string& path, InputData& input, std::string& error)
{
  RawVolumeHeader header;
  if (!ReadRawVolumeHeader(path, header, error))
  {
    return false;
  }
  input.Format = header.Format;
  input.Frame = header.Frame;
  vtkSmartPointer<vtkImageData> image;
  if (!ReadRawVolume(header, image, error))
  {
    return false;
  }
  input.Image = image;
  return true;
}

bool ReadNIfTIFile(const std::string& path, InputData& input, std::string& error)
{
  input.Format = "NIfTI";
  vtkNew<vtkNIfTILabelReader> reader;
  vtkNew<ReaderErrors> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(path.c_str());
  reader->Update();
  if (!errors->Message.empty() || reader->GetOutput()->GetNumberOfPoints() == 0)
  {
    error =
      errors->Message.empty() ? "the NIfTI reader could not read '" + path + "'" : errors->Message;
    return false;
  }
  input.Image = reader->GetOutput();
  input.Format = std::string("NIfTI, placed by its ") + reader->GetLastTransform();
  input.Frame = "RAS";
  return true;
}

bool ReadDICOM(const std::string& path, InputData& input, std::string& error)
{
  input.Frame = "LPS";
  vtkSmartPointer<vtkImageData> image;
  if (!ReadDICOMSeries(path, image, error))
  {
    return false;
  }
  input.Image = image;
  return true;
}

bool ReadXMLFile(const std::string& path, bool image, InputData& input, std::string& error)
{
  input.Format = image ? "VTK XML image" : "VTK XML unstructured grid";
  vtkSmartPointer<vtkXMLReader> reader;
  if (image)
  {
    reader = vtkSmartPointer<vtkXMLImageDataReader>::New();
  }
  else
  {
    reader = vtkSmartPointer<vtkXMLUnstructuredGridReader>::New();
  }
  if (!reader->CanReadFile(path.c_str()))
  {
    error = "'" + path + "' is not a readable " + input.Format + " file";
    return false;
  }
  vtkNew<ReaderErrors> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkDataSet* data = vtkDataSet::SafeDownCast(reader->GetOutputDataObject(0));
  if (!errors->Message.empty() || reader->GetErrorCode() != 0 || !data ||
      data->GetNumberOfPoints() == 0)
  {
    error = "the " + input.Format + " reader could not read '" + path + "'" +
            (errors->Message.empty() ? "" : ": " + errors->Message);
    return false;
  }
  input.Image = vtkImageData::SafeDownCast(data);
  input.Mesh = vtkUnstructuredGrid::SafeDownCast(data);
  return true;
}

/// Bytes per value of a legacy VTK data type name; 0 for a type not checked here.
int LegacyTypeSize(const std::string& type)
{
  static const std::map<std::string, int> sizes = { { "unsigned_char", 1 },
    { "char", 1 },
    { "unsigned_short", 2 },
    { "short", 2 },
    { "unsigned_int", 4 },
    { "int", 4 },
    { "float", 4 },
    { "double", 8 },
    { "vtktypeint64", 8 },
    { "vtktypeuint64", 8 } };
  const auto size = sizes.find(type);
  return size == sizes.end() ? 0 : size->second;
}

/// vtkDataSetReader reads a truncated BINARY legacy file without an error (the missing values
/// are zeros). Checks that the file holds the first attribute array (SCALARS with its
/// LOOKUP_TABLE line, or COLOR_SCALARS) in full: tuples x components x type size bytes.
bool CheckLegacyBinarySize(const std::string& path, std::string& error)
{
  std::ifstream in(path, std::ios::binary);
  std::string line;
  long long position = 0;
  auto next = [&]()
  {
    if (!std::getline(in, line))
    {
      return false;
    }
    position += static_cast<long long>(line.size()) + 1;
    if (!line.empty() && line.back() == '\r')
    {
      line.pop_back();
    }
    return true;
  };
  for (int i = 0; i < 3; ++i)
  {
    if (!next())
    {
      return true; // the reader reports it
    }
  }
  if (line.compare(0, 6, "BINARY") != 0)
  {
    return true; // ASCII: the reader fails on missing values
  }
  long long tuples = -1;
  for (int guard = 0; guard < 64 && next(); ++guard)
  {
    std::istringstream words(line);
    std::string key;
    words >> key;
    if (key == "POINT_DATA" || key == "CELL_DATA")
    {
      words >> tuples;
    }
    else if ((key == "SCALARS" || key == "COLOR_SCALARS") && tuples >= 0)
    {
      std::string name, type = "unsigned_char";
      long long components = 1;
      words >> name;
      if (key == "SCALARS")
      {
        words >> type;
        if (!(words >> components))
        {
          components = 1;
        }
        if (!next()) // LOOKUP_TABLE name
        {
          break;
        }
      }
      else
      {
        words >> components;
      }
      const int size = LegacyTypeSize(type);
      if (size == 0)
      {
        return true;
      }
      const long long needed = position + tuples * components * size;
      const long long length = static_cast<long long>(vtksys::SystemTools::FileLength(path));
      if (length < needed)
      {
        error = "'" + path + "' is truncated: " + std::to_string(length) + " bytes where its " +
                key + " '" + name + "' ends at byte " + std::to_string(needed);
        return false;
      }
      return true;
    }
  }
  return true;
}

bool ReadLegacyFile(const std::string& path, InputData& input, std::string& error)
{
  if (!CheckLegacyBinarySize(path, error))
  {
    return false;
  }
  input.Format = "VTK legacy";
  vtkNew<vtkDataSetReader> reader;
  vtkNew<ReaderErrors> errors;
  reader->AddObserver(vtkCommand::ErrorEvent, errors);
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkDataObject* data = reader->GetOutputDataObject(0);
  input.Image = vtkImageData::SafeDownCast(data);
  input.Mesh = vtkUnstructuredGrid::SafeDownCast(data);
  if (!errors->Message.empty())
  {
    error = "the VTK legacy reader could not read '" + path + "': " + errors->Message;
    return false;
  }
  if ((!input.Image && !input.Mesh) || vtkDataSet::SafeDownCast(data)->GetNumberOfPoints() == 0)
  {
    error = "'" + path + "' is not a legacy VTK image (structured points) or unstructured grid";
    return false;
  }
  return true;
}

bool ReadVolumeFile(const std::string& path, InputData& input, std::string& error)
{
  const std::string name = LowerCase(path);
  if (EndsWith(name, ".vti") || EndsWith(name, ".vtu"))
  {
    return ReadXMLFile(path, EndsWith(name, ".vti"), input, error);
  }
  if (EndsWith(name, ".vtk"))
  {
    return ReadLegacyFile(path, input, error);
  }
  if (IsRawVolumeFile(name))
  {
    return ReadRawFile(path, input, error);
  }
  if (EndsWith(name, ".nii") || EndsWith(name, ".nii.gz"))
  {
    return ReadNIfTIFile(path, input, error);
  }
  if (EndsWith(name, ".dcm"))
  {
    input.Format = "DICOM";
    return ReadDICOM(path, input, error);
  }
  error = "unknown input format '" + path +
          "' (expected .vti, .mha, .mhd, .nrrd, .nhdr, .nii, .nii.gz, .inr, .inr.gz, .dcm, "
          ".vtk, .vtu or a DICOM folder)";
  return false;
}
} // namespace

bool ReadInput(const std::string& path, InputData& input, std::string& error)
{
  input = InputData();
  bool ok = false;
  if (vtksys::SystemTools::FileIsDirectory(path))
  {
    input.Format = "DICOM series";
    ok = ReadDICOM(path, input, error);
  }
  else if (!vtksys::SystemTools::FileExists(path, true))
  {
    error = "no such file: '" + path + "'";
    return false;
  }
  else if (vtksys::SystemTools::FileLength(path) == 0)
  {
    error = "'" + path + "' is empty";
    return false;
  }
  else
  {
    ok = ReadVolumeFile(path, input, error);
  }
  if (ok && input.Image && !ValidateImage(input.Image, path, error))
  {
    input = InputData();
    return false;
  }
  return ok;
}

} // namespace voxeltet
