#include "services/extractor/descriptor/geometry/pose_align.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

using testing::AsymmetricBlob;
using testing::Box;
using testing::Icosphere;
using testing::RandomRotation;

// Aligned vertices of rotated copies agree to this. The blob's eigenvalue
// gaps are O(1), so eigenvectors carry ~1e-15 error; 1e-9 leaves room for
// compilers and libm while still catching any wrong axis or sign.
constexpr double kInvariance = 1e-9;

// A degree-3-exact quadrature rule on triangles (Strang-Fix: the centroid
// with weight -27/48, three points at barycentric (3/5, 1/5, 1/5) with 25/48),
// independent of the closed forms the code uses.
template <typename F>
double Integrate(const Mesh& mesh, F f) {
  double sum = 0;
  for (const Triangle& t : mesh.triangles) {
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]],
               &c = mesh.vertices[t[2]];
    const double area = TriangleArea(mesh, t);
    const Vec3 centroid = (1.0 / 3) * (a + b + c);
    double s = -27.0 / 48 * f(centroid);
    s += 25.0 / 48 * f(0.6 * a + 0.2 * b + 0.2 * c);
    s += 25.0 / 48 * f(0.2 * a + 0.6 * b + 0.2 * c);
    s += 25.0 / 48 * f(0.2 * a + 0.2 * b + 0.6 * c);
    sum += area * s;
  }
  return sum;
}

double QuadratureThirdMoment(const Mesh& mesh, const Vec3& axis) {
  return Integrate(mesh, [&](const Vec3& p) {
    const double u = Dot(axis, p);
    return u * u * u;
  });
}

// Surface covariance about the surface centroid, by quadrature.
Mat3 QuadratureSurfaceCovariance(const Mesh& mesh) {
  const double area = Integrate(mesh, [](const Vec3&) { return 1.0; });
  Vec3 m;
  for (int i = 0; i < 3; ++i) {
    m[i] = Integrate(mesh, [&](const Vec3& p) { return p[i]; }) / area;
  }
  Mat3 c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      c.m[i][j] = Integrate(mesh,
                            [&](const Vec3& p) {
                              return (p[i] - m[i]) * (p[j] - m[j]);
                            }) /
                  area;
    }
  }
  return c;
}

Mat3 AllVertexCovariance(const Mesh& mesh) {
  Vec3 m;
  for (const Vec3& v : mesh.vertices) m += v;
  m = (1.0 / mesh.vertices.size()) * m;
  Mat3 c;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      c.m[i][j] = 0;
      for (const Vec3& v : mesh.vertices)
        c.m[i][j] += (v[i] - m[i]) * (v[j] - m[j]);
      c.m[i][j] /= mesh.vertices.size();
    }
  }
  return c;
}

Mesh Transformed(Mesh mesh, const Mat3& r) {
  Rotate(r, mesh);
  return mesh;
}

Mesh Shifted(Mesh mesh, const Vec3& d) {
  for (Vec3& v : mesh.vertices) v += d;
  return mesh;
}

double MaxAbsDifference(const Mat3& a, const Mat3& b) {
  double d = 0;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j)
      d = std::max(d, std::abs(a.m[i][j] - b.m[i][j]));
  }
  return d;
}

Mat3 Transpose(const Mat3& a) {
  Mat3 t;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) t.m[i][j] = a.m[j][i];
  }
  return t;
}

void ExpectProperRotation(const Mat3& r, const std::string& label) {
  EXPECT_LE(MaxAbsDifference(r * Transpose(r), Mat3::Identity()), 1e-12)
      << label;
  const double det = Dot(r.Row(0), Cross(r.Row(1), r.Row(2)));
  EXPECT_NEAR(det, 1, 1e-12) << label;
}

// Each triangle into 4 by its edge midpoints (same surface).
Mesh SplitInFour(const Mesh& mesh) {
  Mesh out;
  out.vertices = mesh.vertices;
  for (const Triangle& t : mesh.triangles) {
    const uint32_t base = static_cast<uint32_t>(out.vertices.size());
    const Vec3 &a = mesh.vertices[t[0]], &b = mesh.vertices[t[1]],
               &c = mesh.vertices[t[2]];
    out.vertices.push_back(0.5 * (a + b));
    out.vertices.push_back(0.5 * (b + c));
    out.vertices.push_back(0.5 * (c + a));
    out.triangles.push_back({t[0], base, base + 2});
    out.triangles.push_back({t[1], base + 1, base});
    out.triangles.push_back({t[2], base + 2, base + 1});
    out.triangles.push_back({base, base + 1, base + 2});
  }
  return out;
}

