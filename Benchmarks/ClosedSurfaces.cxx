#include "ClosedSurfaces.h"

#include "Common/Vec3.h"

#include <vtkCellArray.h>
#include <vtkFloatArray.h>
#include <vtkFlyingEdges3D.h>
#include <vtkImageData.h>
#include <vtkNew.h>
#include <vtkPointData.h>
#include <vtkPolyData.h>
#include <vtkXMLPolyDataWriter.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <vector>

namespace voxeltet
{
namespace
{
/// A sphere (R = radius, B unused), an ellipsoid (A centre, Axes) or a tapered capsule (segment
/// A-B, radius R at A, R2 at B), in model millimetres.
struct Primitive
{
  enum Kind
  {
    Sphere,
    Ellipsoid,
    Capsule
  } Type;
  Vec3 A, B, Axes;
  double R = 0, R2 = 0;

  double Field(const Vec3& p) const
  {
    const Vec3 d{ p[0] - A[0], p[1] - A[1], p[2] - A[2] };
    if (Type == Sphere)
      return std::hypot(d[0], d[1], d[2]) - R;
    if (Type == Ellipsoid) // a close distance estimate: k0 (k0 - 1) / k1
    {
      const double k0 = std::hypot(d[0] / Axes[0], d[1] / Axes[1], d[2] / Axes[2]);
      const double k1 = std::hypot(
        d[0] / (Axes[0] * Axes[0]), d[1] / (Axes[1] * Axes[1]), d[2] / (Axes[2] * Axes[2]));
      return k1 > 0 ? k0 * (k0 - 1.0) / k1 : -std::min({ Axes[0], Axes[1], Axes[2] });
    }
    const Vec3 ab{ B[0] - A[0], B[1] - A[1], B[2] - A[2] };
    const double t = std::clamp((d[0] * ab[0] + d[1] * ab[1] + d[2] * ab[2]) /
                                  (ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2]),
      0.0,
      1.0);
    return std::hypot(d[0] - t * ab[0], d[1] - t * ab[1], d[2] - t * ab[2]) - (R + t * (R2 - R));
  }
};

Primitive S(const Vec3& c, double r)
{
  return { Primitive::Sphere, c, {}, {}, r, r };
}
Primitive E(const Vec3& c, const Vec3& axes)
{
  return { Primitive::Ellipsoid, c, {}, axes, 0, 0 };
}
Primitive C(const Vec3& a, const Vec3& b, double ra, double rb)
{
  return { Primitive::Capsule, a, b, {}, ra, rb };
}

struct Blobby
{
  std::vector<Primitive> Parts;
  double Blend = 0; // smooth-minimum radius, mm

