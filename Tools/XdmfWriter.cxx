#include "XdmfWriter.h"

#include "MeshSurfaces.h"

#include <hdf5.h>

#include <cstdint>
#include <fstream>

namespace voxeltet
{
namespace
{
/// One HDF5 file, closed on scope exit.
class HeavyData
{
public:
  explicit HeavyData(const std::string& path)
  {
    this->File = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
    // No modification times in the objects: the same mesh gives the same bytes.
    this->GroupProperties = H5Pcreate(H5P_GROUP_CREATE);
    this->DatasetProperties = H5Pcreate(H5P_DATASET_CREATE);
    this->Ok = this->File >= 0 && this->GroupProperties >= 0 && this->DatasetProperties >= 0 &&
               H5Pset_obj_track_times(this->GroupProperties, 0) >= 0 &&
               H5Pset_obj_track_times(this->DatasetProperties, 0) >= 0;
  }
  ~HeavyData()
  {
    for (auto it = this->Groups.rbegin(); it != this->Groups.rend(); ++it)
    {
      H5Gclose(*it);
    }
    for (hid_t p : { this->GroupProperties, this->DatasetProperties })
    {
      if (p >= 0)
      {
        H5Pclose(p);
      }
    }
    if (this->File >= 0)
    {
      H5Fclose(this->File);
    }
  }
  HeavyData(const HeavyData&) = delete;
  HeavyData& operator=(const HeavyData&) = delete;

  hid_t Group(const char* name)
  {
    const hid_t g = H5Gcreate2(this->File, name, H5P_DEFAULT, this->GroupProperties, H5P_DEFAULT);
    if (g >= 0)
    {
      this->Groups.push_back(g);
    }
    this->Ok = this->Ok && g >= 0;
    return g;
  }

  /// A rows x columns dataset of type (H5T_NATIVE_*, stored as fileType).
  void Write(hid_t group,
    const char* name,
    hid_t fileType,
    hid_t memoryType,
    const void* data,
    std::size_t rows,
    std::size_t columns)
  {
    if (!this->Ok)
    {
      return;
    }
    const hsize_t dims[2] = { rows, columns };
    const hid_t space = H5Screate_simple(2, dims, nullptr);
    const hid_t set =
      H5Dcreate2(group, name, fileType, space, H5P_DEFAULT, this->DatasetProperties, H5P_DEFAULT);
    this->Ok = space >= 0 && set >= 0 &&
               (rows == 0 || H5Dwrite(set, memoryType, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) >= 0);
    if (set >= 0)
    {
      H5Dclose(set);
    }
    if (space >= 0)
    {
      H5Sclose(space);
    }
  }

