#include "BenchmarkIO.h"

#include "Adapters/ImageAdapter.h"
#include "Adapters/MeshAdapter.h"
#include "Common/MeshValidity.h"
#include "Common/SyntheticVolumes.h"
#include "Common/TetQuality.h"

#include <vtkDataObject.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkUnsignedCharArray.h>
#include <vtkUnstructuredGrid.h>
#include <vtkXMLImageDataReader.h>
#include <vtkXMLUnstructuredGridReader.h>
#include <vtkXMLUnstructuredGridWriter.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <iostream>

namespace voxeltet
{
bool LoadVolume(const std::string& name, int size, LabelGrid& grid, std::string& error)
{
  const auto names = SyntheticVolumeNames();
  if (std::find(names.begin(), names.end(), name) != names.end())
  {
    try
    {
      grid = MakeVolume(name, size);
      return true;
    }
    catch (const std::exception& e)
    {
      error = e.what();
      return false;
    }
  }
  vtkNew<vtkXMLImageDataReader> reader;
  if (!reader->CanReadFile(name.c_str()))
  {
    error = "'" + name + "' is neither a synthetic volume nor a readable .vti file";
    return false;
  }
  reader->SetFileName(name.c_str());
  reader->Update();
  vtkImageData* image = reader->GetOutput();
  int association = vtkDataObject::FIELD_ASSOCIATION_POINTS;
  vtkDataArray* labels = DefaultLabelArray(image, association);
  if (!labels)
  {
    error = "'" + name + "' has no label array";
    return false;
  }
  return ToLabelGrid(image, labels, association, LabelConversion{}, grid, error);
}

int StartProgram(const char* program,
  bool parsed,
  const char* usage,
  const std::string& volume,
  int size,
  LabelGrid& grid)
{
  if (!parsed)
  {
    std::cerr << "usage: " << program << " " << usage << "\n";
    return 2;
  }
  std::string error;
  if (!LoadVolume(volume, size, grid, error))
  {
    std::cerr << program << ": " << error << "\n";
    return 3;
  }
  return 0;
}

void ToLabelImage(const LabelGrid& grid, vtkImageData* image)
{
  const auto& g = grid.Geometry;
  image->SetDimensions(g.Dims[0], g.Dims[1], g.Dims[2]);
  image->SetSpacing(g.Spacing.data());
  image->SetOrigin(g.Origin.data());
  vtkNew<vtkUnsignedCharArray> labels;
  labels->SetName("Labels");
  const auto raw = RawLabels(grid);
  labels->SetNumberOfValues(static_cast<vtkIdType>(raw.size()));
  for (std::size_t p = 0; p < raw.size(); ++p)
  {
    labels->SetValue(static_cast<vtkIdType>(p), static_cast<unsigned char>(raw[p]));
  }
  image->GetPointData()->SetScalars(labels);
}

bool WriteTetMesh(const std::string& path,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  vtkNew<vtkUnstructuredGrid> grid;
  ToUnstructuredGrid(mesh, labelValues, grid);
  vtkNew<vtkXMLUnstructuredGridWriter> writer;
  writer->SetInputData(grid);
  writer->SetFileName(path.c_str());
  writer->SetDataModeToBinary();
  if (writer->Write() != 1)
  {
    error = "cannot write " + path;
    return false;
  }
  return true;
}

bool ReadTetMesh(const std::string& path,
  TetMesh& mesh,
  std::vector<long long>& labelValues,
  std::string& error)
{
  vtkNew<vtkXMLUnstructuredGridReader> reader;
  if (!reader->CanReadFile(path.c_str()))
  {
    error = "cannot read " + path;
    return false;
  }
  reader->SetFileName(path.c_str());
  reader->Update();
  return FromUnstructuredGrid(reader->GetOutput(), mesh, labelValues, error);
}

void MatchMaterials(TetMesh& mesh, const std::vector<long long>& meshLabels, const LabelGrid& grid)
{
  std::vector<std::int32_t> map(meshLabels.size(), -1);
  for (std::size_t k = 0; k < meshLabels.size(); ++k)
  {
    const auto it =
      std::lower_bound(grid.LabelValues.begin(), grid.LabelValues.end(), meshLabels[k]);
    if (it != grid.LabelValues.end() && *it == meshLabels[k])
    {
      map[k] = static_cast<std::int32_t>(it - grid.LabelValues.begin());
    }
  }
  for (auto& m : mesh.Material)
  {
    m = m >= 0 && static_cast<std::size_t>(m) < map.size() ? map[m] : -1;
  }
}

void PrintResult(const std::string& key, const std::string& value)
{
  std::cout << "RESULT " << key << " " << value << std::endl;
}

void PrintResult(const std::string& key, double value)
{
  char text[64];
  std::snprintf(text, sizeof(text), "%.9g", value);
  PrintResult(key, std::string(text));
}

void PrintMeshSummary(const TetMesh& mesh)
{
  const QualitySummary q = SummarizeQuality(mesh);
  PrintResult("q1_min", q.Q1.Min);
  PrintResult("q1_mean", q.Q1.Mean);
  PrintResult("q1_p1", q.Q1.P1);
  PrintResult("q4_min", q.Q4.Min);
  PrintResult("q4_mean", q.Q4.Mean);
  PrintResult("below6", static_cast<double>(q.Below6));
  PrintResult("below12", static_cast<double>(q.Below12));
  PrintResult("below18", static_cast<double>(q.Below18));
  const ValidityReport validity = CheckTetMesh(mesh);
  PrintResult("valid", validity.Valid() ? "yes" : "no: " + validity.Summary());
}

double Now()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
} // namespace voxeltet
