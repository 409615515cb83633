// The quality measures of TetQuality.h (Documentation/Algorithm.md section 1): SignedVolume,
// ComputeQualities (Q1..Q4 of one tet from its face normals) and SummarizeQuality over a mesh.
#include "Common/TetQuality.h"

#include "Common/Vec3.h"

#include <algorithm>
#include <cmath>

namespace voxeltet
{
namespace
{
constexpr double RadToDeg = 57.29577951308232;

// P1 is the bound of the worst 1 %: the 1st percentile, or the 99th when larger is worse (Q2).
MeasureStats Stats(std::vector<double>& v, bool largerIsWorse = false)
{
  MeasureStats s;
  if (v.empty())
  {
    return s;
  }
  double sum = 0;
  for (double x : v)
  {
    sum += x;
  }
  s.Mean = sum / static_cast<double>(v.size());
  const std::size_t p1 = largerIsWorse ? v.size() - 1 - v.size() / 100 : v.size() / 100;
  std::nth_element(v.begin(), v.begin() + p1, v.end());
  s.P1 = v[p1];
  s.Min = *std::min_element(v.begin(), v.end());
  s.Max = *std::max_element(v.begin(), v.end());
  return s;
}
} // namespace

double SignedVolume(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d)
{
  return Dot(Sub(b, a), Cross(Sub(c, a), Sub(d, a))) / 6.0;
}

TetQualities ComputeQualities(const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d)
{
  TetQualities q;
  const double volume = SignedVolume(a, b, c, d);
  if (!(volume > 0))
  {
    q.MaxDihedral = 180.0;
    return q;
  }
  const Vec3* p[4] = { &a, &b, &c, &d };
  // Outward face normals (face f opposite vertex f); their norms are twice the face areas.
  Vec3 n[4];
  double area2[4];
  for (int f = 0; f < 4; ++f)
  {
    const int* t = TetFaces[f];
    n[f] = Cross(Sub(*p[t[1]], *p[t[0]]), Sub(*p[t[2]], *p[t[0]]));
    area2[f] = Norm(n[f]);
  }
  // The dihedral angle at the edge shared by faces k and l is pi minus the angle of normals.
  double minAngle = 180.0, maxAngle = 0.0;
  for (int k = 0; k < 4; ++k)
  {
    for (int l = k + 1; l < 4; ++l)
    {
      const double cosine = std::clamp(-Dot(n[k], n[l]) / (area2[k] * area2[l]), -1.0, 1.0);
      const double angle = std::acos(cosine) * RadToDeg;
      minAngle = std::min(minAngle, angle);
      maxAngle = std::max(maxAngle, angle);
    }
  }
  q.MinDihedral = minAngle;
  q.MaxDihedral = maxAngle;

  // Radius ratio: r_in = 3V / total area, R from the circumcentre formula relative to a.
  const Vec3 u = Sub(b, a), v = Sub(c, a), w = Sub(d, a);
  const Vec3 vw = Cross(v, w), wu = Cross(w, u), uv = Cross(u, v);
  Vec3 num;
  for (int i = 0; i < 3; ++i)
  {
    num[i] = Dot(u, u) * vw[i] + Dot(v, v) * wu[i] + Dot(w, w) * uv[i];
  }
  const double circumR = Norm(num) / (12.0 * volume);
  const double inR = 3.0 * volume / (0.5 * (area2[0] + area2[1] + area2[2] + area2[3]));
  q.RadiusRatio = 3.0 * inR / circumR;

  double sumL2 = 0;
  for (const auto& e : TetEdges)
  {
    const Vec3 l = Sub(*p[e[1]], *p[e[0]]);
    sumL2 += Dot(l, l);
  }
  q.MeanRatio = 12.0 * std::pow(3.0 * volume, 2.0 / 3.0) / sumL2;
  return q;
}

double ComputeQuality(QualityMeasure m, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d)
{
  const TetQualities q = ComputeQualities(a, b, c, d);
  switch (m)
  {
    case QualityMeasure::RadiusRatio:
      return q.RadiusRatio;
    case QualityMeasure::MeanRatio:
      return q.MeanRatio;
    case QualityMeasure::MinDihedral:
      break;
  }
  return q.MinDihedral;
}

QualitySummary SummarizeQuality(const TetMesh& mesh)
{
  QualitySummary s;
  s.NumberOfTets = mesh.Tets.size();
  std::vector<double> q1, q2, q3, q4;
  q1.reserve(s.NumberOfTets);
  q2.reserve(s.NumberOfTets);
  q3.reserve(s.NumberOfTets);
  q4.reserve(s.NumberOfTets);
  for (const auto& t : mesh.Tets)
  {
    const TetQualities q =
      ComputeQualities(mesh.Points[t[0]], mesh.Points[t[1]], mesh.Points[t[2]], mesh.Points[t[3]]);
    q1.push_back(q.MinDihedral);
    q2.push_back(q.MaxDihedral);
    q3.push_back(q.RadiusRatio);
    q4.push_back(q.MeanRatio);
    s.Below6 += q.MinDihedral < 6.0;
    s.Below12 += q.MinDihedral < 12.0;
    s.Below18 += q.MinDihedral < 18.0;
  }
  s.Q1 = Stats(q1);
  s.Q2 = Stats(q2, true);
  s.Q3 = Stats(q3);
  s.Q4 = Stats(q4);
  return s;
}
} // namespace voxeltet