// Every other triangle into 3 by its centroid: same surface, but vertices
// crowd where triangles were split, which is what pca sees.
Mesh SplitSomeAtCentroid(const Mesh& mesh) {
  Mesh out;
  out.vertices = mesh.vertices;
  for (size_t k = 0; k < mesh.triangles.size(); ++k) {
    const Triangle& t = mesh.triangles[k];
    if (k % 2) {
      out.triangles.push_back(t);
      continue;
    }
    const uint32_t m = static_cast<uint32_t>(out.vertices.size());
    out.vertices.push_back(
        (1.0 / 3) *
        (mesh.vertices[t[0]] + mesh.vertices[t[1]] + mesh.vertices[t[2]]));
    out.triangles.push_back({t[0], t[1], m});
    out.triangles.push_back({t[1], t[2], m});
    out.triangles.push_back({t[2], t[0], m});
  }
  return out;
}

// The blob, off the origin so that both third moments are far from zero.
Mesh Blob() { return Shifted(AsymmetricBlob(3), {0.1, -0.05, 0.2}); }

TEST(PoseAlign, NamesRoundTrip) {
  for (Alignment a : {Alignment::kNone, Alignment::kPca, Alignment::kCpca}) {
    Alignment parsed = Alignment::kNone;
    ASSERT_TRUE(ParseAlignment(AlignmentName(a), &parsed));
    EXPECT_EQ(parsed, a);
  }
  EXPECT_EQ(AlignmentName(Alignment::kCpca), "cpca");
  Alignment unchanged = Alignment::kPca;
  EXPECT_FALSE(ParseAlignment("PCA", &unchanged));
  EXPECT_FALSE(ParseAlignment("", &unchanged));
  EXPECT_FALSE(ParseAlignment("cpca ", &unchanged));
  EXPECT_EQ(unchanged, Alignment::kPca);
}

TEST(PoseAlign, ClosedFormsMatchQuadrature) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const Mesh mesh = Transformed(Blob(), RandomRotation(seed));
    const Mat3 expected = QuadratureSurfaceCovariance(mesh);
    EXPECT_LE(MaxAbsDifference(SurfaceCovariance(mesh), expected), 1e-13);
    EXPECT_LE(
        MaxAbsDifference(VertexCovariance(mesh), AllVertexCovariance(mesh)),
        1e-13);
    for (const Vec3& axis :
         {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Normalized(Vec3{0.3, -0.5, 0.8})}) {
      const double moment = QuadratureThirdMoment(mesh, axis);
      EXPECT_NEAR(SurfaceThirdMoment(mesh, axis), moment,
                  1e-12 * std::abs(moment));
    }
  }
}

TEST(PoseAlign, NoneIsIdentity) {
  const Mat3 r = ComputeAlignment(Transformed(Blob(), RandomRotation(3)),
                                  Alignment::kNone);
  EXPECT_EQ(MaxAbsDifference(r, Mat3::Identity()), 0);
}

TEST(PoseAlign, ResultIsAProperRotation) {
  Mesh single;
  single.vertices = {{0, 0, 0}, {1, 0.2, 0}, {0.3, 1, 0.1}};
  single.triangles = {{0, 1, 2}};
  Mesh degenerate;  // Zero area, one referenced point.
  degenerate.vertices = {{0.5, 0.5, 0.5}};
  degenerate.triangles = {{0, 0, 0}};
  const std::vector<std::pair<std::string, Mesh>> meshes = {
      {"blob", Blob()},
      {"rotated blob", Transformed(Blob(), RandomRotation(11))},
      {"box",
       Transformed(Box({1, 0.6, 0.3}, {0.2, 0.1, 0}), RandomRotation(5))},
      {"torus", testing::Torus(1, 0.3, 24, 12)},
      {"sphere", Icosphere(2)},
      {"single triangle", single},
      {"degenerate", degenerate},
      {"empty", Mesh{}}};
  for (const auto& [name, mesh] : meshes) {
    for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
      ExpectProperRotation(ComputeAlignment(mesh, a),
                           name + " " + std::string(AlignmentName(a)));
    }
  }
}

TEST(PoseAlign, AlignedCovarianceIsDiagonalAndDescending) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    const Mesh mesh = Transformed(Blob(), RandomRotation(seed));
    for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
      const Mesh aligned = Transformed(mesh, ComputeAlignment(mesh, a));
      const Mat3 c = a == Alignment::kPca
                         ? AllVertexCovariance(aligned)
                         : QuadratureSurfaceCovariance(aligned);
      const double trace = c.m[0][0] + c.m[1][1] + c.m[2][2];
      EXPECT_LE(std::abs(c.m[0][1]), 1e-12 * trace);
      EXPECT_LE(std::abs(c.m[0][2]), 1e-12 * trace);
      EXPECT_LE(std::abs(c.m[1][2]), 1e-12 * trace);
      EXPECT_GT(c.m[0][0], c.m[1][1]);
      EXPECT_GT(c.m[1][1], c.m[2][2]);
    }
  }
}