  hid_t File = -1;
  hid_t GroupProperties = -1;
  hid_t DatasetProperties = -1;
  bool Ok = true;

private:
  std::vector<hid_t> Groups;
};

std::string FileNameOf(const std::string& path)
{
  const auto slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

void WriteItem(std::ostream& out,
  std::size_t rows,
  std::size_t columns,
  const char* type,
  int precision,
  const std::string& h5,
  const char* dataset)
{
  out << "        <DataItem Dimensions=\"" << rows << " " << columns << "\" NumberType=\"" << type
      << "\" Precision=\"" << precision << "\" Format=\"HDF\">" << h5 << ":" << dataset
      << "</DataItem>\n";
}

void WriteTopology(std::ostream& out,
  const char* type,
  std::size_t cells,
  int nodes,
  const std::string& h5,
  const char* dataset)
{
  out << "      <Topology TopologyType=\"" << type << "\" NumberOfElements=\"" << cells
      << "\" NodesPerElement=\"" << nodes << "\">\n";
  WriteItem(out, cells, static_cast<std::size_t>(nodes), "Int", 8, h5, dataset);
  out << "      </Topology>\n";
}

void WriteGeometry(std::ostream& out, std::size_t points, const std::string& h5)
{
  out << "      <Geometry GeometryType=\"XYZ\">\n";
  WriteItem(out, points, 3, "Float", 8, h5, "/Mesh/geometry");
  out << "      </Geometry>\n";
}

void WriteAttribute(std::ostream& out,
  const char* name,
  std::size_t cells,
  const std::string& h5,
  const char* dataset)
{
  out << "      <Attribute Name=\"" << name << "\" AttributeType=\"Scalar\" Center=\"Cell\">\n";
  WriteItem(out, cells, 1, "Int", 4, h5, dataset);
  out << "      </Attribute>\n";
}
/// The arrays of the heavy-data file: points, tets, their cell tags, the tagged facets.
struct XdmfArrays
{
  std::vector<double> Points;
  std::vector<std::int64_t> Tets, Triangles;
  std::vector<std::int32_t> CellTags, FacetTags;
};

XdmfArrays CollectArrays(const TetMesh& mesh, const std::vector<long long>& labelValues)
{
  const MeshSurfaces surfaces = ExtractSurfaces(mesh, labelValues);
  const std::vector<int> tags = VolumeTags(mesh, labelValues);
  XdmfArrays a;
  for (const Vec3& p : mesh.Points)
  {
    a.Points.insert(a.Points.end(), p.begin(), p.end());
  }
  for (std::size_t t = 0; t < mesh.Tets.size(); ++t)
  {
    a.Tets.insert(a.Tets.end(), mesh.Tets[t].begin(), mesh.Tets[t].end());
    a.CellTags.push_back(tags[mesh.Material.empty() ? 0 : mesh.Material[t]]);
  }
  for (const SurfaceTriangle& tri : surfaces.Triangles)
  {
    a.Triangles.insert(a.Triangles.end(), tri.Vertices.begin(), tri.Vertices.end());
    a.FacetTags.push_back(surfaces.Tags[tri.Surface - 1]);
  }
  return a;
}

/// The HDF5 file the XDMF file points into (groups /Mesh, /CellTags, /FacetTags).
bool WriteHeavyData(const std::string& h5Path, const XdmfArrays& a, std::string& error)
{
  HeavyData h5(h5Path);
  if (h5.File < 0)
  {
    error = "cannot create " + h5Path;
    return false;
  }
  const hid_t meshGroup = h5.Group("/Mesh");
  h5.Write(meshGroup,
    "geometry",
    H5T_IEEE_F64LE,
    H5T_NATIVE_DOUBLE,
    a.Points.data(),
    a.Points.size() / 3,
    3);
  h5.Write(
    meshGroup, "topology", H5T_STD_I64LE, H5T_NATIVE_INT64, a.Tets.data(), a.Tets.size() / 4, 4);
  const hid_t cellGroup = h5.Group("/CellTags");
  h5.Write(
    cellGroup, "values", H5T_STD_I32LE, H5T_NATIVE_INT32, a.CellTags.data(), a.CellTags.size(), 1);
  const hid_t facetGroup = h5.Group("/FacetTags");
  h5.Write(facetGroup,
    "topology",
    H5T_STD_I64LE,
    H5T_NATIVE_INT64,
    a.Triangles.data(),
    a.FacetTags.size(),
    3);
  h5.Write(facetGroup,
    "values",
    H5T_STD_I32LE,
    H5T_NATIVE_INT32,
    a.FacetTags.data(),
    a.FacetTags.size(),
    1);
  if (!h5.Ok)
  {
    error = "error while writing " + h5Path;
    return false;
  }
  return true;
}

/// The light-data XML: the mesh, its cell tags and its facet tags as three grids.
void WriteXdmfXml(std::ostream& out, const std::string& h5Path, const XdmfArrays& a)
{
  const std::size_t points = a.Points.size() / 3, tets = a.Tets.size() / 4;
  const std::string h5 = FileNameOf(h5Path);
  out << "<?xml version=\"1.0\"?>\n<!-- Written by voxeltet. Facet tags: boundary of label L = "
         "L, interface of labels A < B = "
      << InterfaceTagBase << " * A + B. -->\n"
      << "<Xdmf Version=\"3.0\" xmlns:xi=\"http://www.w3.org/2001/XInclude\">\n  <Domain>\n";
  out << "    <Grid Name=\"mesh\" GridType=\"Uniform\">\n";
  WriteTopology(out, "Tetrahedron", tets, 4, h5, "/Mesh/topology");
  WriteGeometry(out, points, h5);
  out << "    </Grid>\n    <Grid Name=\"cell_tags\" GridType=\"Uniform\">\n";
  WriteTopology(out, "Tetrahedron", tets, 4, h5, "/Mesh/topology");
  WriteGeometry(out, points, h5);
  WriteAttribute(out, "cell_tags", a.CellTags.size(), h5, "/CellTags/values");
  out << "    </Grid>\n    <Grid Name=\"facet_tags\" GridType=\"Uniform\">\n";
  WriteTopology(out, "Triangle", a.FacetTags.size(), 3, h5, "/FacetTags/topology");
  WriteGeometry(out, points, h5);
  WriteAttribute(out, "facet_tags", a.FacetTags.size(), h5, "/FacetTags/values");
  out << "    </Grid>\n  </Domain>\n</Xdmf>\n";
}
} // namespace

bool WriteXdmfMesh(const std::string& fileName,
  const TetMesh& mesh,
  const std::vector<long long>& labelValues,
  std::string& error)
{
  if (!CheckTaggableLabels(mesh, labelValues, error))
  {
    return false;
  }
  const XdmfArrays arrays = CollectArrays(mesh, labelValues);
  const std::string h5Path = XdmfHeavyDataPath(fileName);
  if (!WriteHeavyData(h5Path, arrays, error))
  {
    return false;
  }
  std::ofstream out(fileName);
  if (!out)
  {
    error = "cannot open " + fileName + " for writing";
    return false;
  }
  WriteXdmfXml(out, h5Path, arrays);
  out.flush();
  if (!out)
  {
    error = "error while writing " + fileName;
    return false;
  }
  return true;
}
} // namespace voxeltet
