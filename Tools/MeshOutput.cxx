#include "MeshOutput.h"

#include "FileNames.h"

#include "CommandLine.h"
#include "GmshWriter.h"
#include "MeditWriter.h"
#include "MeshSurfaces.h"
#include "WriterModule.h"
#ifdef VOXELTET_HAS_XDMF
#include "XdmfWriter.h"
#endif

#include <vtkCellArray.h>
#include <vtkCellData.h>
#include <vtkDataArray.h>
#include <vtkFieldData.h>
#include <vtkImageData.h>
#include <vtkIntArray.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPoints.h>
#include <vtkPolyData.h>
#include <vtkStringArray.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataWriter.h>
#include <vtkXMLPolyDataWriter.h>
#include <vtkXMLUnstructuredGridWriter.h>
#include <vtkXMLWriter.h>
#include <vtksys/SystemTools.hxx>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <limits>
#include <sstream>
#include <unistd.h>

namespace voxeltet
{
namespace
{
/// Writes data with a VTK XML writer, zlib-compressed; false with a message on failure.
bool WriteXML(vtkXMLWriter* writer,
  vtkDataObject* data,
  const std::string& path,
  std::string& error)
{
  writer->SetInputData(data);
  writer->SetFileName(path.c_str());
  writer->SetCompressorTypeToZLib();
  if (writer->Write() != 1 || writer->GetErrorCode() != 0)
  {
    error = "cannot write '" + path + "'";
    return false;
  }
  return true;
}

/// False with a message when path cannot be created or overwritten. Tried for real (root
/// passes every access() check): an existing file is opened for writing without truncation, a
/// new one is created and removed at once, so that a run stopped by another error leaves
/// nothing behind.
bool CheckWritable(const std::string& path, std::string& error)
{
  if (vtksys::SystemTools::FileIsDirectory(path))
  {
    error = "cannot write '" + path + "': it is a folder";
    return false;
  }
  const std::string folder = vtksys::SystemTools::GetFilenamePath(path);
  if (!folder.empty() && !vtksys::SystemTools::FileIsDirectory(folder))
  {
    error = "cannot write '" + path + "': the folder '" + folder + "' does not exist";
    return false;
  }
  const bool existed = vtksys::SystemTools::FileExists(path);
  const int fd = open(path.c_str(), existed ? O_WRONLY : (O_WRONLY | O_CREAT | O_EXCL), 0644);
  if (fd < 0)
  {
    error = "cannot write '" + path + "': " + std::strerror(errno);
    return false;
  }
  close(fd);
  if (!existed)
  {
    unlink(path.c_str());
  }
  return true;
}

/// The mesh with every point multiplied by scale.
TetMesh Scaled(const TetMesh& mesh, double scale)
{
  TetMesh copy = mesh;
  for (Vec3& p : copy.Points)
  {
    for (double& c : p)
    {
      c *= scale;
    }
  }
  return copy;
}

/// A shallow copy of grid, with scaled points, whose string field arrays are replaced by
/// unsigned char arrays of the same name holding the strings joined by '\n' (UTF-8): meshio
/// rejects the VTK XML type String ("Illegal data type"); both read UInt8.
vtkSmartPointer<vtkUnstructuredGrid> PortableGrid(vtkUnstructuredGrid* grid, double scale)
{
  auto copy = vtkSmartPointer<vtkUnstructuredGrid>::New();
  copy->ShallowCopy(grid);
  if (scale != 1.0 && grid->GetPoints())
  {
    vtkNew<vtkPoints> points;
    points->SetDataTypeToDouble();
    points->SetNumberOfPoints(grid->GetNumberOfPoints());
    for (vtkIdType i = 0; i < grid->GetNumberOfPoints(); ++i)
    {
      double p[3];
      grid->GetPoint(i, p);
      points->SetPoint(i, scale * p[0], scale * p[1], scale * p[2]);
    }
    copy->SetPoints(points);
  }
  vtkNew<vtkFieldData> fields;
  vtkFieldData* source = grid->GetFieldData();
  for (int a = 0; a < source->GetNumberOfArrays(); ++a)
  {
    vtkAbstractArray* array = source->GetAbstractArray(a);
    auto* strings = vtkStringArray::SafeDownCast(array);
    if (!strings)
    {
      fields->AddArray(array);
      continue;
    }
    std::string joined;
    for (vtkIdType i = 0; i < strings->GetNumberOfValues(); ++i)
    {
      joined += (i ? "\n" : "") + strings->GetValue(i);
    }
    vtkNew<vtkUnsignedCharArray> bytes;
    bytes->SetName(strings->GetName());
    bytes->SetNumberOfValues(static_cast<vtkIdType>(joined.size()));
    for (std::size_t i = 0; i < joined.size(); ++i)
    {
      bytes->SetValue(static_cast<vtkIdType>(i), static_cast<unsigned char>(joined[i]));
    }
    fields->AddArray(bytes);
  }
  copy->SetFieldData(fields);
  return copy;
}

bool WriteXMLMesh(const std::string& path,
  vtkUnstructuredGrid* grid,
  double scale,
  std::string& error)
{
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  return WriteXML(writer, PortableGrid(grid, scale), path, error);
}
} // namespace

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
#ifdef VOXELTET_HAS_XDMF
  if (EndsWith(name, ".xdmf"))
  {
    return OutputFormat::Xdmf;
  }
#endif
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
  std::string list = ".vtu, .msh (Gmsh 2.2), .mesh (Medit)";
#ifdef VOXELTET_HAS_XDMF
  list += ", .xdmf (XDMF + HDF5 .h5, DOLFINx)";
#endif
#ifdef VOXELTET_HAS_EXODUS
  list += ", .exo/.e/.ex2 (Exodus II)";
#endif
  return list + "; .vti for an image stage";
}

