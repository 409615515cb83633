#include "VolumeIO.h"

#include "GmshWriter.h"
#include "MeditWriter.h"
#include "MeshSurfaces.h"

#include "Common/ArrayNames.h"

#include <vtkCellData.h>
#include <vtkDICOMImageReader.h>
#include <vtkDataSetReader.h>
#include <vtkImageData.h>
#include <vtkImageReader2.h>
#include <vtkIntArray.h>
#include <vtkMetaImageReader.h>
#include <vtkNIFTIImageReader.h>
#include <vtkNew.h>
#include <vtkNrrdReader.h>
#include <vtkPointData.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtksys/SystemTools.hxx>

#ifdef VOXELTET_HAS_EXODUS
#include <vtkExodusIIWriter.h>
#endif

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

OutputFormat OutputFormatOf(const std::string& path)
{
  const std::string name = LowerCase(path);
  if (EndsWith(name, ".vti"))
  {
    return OutputFormat::ImageXML;
  }
  if (EndsWith(name, ".vtu"))
  {
    return OutputFormat::MeshXML;
  }
  if (EndsWith(name, ".msh"))
  {
    return OutputFormat::Gmsh;
  }
  if (EndsWith(name, ".mesh"))
  {
    return OutputFormat::Medit;
  }
#ifdef VOXELTET_HAS_EXODUS
  if (EndsWith(name, ".exo") || EndsWith(name, ".e") || EndsWith(name, ".ex2"))
  {
    return OutputFormat::Exodus;
  }
#endif
  return OutputFormat::Unknown;
}

bool IsMeshFormat(OutputFormat format)
{
  return format != OutputFormat::Unknown && format != OutputFormat::ImageXML;
}

std::string OutputFormatList()
{
#ifdef VOXELTET_HAS_EXODUS
  return ".vtu, .msh (Gmsh 2.2), .mesh (Medit), .exo/.e/.ex2 (Exodus II); .vti for an image stage";
#else
  return ".vtu, .msh (Gmsh 2.2), .mesh (Medit); .vti for an image stage";
#endif
}

bool WriteImage(const std::string& path, vtkImageData* image, std::string& error)
{
  vtkNew<vtkXMLImageDataWriter> writer;
  writer->SetInputData(image);
  writer->SetFileName(path.c_str());
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
  {
    error = "cannot write '" + path + "'";
    return false;
  }
  return true;
}

namespace
{
bool WriteXMLMesh(const std::string& path, vtkUnstructuredGrid* grid, std::string& error)
{
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(path.c_str());
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
  {
    error = "cannot write '" + path + "'";
    return false;
  }
  return true;
}

#ifdef VOXELTET_HAS_EXODUS
/// One element block per material: the writer takes the block of each cell from an int array.
bool WriteExodusMesh(const std::string& path,
  vtkUnstructuredGrid* grid,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  vtkNew<vtkUnstructuredGrid> copy;
  copy->ShallowCopy(grid);
  const std::vector<int> tags = VolumeTags(mesh, labelValues);
  vtkNew<vtkIntArray> blocks;
  blocks->SetName("ElementBlockIds");
  blocks->SetNumberOfValues(static_cast<vtkIdType>(mesh.Tets.size()));
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    blocks->SetValue(static_cast<vtkIdType>(t), tags[mesh.Material.empty() ? 0 : mesh.Material[t]]);
  }
  copy->GetCellData()->AddArray(blocks);
  vtkNew<vtkExodusIIWriter> writer;
  writer->SetInputData(copy);
  writer->SetFileName(path.c_str());
  writer->SetBlockIdArrayName("ElementBlockIds");
  writer->WriteAllTimeStepsOff();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
  {
    error = "cannot write '" + path + "'";
    return false;
  }
  return true;
}
#endif
} // namespace

bool WriteMesh(const std::string& path,
  vtkUnstructuredGrid* grid,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  switch (OutputFormatOf(path))
  {
    case OutputFormat::MeshXML:
      return WriteXMLMesh(path, grid, error);
    case OutputFormat::Gmsh:
      return WriteGmshMesh(path, mesh, labelValues, error);
    case OutputFormat::Medit:
      return WriteMeditMesh(path, mesh, labelValues, error);
#ifdef VOXELTET_HAS_EXODUS
    case OutputFormat::Exodus:
      return WriteExodusMesh(path, grid, mesh, labelValues, error);
#endif
    default:
      error = "'" + path + "' is not a mesh format (" + OutputFormatList() + ")";
      return false;
  }
}
} // namespace voxeltet
