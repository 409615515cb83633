// The rank of a tet under one quality measure: a strictly increasing function of the measure
// of Common/TetQuality.h (-cos of the minimal dihedral angle, so no acos; the ratios
// themselves), computing only what the measure needs. The flip loop and the smoother only
// compare qualities and evaluate millions of candidate tets: this is their inner kernel.
#pragma once

#include "Common/TetMesh.h"
#include "Common/TetQuality.h"
#include "Flips/TetTopology.h"

#include <algorithm>
#include <cmath>

namespace voxeltet
{
/// Rank of inverted or flat tets: below every valid tet for every measure.
constexpr double InvalidRank = -2.0;

/// The rank of a value of the measure (degrees for MinDihedral).
inline double RankOf(QualityMeasure measure, double value)
{
  return measure == QualityMeasure::MinDihedral
           ? -std::cos(std::clamp(value, 0.0, 180.0) * 0.017453292519943295)
           : value;
}

/// The value of the measure of a rank (RankOf's inverse).
inline double ValueOfRank(QualityMeasure measure, double rank)
{
  return measure == QualityMeasure::MinDihedral
           ? std::acos(std::clamp(-rank, -1.0, 1.0)) * 57.29577951308232
           : rank;
}

inline double QualityRank(QualityMeasure measure,
  const Vec3& a,
  const Vec3& b,
  const Vec3& c,
  const Vec3& d)
{
  const Vec3* p[4] = { &a, &b, &c, &d };
  const double u[3] = { b[0] - a[0], b[1] - a[1], b[2] - a[2] };
  const double v[3] = { c[0] - a[0], c[1] - a[1], c[2] - a[2] };
  const double w[3] = { d[0] - a[0], d[1] - a[1], d[2] - a[2] };
  const double vw[3] = {
    v[1] * w[2] - v[2] * w[1], v[2] * w[0] - v[0] * w[2], v[0] * w[1] - v[1] * w[0]
  };
  const double volume6 = u[0] * vw[0] + u[1] * vw[1] + u[2] * vw[2];
  if (!(volume6 > 0))
  {
    return InvalidRank;
  }
  if (measure == QualityMeasure::MeanRatio)
  {
    double sumL2 = 0;
    for (const auto& e : TetEdges)
    {
      for (int k = 0; k < 3; ++k)
      {
        const double l = (*p[e[1]])[k] - (*p[e[0]])[k];
        sumL2 += l * l;
      }
    }
    return 12.0 * std::cbrt(0.25 * volume6 * volume6) / sumL2; // (3V)^(2/3) = (V6/2)^(2/3)
  }
  // Outward face normals (face f opposite vertex f); norms are twice the face areas.
  double n[4][3], len[4];
  for (int f = 0; f < 4; ++f)
  {
    const Vec3& x = *p[TetFaces[f][0]];
    const Vec3& y = *p[TetFaces[f][1]];
    const Vec3& z = *p[TetFaces[f][2]];
    const double e1[3] = { y[0] - x[0], y[1] - x[1], y[2] - x[2] };
    const double e2[3] = { z[0] - x[0], z[1] - x[1], z[2] - x[2] };
    n[f][0] = e1[1] * e2[2] - e1[2] * e2[1];
    n[f][1] = e1[2] * e2[0] - e1[0] * e2[2];
    n[f][2] = e1[0] * e2[1] - e1[1] * e2[0];
    len[f] = std::sqrt(n[f][0] * n[f][0] + n[f][1] * n[f][1] + n[f][2] * n[f][2]);
  }
  if (measure == QualityMeasure::MinDihedral)
  {
    // The smallest dihedral angle has the largest cosine -n_k.n_l / (|n_k||n_l|).
    double maxCosine = -1.0;
    for (int k = 0; k < 4; ++k)
    {
      for (int l = k + 1; l < 4; ++l)
      {
        const double dot = n[k][0] * n[l][0] + n[k][1] * n[l][1] + n[k][2] * n[l][2];
        maxCosine = std::max(maxCosine, -dot / (len[k] * len[l]));
      }
    }
    return -maxCosine;
  }
  // Radius ratio 3 r_in / R: r_in = 3V / area, R = |num| / (12 V).
  const double wu[3] = {
    w[1] * u[2] - w[2] * u[1], w[2] * u[0] - w[0] * u[2], w[0] * u[1] - w[1] * u[0]
  };
  const double uv[3] = {
    u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]
  };
  const double uu = u[0] * u[0] + u[1] * u[1] + u[2] * u[2];
  const double vv = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  const double ww = w[0] * w[0] + w[1] * w[1] + w[2] * w[2];
  double num2 = 0;
  for (int k = 0; k < 3; ++k)
  {
    const double x = uu * vw[k] + vv * wu[k] + ww * uv[k];
    num2 += x * x;
  }
  const double volume = volume6 / 6.0;
  const double inR = 3.0 * volume / (0.5 * (len[0] + len[1] + len[2] + len[3]));
  const double circumR = std::sqrt(num2) / (12.0 * volume);
  return 3.0 * inR / circumR;
}

/// The rank of tet t of topo with its vertex v at p (v = -1: as it is).
inline double RankWith(const TetTopology& topo, QualityMeasure measure, int t, int v, const Vec3& p)
{
  const auto& tet = topo.Tet(t);
  const Vec3* q[4];
  for (int i = 0; i < 4; ++i)
  {
    q[i] = tet[i] == v ? &p : &topo.Point(tet[i]);
  }
  return QualityRank(measure, *q[0], *q[1], *q[2], *q[3]);
}
} // namespace voxeltet