void AddOutputOptions(CommandLine& cli, OutputOptions& options)
{
  cli.Add({ "scale",
    0,
    "General",
    "multiply every written coordinate by this factor (units: 0.001 turns mm into m)",
    "FACTOR",
    [&options]
    {
      std::ostringstream text;
      text << options.Scale;
      return text.str();
    },
    [&options](const std::string& v, std::string& error)
    {
      double value = 0;
      if (!ParseDouble(v, 0.0, std::numeric_limits<double>::max(), value, error))
      {
        return false;
      }
      if (!(value > 0))
      {
        error = "the scale must be > 0";
        return false;
      }
      options.Scale = value;
      return true;
    } });
  cli.Add({ "surfaces",
    0,
    "General",
    "also write the tagged boundary and interface triangles to this .vtp file",
    "FILE",
    nullptr,
    [&options](const std::string& v, std::string&)
    {
      options.Surfaces = v;
      return true;
    } });
}

bool CheckOutputs(const std::vector<std::string>& outputs,
  const OutputOptions& options,
  bool makesMesh,
  std::string& error)
{
  for (const std::string& out : outputs)
  {
    const OutputFormat format = OutputFormatOf(out);
    if (format == OutputFormat::Unknown)
    {
      error = "unknown output format '" + out + "' (" + OutputFormatList() + ")";
      return false;
    }
    if (IsMeshFormat(format) != makesMesh)
    {
      error = std::string("this run makes ") +
              (makesMesh ? "a mesh: use .vtu, .msh, .mesh, .xdmf or .exo" : "an image: use .vti") +
              ", not '" + out + "'";
      return false;
    }
  }
  if (!options.Surfaces.empty())
  {
    if (!EndsWith(LowerCase(options.Surfaces), ".vtp"))
    {
      error =
        "--surfaces writes VTK polydata: the file must end in .vtp, not '" + options.Surfaces + "'";
      return false;
    }
    if (!makesMesh)
    {
      error = "--surfaces needs a mesh, but this run stops at an image stage";
      return false;
    }
  }
  if (options.Scale != 1.0 && !makesMesh)
  {
    error = "--scale applies to mesh outputs, but this run writes an image";
    return false;
  }
  std::vector<std::string> files = outputs;
  for (const std::string& out : outputs)
  {
    // The writers' module (WriterModule.h) is loaded now, not after the meshing: a missing or
    // broken module is an error before the run, like an unwritable file.
#ifdef VOXELTET_HAS_XDMF
    if (OutputFormatOf(out) == OutputFormat::Xdmf)
    {
      if (!LoadMeshWriter(XdmfWriterSymbol, error))
      {
        return false;
      }
      files.push_back(XdmfHeavyDataPath(out));
    }
#endif
#ifdef VOXELTET_HAS_EXODUS
    if (OutputFormatOf(out) == OutputFormat::Exodus && !LoadMeshWriter(ExodusWriterSymbol, error))
    {
      return false;
    }
#endif
  }
  if (!options.Surfaces.empty())
  {
    files.push_back(options.Surfaces);
  }
  for (const std::string& file : files)
  {
    if (!CheckWritable(file, error))
    {
      return false;
    }
  }
  return true;
}

