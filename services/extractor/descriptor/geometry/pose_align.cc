#include "services/extractor/descriptor/geometry/pose_align.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

namespace radish {
namespace {

// Relative tolerances of the tie-breaking rules (see the header). Both sit
// far above rounding noise (~1e-15) and far below real shape differences.
constexpr double kEigenvalueTolerance = 1e-9;
constexpr double kMomentTolerance = 1e-9;

Mat3 Zero() {
  Mat3 m;
  for (auto& row : m.m) {
    for (double& x : row) x = 0;
  }
  return m;
}

void AddOuter(const Vec3& a, double w, Mat3& m) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m.m[i][j] += w * a[i] * a[j];
  }
}

void Scale(double s, Mat3& m) {
  for (auto& row : m.m) {
    for (double& x : row) x *= s;
  }
}

// h3(a, b, c): the sum of all monomials of degree 3 in a, b, c.
double H3(double a, double b, double c) {
  return a * a * a + b * b * b + c * c * c + a * a * (b + c) + b * b * (a + c) +
         c * c * (a + b) + a * b * c;
}

// ∫_S (axis · p)³ dA, and the same sum with absolute projections (a bound of
// its magnitude, hence the scale of its rounding noise).
void ThirdMomentAndScale(const Mesh& mesh, const Vec3& axis, double* moment,
                         double* scale) {
  double m = 0, s = 0;
  for (const Triangle& t : mesh.triangles) {
    const double a = TriangleArea(mesh, t);
    if (a == 0) continue;
    const double u0 = Dot(axis, mesh.vertices[t[0]]);
    const double u1 = Dot(axis, mesh.vertices[t[1]]);
    const double u2 = Dot(axis, mesh.vertices[t[2]]);
    m += a / 10 * H3(u0, u1, u2);
    s += a / 10 * H3(std::abs(u0), std::abs(u1), std::abs(u2));
  }
  *moment = m;
  *scale = s;
}

// Index of the largest-magnitude component, lowest on a tie.
int DominantComponent(const Vec3& v) {
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(v[i]) > std::abs(v[k])) k = i;
  }
  return k;
}

// Unit vector in the plane orthogonal to unit n: the projection of the world
// axis least aligned with n (lowest index on a tie).
Vec3 CanonicalInPlane(const Vec3& n) {
  int k = 0;
  for (int i = 1; i < 3; ++i) {
    if (std::abs(n[i]) < std::abs(n[k])) k = i;
  }
  Vec3 e;
  e[k] = 1;
  return Normalized(e - n[k] * n);
}

// The axis, flipped if needed so that the third moment along it is positive,
// or, when that moment is indistinguishable from 0, so that its dominant
// component is positive.
Vec3 Orient(const Mesh& mesh, const Vec3& axis) {
  double moment, scale;
  ThirdMomentAndScale(mesh, axis, &moment, &scale);
  const bool flip = std::abs(moment) > kMomentTolerance * scale
                        ? moment < 0
                        : axis[DominantComponent(axis)] < 0;
  return flip ? -1.0 * axis : axis;
}

Mat3 AlignCovariance(const Mesh& mesh, const Mat3& covariance) {
  Eigen::Matrix3d cov;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) cov(i, j) = covariance.m[i][j];
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(cov);
  // Eigen sorts eigenvalues ascending; eigenvectors are the columns.
  const Eigen::Vector3d& lambda = solver.eigenvalues();
  const Eigen::Matrix3d& vectors = solver.eigenvectors();
  auto column = [&](int j) {
    return Normalized(Vec3{vectors(0, j), vectors(1, j), vectors(2, j)});
  };
  const double tolerance =
      kEigenvalueTolerance * std::max(std::abs(lambda(2)), std::abs(lambda(0)));
  const bool top_tie = lambda(2) - lambda(1) <= tolerance;
  const bool bottom_tie = lambda(1) - lambda(0) <= tolerance;
  Vec3 x, y;
  if (top_tie && bottom_tie) {
    x = {1, 0, 0};
    y = {0, 1, 0};
  } else if (top_tie) {
    const Vec3 n = column(0);
    x = CanonicalInPlane(n);
    y = Cross(n, x);
  } else if (bottom_tie) {
    x = column(2);
    y = CanonicalInPlane(x);
  } else {
    x = column(2);
    y = column(1);
  }
  // Re-orthonormalise so that the result is a rotation to rounding.
  y = Normalized(y - Dot(x, y) * x);
  x = Orient(mesh, x);
  y = Orient(mesh, y);
  return Mat3::FromRows(x, y, Cross(x, y));
}

}  // namespace

Mat3 VertexCovariance(const Mesh& mesh) {
  Mat3 cov = Zero();
  const std::vector<uint32_t> used = ReferencedVertices(mesh);
  if (used.empty()) return cov;
  Vec3 mean;
  for (uint32_t v : used) mean += mesh.vertices[v];
  mean = (1.0 / used.size()) * mean;
  for (uint32_t v : used) AddOuter(mesh.vertices[v] - mean, 1, cov);
  Scale(1.0 / used.size(), cov);
  return cov;
}

Mat3 SurfaceCovariance(const Mesh& mesh) {
  Mat3 cov = Zero();
  double area = 0;
  Vec3 first_moment;
  for (const Triangle& t : mesh.triangles) {
    const double a = TriangleArea(mesh, t);
    area += a;
    first_moment += (a / 3) * (mesh.vertices[t[0]] + mesh.vertices[t[1]] +
                               mesh.vertices[t[2]]);
  }
  if (!(area > 0)) return cov;
  const Vec3 centroid = (1.0 / area) * first_moment;
  // Integrating about the centroid directly (vertices shifted by it) avoids
  // the cancellation of E[p pᵀ] - m mᵀ.
  for (const Triangle& t : mesh.triangles) {
    const double a = TriangleArea(mesh, t);
    if (a == 0) continue;
    const Vec3 p = mesh.vertices[t[0]] - centroid;
    const Vec3 q = mesh.vertices[t[1]] - centroid;
    const Vec3 r = mesh.vertices[t[2]] - centroid;
    const double w = a / 12;
    AddOuter(p, w, cov);
    AddOuter(q, w, cov);
    AddOuter(r, w, cov);
    AddOuter(p + q + r, w, cov);
  }
  Scale(1 / area, cov);
  return cov;
}

double SurfaceThirdMoment(const Mesh& mesh, const Vec3& axis) {
  double moment, scale;
  ThirdMomentAndScale(mesh, axis, &moment, &scale);
  return moment;
}

Mat3 ComputeAlignment(const Mesh& mesh, Alignment alignment) {
  switch (alignment) {
    case Alignment::kNone:
      return Mat3::Identity();
    case Alignment::kPca:
      return AlignCovariance(mesh, VertexCovariance(mesh));
    case Alignment::kCpca:
      return AlignCovariance(mesh, SurfaceCovariance(mesh));
  }
  return Mat3::Identity();
}

}  // namespace radish