  /// The polynomial smooth minimum of the parts' fields: negative inside.
  double Field(const Vec3& p) const
  {
    double f = Parts.front().Field(p);
    for (std::size_t i = 1; i < Parts.size(); ++i)
    {
      const double g = Parts[i].Field(p);
      const double h = std::clamp(0.5 + 0.5 * (g - f) / Blend, 0.0, 1.0);
      f = g + h * (f - g) - Blend * h * (1.0 - h);
    }
    return f;
  }
};

/// Standing on its legs along z: a lumpy shell on the back, thin ears, arms, a tail.
Blobby Armadillo()
{
  Blobby b;
  b.Blend = 5;
  b.Parts = { E({ 0, 0, 10 }, { 34, 26, 44 }),
    S({ 0, -16, 0 }, 22),
    S({ 0, -4, 68 }, 21),
    E({ 0, -24, 63 }, { 10, 14, 9 }),
    C({ 12, 0, 82 }, { 30, 4, 112 }, 5, 2.5),
    C({ -12, 0, 82 }, { -30, 4, 112 }, 5, 2.5),
    C({ 34, 0, 36 }, { 60, -16, 10 }, 10, 8),
    C({ 60, -16, 10 }, { 54, -36, -10 }, 8, 6),
    S({ 54, -40, -12 }, 9),
    C({ -34, 0, 36 }, { -60, -16, 10 }, 10, 8),
    C({ -60, -16, 10 }, { -54, -36, -10 }, 8, 6),
    S({ -54, -40, -12 }, 9),
    C({ 20, 0, -26 }, { 28, -10, -62 }, 14, 11),
    C({ 28, -10, -62 }, { 25, 4, -90 }, 11, 8),
    E({ 25, -8, -96 }, { 11, 18, 6 }),
    C({ -20, 0, -26 }, { -28, -10, -62 }, 14, 11),
    C({ -28, -10, -62 }, { -25, 4, -90 }, 11, 8),
    E({ -25, -8, -96 }, { 11, 18, 6 }),
    C({ 0, 22, -20 }, { 0, 52, -48 }, 7, 4.5),
    C({ 0, 52, -48 }, { 0, 64, -86 }, 4.5, 2.5),
    S({ 14, 24, 22 }, 7),
    S({ -14, 24, 22 }, 7),
    S({ 0, 27, 36 }, 7),
    S({ 16, 22, 2 }, 6),
    S({ -16, 22, 2 }, 6),
    S({ 0, 26, 8 }, 6),
    S({ 24, 12, 40 }, 5),
    S({ -24, 12, 40 }, 5) };
  return b;
}

/// Crouching along y: round haunches and back, a head with two long ears, a tail, four feet.
Blobby Bunny()
{
  Blobby b;
  b.Blend = 8;
  b.Parts = { E({ 0, 5, 0 }, { 42, 58, 44 }),
    S({ 24, 26, -10 }, 30),
    S({ -24, 26, -10 }, 30),
    S({ 0, -52, 30 }, 27),
    E({ 0, -74, 24 }, { 14, 12, 12 }),
    S({ 14, -58, 22 }, 14),
    S({ -14, -58, 22 }, 14),
    E({ 11, -46, 78 }, { 7, 11, 30 }),
    E({ -11, -46, 78 }, { 7, 11, 30 }),
    S({ 0, 64, 8 }, 11),
    E({ 15, -46, -38 }, { 9, 16, 7 }),
    E({ -15, -46, -38 }, { 9, 16, 7 }),
    E({ 30, 16, -42 }, { 13, 32, 8 }),
    E({ -30, 16, -42 }, { 13, 32, 8 }) };
  return b;
}

/// The samples of `field` at `origin` + `step` (i, j, k), i < dims[0] etc., as a float image.
void Sample(const Blobby& shape,
  double scale,
  const Vec3& origin,
  double step,
  const std::array<int, 3>& dims,
  vtkImageData* image)
{
  image->SetDimensions(dims[0], dims[1], dims[2]);
  image->SetOrigin(origin[0], origin[1], origin[2]);
  image->SetSpacing(step, step, step);
  vtkNew<vtkFloatArray> values;
  values->SetName("field");
  values->SetNumberOfValues(static_cast<vtkIdType>(dims[0]) * dims[1] * dims[2]);
  vtkIdType id = 0;
  for (int k = 0; k < dims[2]; ++k)
    for (int j = 0; j < dims[1]; ++j)
      for (int i = 0; i < dims[0]; ++i)
      {
        const Vec3 p{ (origin[0] + step * i) / scale,
          (origin[1] + step * j) / scale,
          (origin[2] + step * k) / scale };
        values->SetValue(id++, static_cast<float>(scale * shape.Field(p)));
      }
  image->GetPointData()->SetScalars(values);
}

/// The model's bounding box, from a 1 mm sampling of a generous cube.
void ModelBox(const Blobby& shape, Vec3& lower, Vec3& upper)
{
  lower = { 1e300, 1e300, 1e300 };
  upper = { -1e300, -1e300, -1e300 };
  for (int k = -160; k <= 160; ++k)
    for (int j = -160; j <= 160; ++j)
      for (int i = -160; i <= 160; ++i)
      {
        const Vec3 p{ double(i), double(j), double(k) };
        if (shape.Field(p) >= 0)
          continue;
        for (int a = 0; a < 3; ++a)
        {
          lower[a] = std::min(lower[a], p[a] - 1);
          upper[a] = std::max(upper[a], p[a] + 1);
        }
      }
}
/// The zero set of the sampled field by flying edges, as points and triangles; written to
/// `surfaceFile` (.vtp) unless it is empty.
void ZeroSet(vtkImageData* fine,
  const std::string& surfaceFile,
  std::vector<Vec3>& points,
  std::vector<std::array<int, 3>>& triangles)
{
  vtkNew<vtkFlyingEdges3D> edges;
  edges->SetInputData(fine);
  edges->SetValue(0, 0.0);
  edges->ComputeNormalsOff();
  edges->ComputeGradientsOff();
  edges->ComputeScalarsOff();
  edges->Update();
  vtkPolyData* surface = edges->GetOutput();
  if (!surfaceFile.empty())
  {
    vtkNew<vtkXMLPolyDataWriter> writer;
    writer->SetInputData(surface);
    writer->SetFileName(surfaceFile.c_str());
    writer->Write();
  }
  points.resize(surface->GetNumberOfPoints());
  for (vtkIdType p = 0; p < surface->GetNumberOfPoints(); ++p)
    surface->GetPoint(p, points[p].data());
  const vtkIdType* cell = nullptr;
  vtkIdType size = 0;
  auto polys = surface->GetPolys();
  for (polys->InitTraversal(); polys->GetNextCell(size, cell);)
    if (size == 3)
      triangles.push_back(
        { static_cast<int>(cell[0]), static_cast<int>(cell[1]), static_cast<int>(cell[2]) });
}
} // namespace