bool CheckInputLabelsFitTags(vtkDataSet* input,
  const std::string& labelArray,
  long long backgroundLabel,
  bool useIsoValue,
  const std::vector<std::string>& outputs,
  const OutputOptions& options,
  std::string& error)
{
  bool tagged = !options.Surfaces.empty();
  for (const std::string& out : outputs)
  {
    const OutputFormat f = OutputFormatOf(out);
    tagged = tagged || (IsMeshFormat(f) && f != OutputFormat::MeshXML);
  }
  if (!tagged || useIsoValue || !input)
  {
    return true;
  }
  vtkDataArray* labels = nullptr;
  const bool isMesh = vtkUnstructuredGrid::SafeDownCast(input) != nullptr;
  if (isMesh)
  {
    labels = input->GetCellData()->GetArray("MaterialId");
  }
  else if (!labelArray.empty())
  {
    labels = input->GetPointData()->GetArray(labelArray.c_str());
    labels = labels ? labels : input->GetCellData()->GetArray(labelArray.c_str());
  }
  else
  {
    labels = input->GetPointData()->GetScalars();
    labels = labels ? labels : input->GetCellData()->GetScalars();
  }
  if (!labels || labels->GetNumberOfComponents() != 1)
  {
    return true; // the readers and filters report a missing label array themselves
  }
  for (vtkIdType i = 0; i < labels->GetNumberOfTuples(); ++i)
  {
    const double value = labels->GetTuple1(i);
    const auto label = static_cast<long long>(value);
    if (!isMesh && label == backgroundLabel)
    {
      continue;
    }
    if (label < 1 || label > MaximumTaggedLabel)
    {
      error = "label " + std::to_string(label) + " of the input is outside 1.." +
              std::to_string(MaximumTaggedLabel) +
              ": the formats with facet tags (.msh, .mesh, .xdmf, .exo, --surfaces) need labels "
              "in that range (boundary L = tag L, interface A < B = tag " +
              std::to_string(InterfaceTagBase) + " A + B); relabel the image or write .vtu";
      return false;
    }
  }
  return true;
}

bool WriteImage(const std::string& path, vtkImageData* image, std::string& error)
{
  vtkNew<vtkXMLImageDataWriter> writer;
  return WriteXML(writer, image, path, error);
}

bool WriteMesh(const std::string& path,
  vtkUnstructuredGrid* grid,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  const OutputOptions& options,
  std::string& error)
{
  const OutputFormat format = OutputFormatOf(path);
  if (format == OutputFormat::MeshXML)
  {
    return WriteXMLMesh(path, grid, options.Scale, error);
  }
  const TetMesh scaled = options.Scale == 1.0 ? TetMesh() : Scaled(mesh, options.Scale);
  const TetMesh& m = options.Scale == 1.0 ? mesh : scaled;
  switch (format)
  {
    case OutputFormat::Gmsh:
      return WriteGmshMesh(path, m, labelValues, error);
    case OutputFormat::Medit:
      return WriteMeditMesh(path, m, labelValues, error);
#ifdef VOXELTET_HAS_XDMF
    case OutputFormat::Xdmf:
    {
      const MeshWriter write = LoadMeshWriter(XdmfWriterSymbol, error);
      return write && write(path, m, labelValues, error);
    }
#endif
#ifdef VOXELTET_HAS_EXODUS
    case OutputFormat::Exodus:
    {
      const MeshWriter write = LoadMeshWriter(ExodusWriterSymbol, error);
      return write && write(path, m, labelValues, error);
    }
#endif
    default:
      error = "'" + path + "' is not a mesh format (" + OutputFormatList() + ")";
      return false;
  }
}

bool WriteSurfaces(const std::string& path,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  const OutputOptions& options,
  std::string& error)
{
  if (!CheckTaggableLabels(mesh, labelValues, error))
  {
    return false;
  }
  const MeshSurfaces surfaces = ExtractSurfaces(mesh, labelValues);
  vtkNew<vtkPoints> points;
  points->SetDataTypeToDouble();
  points->SetNumberOfPoints(static_cast<vtkIdType>(mesh.Points.size()));
  for (std::size_t i = 0; i < mesh.Points.size(); ++i)
  {
    const Vec3& p = mesh.Points[i];
    points->SetPoint(
      static_cast<vtkIdType>(i), options.Scale * p[0], options.Scale * p[1], options.Scale * p[2]);
  }
  vtkNew<vtkCellArray> triangles;
  vtkNew<vtkIntArray> tags, first, second;
  tags->SetName("SurfaceTag");
  first->SetName("FirstLabel");
  second->SetName("SecondLabel");
  for (const SurfaceTriangle& tri : surfaces.Triangles)
  {
    const vtkIdType ids[3] = { tri.Vertices[0], tri.Vertices[1], tri.Vertices[2] };
    triangles->InsertNextCell(3, ids);
    const int tag = surfaces.Tags[tri.Surface - 1];
    tags->InsertNextValue(tag);
    const bool boundary = tag < InterfaceTagBase;
    first->InsertNextValue(boundary ? tag : static_cast<int>(tag / InterfaceTagBase));
    second->InsertNextValue(boundary ? 0 : static_cast<int>(tag % InterfaceTagBase));
  }
  vtkNew<vtkPolyData> poly;
  poly->SetPoints(points);
  poly->SetPolys(triangles);
  poly->GetCellData()->AddArray(tags);
  poly->GetCellData()->AddArray(first);
  poly->GetCellData()->AddArray(second);
  poly->GetCellData()->SetActiveScalars("SurfaceTag");
  vtkNew<vtkXMLPolyDataWriter> writer;
  return WriteXML(writer, poly, path, error);
}
} // namespace voxeltet