TEST(PoseAlign, InvariantToRotation) {
  const Mesh blob = Blob();
  for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
    const Mesh reference = Transformed(blob, ComputeAlignment(blob, a));
    for (uint64_t seed = 1; seed <= 20; ++seed) {
      const Mesh rotated = Transformed(blob, RandomRotation(seed));
      const Mesh aligned = Transformed(rotated, ComputeAlignment(rotated, a));
      double diff = 0;
      for (size_t i = 0; i < blob.vertices.size(); ++i) {
        diff =
            std::max(diff, Norm(aligned.vertices[i] - reference.vertices[i]));
      }
      EXPECT_LE(diff, kInvariance) << AlignmentName(a) << " seed " << seed;
    }
  }
}

TEST(PoseAlign, ThirdMomentsAlongXAndYArePositive) {
  for (uint64_t seed = 0; seed < 10; ++seed) {
    const Mesh mesh = Transformed(Blob(), RandomRotation(seed));
    for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
      const Mat3 r = ComputeAlignment(mesh, a);
      const Mesh aligned = Transformed(mesh, r);
      // Far from zero for this shape, so the moment rule (not the fallback)
      // chose both signs.
      EXPECT_GT(QuadratureThirdMoment(aligned, {1, 0, 0}), 1e-3) << seed;
      EXPECT_GT(QuadratureThirdMoment(aligned, {0, 1, 0}), 1e-3) << seed;
      EXPECT_LE(Norm(r.Row(2) - Cross(r.Row(0), r.Row(1))), 1e-15);
    }
  }
}

TEST(PoseAlign, IsDeterministic) {
  for (const Mesh& mesh :
       {Transformed(Blob(), RandomRotation(4)),
        Transformed(Box({1, 1, 1}), RandomRotation(4)), Icosphere(3)}) {
    for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
      const Mat3 first = ComputeAlignment(mesh, a);
      const Mat3 second = ComputeAlignment(mesh, a);
      EXPECT_EQ(std::memcmp(&first, &second, sizeof(Mat3)), 0);
    }
  }
}

TEST(PoseAlign, EqualEigenvaluesGiveTheWorldFrame) {
  // Cube and icosphere have isotropic covariances and zero third moments:
  // the documented rule gives the world axes, even after a rotation.
  const std::vector<std::pair<std::string, Mesh>> meshes = {
      {"cube", Box({1, 1, 1})},
      {"rotated cube", Transformed(Box({1, 1, 1}), RandomRotation(8))},
      {"icosphere", Icosphere(3)},
      {"rotated icosphere", Transformed(Icosphere(3), RandomRotation(9))}};
  for (const auto& [name, mesh] : meshes) {
    for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
      const Mat3 r = ComputeAlignment(mesh, a);
      ExpectProperRotation(r, name);
      EXPECT_LE(MaxAbsDifference(r, Mat3::Identity()), 1e-12)
          << name << " " << AlignmentName(a);
    }
  }
}

TEST(PoseAlign, TwoEqualEigenvaluesUseTheCanonicalPlaneAxis) {
  for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
    // Elongated along z, x and y tied: x = z axis (the distinct one), y =
    // the world axis least aligned with it (x, lowest index), z = x × y.
    EXPECT_LE(MaxAbsDifference(ComputeAlignment(Box({1, 1, 2}), a),
                               Mat3::FromRows({0, 0, 1}, {1, 0, 0}, {0, 1, 0})),
              1e-12);
    // Flat in z, x and y tied: z is the distinct axis, x the world x.
    EXPECT_LE(
        MaxAbsDifference(ComputeAlignment(Box({2, 2, 1}), a), Mat3::Identity()),
        1e-12);
    // Turned about z (a square section keeps x and y tied): the rule, not
    // the solver's choice within the tied plane, picks the axes.
    const double c = std::cos(0.5), s = std::sin(0.5);
    const Mat3 about_z = Mat3::FromRows({c, -s, 0}, {s, c, 0}, {0, 0, 1});
    EXPECT_LE(MaxAbsDifference(
                  ComputeAlignment(Transformed(Box({1, 1, 2}), about_z), a),
                  Mat3::FromRows({0, 0, 1}, {1, 0, 0}, {0, 1, 0})),
              1e-12);
    EXPECT_LE(MaxAbsDifference(
                  ComputeAlignment(Transformed(Box({2, 2, 1}), about_z), a),
                  Mat3::Identity()),
              1e-12);
    // Tied plane in a general position: the in-plane axis is the projection
    // of the world axis least aligned with the distinct axis n.
    for (uint64_t seed = 30; seed < 40; ++seed) {
      const Mat3 q = RandomRotation(seed);
      const Vec3 n = q * Vec3{0, 0, 1};
      int k = 0;
      for (int i = 1; i < 3; ++i) {
        if (std::abs(n[i]) < std::abs(n[k])) k = i;
      }
      Vec3 e;
      e[k] = 1;
      const Vec3 in_plane = Normalized(e - n[k] * n);
      const Mat3 flat = ComputeAlignment(Transformed(Box({2, 2, 1}), q), a);
      EXPECT_NEAR(std::abs(Dot(flat.Row(0), in_plane)), 1, 1e-9) << seed;
      EXPECT_NEAR(std::abs(Dot(flat.Row(2), n)), 1, 1e-9) << seed;
      const Mat3 tall = ComputeAlignment(Transformed(Box({1, 1, 2}), q), a);
      EXPECT_NEAR(std::abs(Dot(tall.Row(0), n)), 1, 1e-9) << seed;
      EXPECT_NEAR(std::abs(Dot(tall.Row(1), in_plane)), 1, 1e-9) << seed;
    }
    // Rotated: the distinct axis is still found, and the rest is
    // deterministic and proper.
    const Mat3 q = RandomRotation(21);
    const Mesh rotated = Transformed(Box({2, 1, 1}), q);
    const Mat3 r = ComputeAlignment(rotated, a);
    ExpectProperRotation(r, "rotated box");
    EXPECT_NEAR(std::abs(Dot(r.Row(0), q * Vec3{1, 0, 0})), 1, 1e-12);
    const Mat3 again = ComputeAlignment(rotated, a);
    EXPECT_EQ(std::memcmp(&r, &again, sizeof(Mat3)), 0);
  }
}

