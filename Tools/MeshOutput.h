// The outputs of the voxeltet tool: the formats chosen by extension, the output options
// (--scale, --surfaces), the checks made before the meshing starts, and the writers.
#pragma once

#include "Common/TetMesh.h"

#include <string>
#include <vector>

class vtkDataSet;
class vtkImageData;
class vtkUnstructuredGrid;

namespace voxeltet
{
class CommandLine;

/// The output formats, chosen by the file name's extension.
enum class OutputFormat
{
  Unknown,
  ImageXML, // .vti: the clustered image (after --stage density or clustering)
  MeshXML,  // .vtu: VTK XML, every array of the mesh; field data readable by meshio
  Gmsh,     // .msh, version 2.2 ASCII (GmshWriter.h)
  Medit,    // .mesh (MeditWriter.h)
  Xdmf,     // .xdmf: XDMF 3 with inline XML data, as DOLFINx's XDMFFile reads it
  Exodus    // .exo, .e, .ex2: Exodus II, element blocks, side sets and node sets
};
OutputFormat OutputFormatOf(const std::string& path);
bool IsMeshFormat(OutputFormat format);
/// The extensions this build writes, for --help.
std::string OutputFormatList();

/// Options that apply to every mesh output.
struct OutputOptions
{
  double Scale = 1.0;   // --scale: every written coordinate is multiplied by it
  std::string Surfaces; // --surfaces FILE.vtp: the tagged boundary / interface triangles
};
/// Adds --scale and --surfaces to the "General" group.
void AddOutputOptions(CommandLine& cli, OutputOptions& options);

/// What can be checked before the meshing starts (exit code 2 otherwise): every extension is
/// known and fits the run (an image for the density and clustering stages, a mesh otherwise),
/// --surfaces is a .vtp and the run makes a mesh, --scale is positive, and every file can be
/// created (its folder exists and is writable, the path is not a folder or read-only file).
bool CheckOutputs(const std::vector<std::string>& outputs,
  const OutputOptions& options,
  bool makesMesh,
  std::string& error);

/// Before the meshing: when an output has facet tags (.msh, .mesh, .xdmf, .exo, --surfaces),
/// every label of the input (the labelArray of an image, or its active scalars, without the
/// background; MaterialId of a mesh) must lie in 1 .. MaximumTaggedLabel (MeshSurfaces.h).
/// Grey-value runs (useIsoValue) make label 1 only. False with a message otherwise (exit 2).
bool CheckInputLabelsFitTags(vtkDataSet* input,
  const std::string& labelArray,
  long long backgroundLabel,
  bool useIsoValue,
  const std::vector<std::string>& outputs,
  const OutputOptions& options,
  std::string& error);

bool WriteImage(const std::string& path, vtkImageData* image, std::string& error);

/// Writes the mesh in the format of path's extension, coordinates times options.Scale:
/// .vtu the grid with all its arrays (string field data as bytes, see the .cxx); .msh, .mesh,
/// .xdmf and .exo the TetMesh with its materials and the tagged surfaces (MeshSurfaces.h).
bool WriteMesh(const std::string& path,
  vtkUnstructuredGrid* grid,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  const OutputOptions& options,
  std::string& error);

/// The tagged surfaces as VTK XML polydata (.vtp): the triangles with the cell arrays
/// SurfaceTag (the tag rule of MeshSurfaces.h), FirstLabel and SecondLabel (0: the outside).
bool WriteSurfaces(const std::string& path,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  const OutputOptions& options,
  std::string& error);
} // namespace voxeltet