ClosedSurfaceCase MakeClosedSurface(const std::string& name,
  int length,
  double sampling,
  const std::string& surfaceFile)
{
  ClosedSurfaceCase c;
  if (name != "armadillo" && name != "bunny")
    return c;
  const Blobby shape = name == "armadillo" ? Armadillo() : Bunny();
  Vec3 lower, upper;
  ModelBox(shape, lower, upper);
  const double scale =
    length / std::max({ upper[0] - lower[0], upper[1] - lower[1], upper[2] - lower[2] });
  // 1 mm voxels, a 4-voxel background margin; the fine grid has every voxel centre as a node.
  auto& g = c.Grid.Geometry;
  for (int a = 0; a < 3; ++a)
  {
    g.Dims[a] = static_cast<int>(std::ceil(scale * (upper[a] - lower[a]))) + 8;
    g.Origin[a] = std::floor(scale * lower[a]) - 4;
  }
  vtkNew<vtkImageData> fine;
  Sample(
    shape, scale, g.Origin, 0.5, { 2 * g.Dims[0] - 1, 2 * g.Dims[1] - 1, 2 * g.Dims[2] - 1 }, fine);
  std::vector<int> raw(g.NumberOfVoxels());
  auto* field = vtkFloatArray::SafeDownCast(fine->GetPointData()->GetScalars());
  for (int k = 0; k < g.Dims[2]; ++k)
    for (int j = 0; j < g.Dims[1]; ++j)
      for (int i = 0; i < g.Dims[0]; ++i)
      {
        const int ijk[3] = { 2 * i, 2 * j, 2 * k };
        raw[g.Index(i, j, k)] =
          field->GetValue(fine->ComputePointId(const_cast<int*>(ijk))) < 0 ? 1 : 0;
      }
  c.Grid.SetFromLabels(raw.data(), 0);
  std::vector<Vec3> points;
  std::vector<std::array<int, 3>> triangles;
  ZeroSet(fine, surfaceFile, points, triangles);
  c.Exact = ExactTriangulated(
    name,
    points,
    triangles,
    [shape, scale](const Vec3& p) {
      return shape.Field({ p[0] / scale, p[1] / scale, p[2] / scale }) < 0;
    },
    sampling);
  return c;
}
} // namespace voxeltet