TEST(PoseAlign, ZeroThirdMomentUsesTheCanonicalSign) {
  // A centred box has distinct eigenvalues but zero third moments: each axis
  // gets its largest component positive, whatever sign the solver returned.
  for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
    EXPECT_LE(
        MaxAbsDifference(ComputeAlignment(Box({3, 2, 1}), a), Mat3::Identity()),
        1e-12);
    for (uint64_t seed = 0; seed < 10; ++seed) {
      const Mat3 q = RandomRotation(seed);
      const Mat3 r = ComputeAlignment(Transformed(Box({3, 2, 1}), q), a);
      for (int axis = 0; axis < 2; ++axis) {
        const Vec3 row = r.Row(axis);
        Vec3 world;
        world[axis] = 1;
        EXPECT_NEAR(std::abs(Dot(row, q * world)), 1, 1e-12);
        const double dominant =
            std::max({std::abs(row.x), std::abs(row.y), std::abs(row.z)});
        EXPECT_TRUE(row.x == dominant || row.y == dominant || row.z == dominant)
            << "seed " << seed << " axis " << axis;
      }
    }
    EXPECT_LE(MaxAbsDifference(ComputeAlignment(Box({1, 3, 2}), a),
                               Mat3::FromRows({0, 1, 0}, {0, 0, 1}, {1, 0, 0})),
              1e-12);
  }
}

TEST(PoseAlign, CpcaIgnoresRetriangulation) {
  const std::vector<std::pair<std::string, Mesh>> meshes = {
      {"box",
       Transformed(Box({1, 0.6, 0.3}, {0.3, -0.2, 0.1}), RandomRotation(13))},
      {"blob", Transformed(Blob(), RandomRotation(14))}};
  for (const auto& [name, mesh] : meshes) {
    const Mat3 r = ComputeAlignment(mesh, Alignment::kCpca);
    EXPECT_LE(MaxAbsDifference(
                  ComputeAlignment(SplitInFour(mesh), Alignment::kCpca), r),
              1e-10)
        << name;
    EXPECT_LE(
        MaxAbsDifference(
            ComputeAlignment(SplitSomeAtCentroid(mesh), Alignment::kCpca), r),
        1e-10)
        << name;
  }
  // pca is not invariant, which is what makes the check above meaningful.
  const Mesh& box = meshes[0].second;
  EXPECT_GT(MaxAbsDifference(
                ComputeAlignment(SplitSomeAtCentroid(box), Alignment::kPca),
                ComputeAlignment(box, Alignment::kPca)),
            1e-3);
}

TEST(PoseAlign, UnreferencedVerticesAreIgnored) {
  const Mesh mesh = Transformed(Blob(), RandomRotation(6));
  Mesh extra = mesh;
  extra.vertices.push_back({50, -40, 30});
  for (Alignment a : {Alignment::kPca, Alignment::kCpca}) {
    const Mat3 r = ComputeAlignment(mesh, a);
    const Mat3 s = ComputeAlignment(extra, a);
    EXPECT_EQ(std::memcmp(&r, &s, sizeof(Mat3)), 0) << AlignmentName(a);
  }
}

}  // namespace
}  // namespace radish
