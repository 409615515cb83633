#include "VolumeIO.h"

#include "Common/ArrayNames.h"

#include <vtkCellData.h>
#include <vtkDICOMImageReader.h>
#include <vtkDataSetReader.h>
#include <vtkImageData.h>
#include <vtkImageReader2.h>
#include <vtkMetaImageReader.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNew.h>
#include <vtkNrrdReader.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <cctype>

namespace voxeltet
{
namespace
{
std::string LowerCase(std::string s)
{
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  return s;
}

bool EndsWith(const std::string& s, const std::string& suffix)
{
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

/// Runs an image reader that has already been given its file or folder.
bool RunImageReader(vtkImageReader2* reader,
  const std::string& path,
  InputData& input,
  std::string& error)
{
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  if (reader->GetErrorCode() != 0 || !image || image->GetNumberOfPoints() == 0)
  {
    error = "the " + input.Format + " reader could not read '" + path + "'";
    return false;
  }
  input.Image = image;
  return true;
}

bool ReadImageFile(const std::string& path,
  const std::string& name,
  InputData& input,
  std::string& error)
{
  vtkSmartPointer<vtkImageReader2> reader;
  if (EndsWith(name, ".mha") || EndsWith(name, ".mhd"))
  {
    reader = vtkSmartPointer<vtkMetaImageReader>::New();
    input.Format = "MetaImage";
  }
  else if (EndsWith(name, ".nrrd") || EndsWith(name, ".nhdr"))
  {
    reader = vtkSmartPointer<vtkNrrdReader>::New();
    input.Format = "NRRD";
  }
  else if (EndsWith(name, ".nii") || EndsWith(name, ".nii.gz"))
  {
    reader = vtkSmartPointer<vtkNIFTIImageReader>::New();
    input.Format = "NIfTI";
  }
  else if (EndsWith(name, ".dcm"))
  {
    reader = vtkSmartPointer<vtkDICOMImageReader>::New();
    input.Format = "DICOM";
  }
  else
  {
    error =
      "unknown input format '" + path +
      "' (expected .vti, .mha, .mhd, .nrrd, .nhdr, .nii, .nii.gz, .dcm, .vtk, .vtu or a DICOM "
      "folder)";
    return false;
  }
  if (!reader->CanReadFile(path.c_str()))
  {
    error = "'" + path + "' is not a readable " + input.Format + " file";
    return false;
  }
  reader->SetFileName(path.c_str());
  return RunImageReader(reader, path, input, error);
}

bool ReadDICOMFolder(const std::string& path, InputData& input, std::string& error)
{
  input.Format = "DICOM series";
  vtkNew<vtkDICOMImageReader> reader;
  reader->SetDirectoryName(path.c_str());
  return RunImageReader(reader, path, input, error);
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
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkDataSet* data = vtkDataSet::SafeDownCast(reader->GetOutputDataObject(0));
  if (reader->GetErrorCode() != 0 || !data || data->GetNumberOfPoints() == 0)
  {
    error = "the " + input.Format + " reader could not read '" + path + "'";
    return false;
  }
  input.Image = vtkImageData::SafeDownCast(data);
  input.Mesh = vtkUnstructuredGrid::SafeDownCast(data);
  return true;
}

bool ReadLegacyFile(const std::string& path, InputData& input, std::string& error)
{
  input.Format = "VTK legacy";
  vtkNew<vtkDataSetReader> reader;
  reader->SetFileName(path.c_str());
  reader->Update();
  vtkDataObject* data = reader->GetOutputDataObject(0);
  input.Image = vtkImageData::SafeDownCast(data);
  input.Mesh = vtkUnstructuredGrid::SafeDownCast(data);
  if ((!input.Image && !input.Mesh) || vtkDataSet::SafeDownCast(data)->GetNumberOfPoints() == 0)
  {
    error = "'" + path + "' is not a legacy VTK image (structured points) or unstructured grid";
    return false;
  }
  return true;
}
} // namespace

bool ReadInput(const std::string& path, InputData& input, std::string& error)
{
  input = InputData();
  if (vtksys::SystemTools::FileIsDirectory(path))
  {
    return ReadDICOMFolder(path, input, error);
  }
  if (!vtksys::SystemTools::FileExists(path, true))
  {
    error = "no such file: '" + path + "'";
    return false;
  }
  const std::string name = LowerCase(path);
  if (EndsWith(name, ".vti") || EndsWith(name, ".vtu"))
  {
    return ReadXMLFile(path, EndsWith(name, ".vti"), input, error);
  }
  if (EndsWith(name, ".vtk"))
  {
    return ReadLegacyFile(path, input, error);
  }
  return ReadImageFile(path, name, input, error);
}

} // namespace voxeltet
