// Spherical-harmonic shell energies (geometry/harmonic_shells.h): the
// harmonics against std::sph_legendre, the energies against a slow reference,
// and their invariance to rotation, reflection, scale and translation.
#include "services/extractor/descriptor/geometry/harmonic_shells.h"

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstdint>
#include <numbers>
#include <random>
#include <vector>

#include "gtest/gtest.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

constexpr double kPi = std::numbers::pi;

Vec3 RandomUnit(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0, 1);
  for (;;) {
    const Vec3 v{n(rng), n(rng), n(rng)};
    if (Norm(v) > 1e-3) return Normalized(v);
  }
}

// conj(Y_lm(theta, phi)) = sph_legendre(l, m, theta) * e^{-i m phi}: the
// C++17 special function includes the normalisation and Condon-Shortley
// phase. theta by atan2, which keeps its precision near the poles.
std::complex<double> ConjY(int l, int m, const Vec3& u) {
  const double theta = std::atan2(std::hypot(u.x, u.y), u.z);
  const double phi = std::atan2(u.y, u.x);
  return std::sph_legendre(l, m, theta) * std::polar(1.0, -m * phi);
}

Mesh Transformed(const Mesh& mesh, const Mat3& r, double scale = 1,
                 const Vec3& shift = {}) {
  Mesh out = mesh;
  for (Vec3& v : out.vertices) v = scale * (r * v) + shift;
  return out;
}

// Each pair: |a - b| <= rel * |b| + abs_floor.
void ExpectClose(const std::vector<float>& a, const std::vector<float>& b,
                 double rel, double abs_floor, const char* what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_LE(std::fabs(double(a[k]) - b[k]), rel * std::fabs(b[k]) + abs_floor)
        << what << " value " << k << ": " << a[k] << " vs " << b[k];
  }
}

double L1(const std::vector<float>& a, const std::vector<float>& b) {
  double d = 0;
  for (size_t k = 0; k < a.size(); ++k) d += std::fabs(double(a[k]) - b[k]);
  return d;
}

// A triangle soup of irregular tetrahedra (an asymmetric, non-convex shape
// with no equal triangle areas).
Mesh Tetrahedra(uint64_t seed, int count) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  Mesh m;
  for (int t = 0; t < count; ++t) {
    const Vec3 c{1.5 * u(rng), u(rng), 0.5 * u(rng)};
    const uint32_t base = static_cast<uint32_t>(m.vertices.size());
    for (int k = 0; k < 4; ++k) {
      m.vertices.push_back(c + 0.4 * Vec3{u(rng), u(rng), u(rng)});
    }
    m.triangles.push_back({base, base + 1, base + 2});
    m.triangles.push_back({base, base + 1, base + 3});
    m.triangles.push_back({base, base + 2, base + 3});
    m.triangles.push_back({base + 1, base + 2, base + 3});
  }
  return m;
}

// The energies computed the slow way from the same samples: every m from -l
// to l by std::sph_legendre, the shells as documented in the header.
std::vector<double> SlowEnergies(const Mesh& mesh,
                                 const HarmonicShellParams& params) {
  const std::vector<Vec3> samples = AreaSamples(mesh, params.samples);
  const double n = static_cast<double>(samples.size());
  Vec3 centre;
  for (const Vec3& p : samples) centre += p;
  centre = (1 / n) * centre;
  double sq = 0;
  for (const Vec3& p : samples) sq += SquaredNorm(p - centre);
  const double width = 2 * std::sqrt(sq / n) / params.shells;
  const int bands = params.bands;
  std::vector<std::complex<double>> c(static_cast<size_t>(params.shells) *
                                      bands * (2 * bands + 1));
  auto at = [&](int s, int l, int m) -> std::complex<double>& {
    return c[(static_cast<size_t>(s) * bands + l) * (2 * bands + 1) + m +
             bands];
  };
  for (const Vec3& p : samples) {
    const Vec3 d = p - centre;
    const double r = Norm(d);
    const Vec3 u = (1 / r) * d;
    const double t = std::clamp(r / width - 0.5, 0.0, params.shells - 1.0);
    const int s0 = static_cast<int>(std::floor(t));
    const double f = t - s0;
    for (int l = 0; l < bands; ++l) {
      for (int m = -l; m <= l; ++m) {
        // conj(Y_l,-m) = (-1)^m Y_lm = (-1)^m conj(conj(Y_lm)).
        const std::complex<double> y =
            m >= 0 ? ConjY(l, m, u)
                   : (m % 2 == 0 ? 1.0 : -1.0) * std::conj(ConjY(l, -m, u));
        at(s0, l, m) += (1 - f) / n * y;
        if (s0 + 1 < params.shells) at(s0 + 1, l, m) += f / n * y;
      }
    }
  }
  std::vector<double> e;
  for (int s = 0; s < params.shells; ++s) {
    for (int l = 0; l < bands; ++l) {
      double sum = 0;
      for (int m = -l; m <= l; ++m) sum += std::norm(at(s, l, m));
      e.push_back(std::sqrt(sum));
    }
  }
  return e;
}

TEST(AddHarmonics, MatchesStdSphLegendre) {
  constexpr int kBands = 16;
  constexpr int kPacked = kBands * (kBands + 1) / 2;
  std::mt19937_64 rng(7);
  std::vector<Vec3> directions = {{0, 0, 1},        {0, 0, -1}, {1, 0, 0},
                                  {0, 1, 0},        {-1, 0, 0}, {0, -1, 0},
                                  {1e-4, -2e-4, -1}};
  // Near a pole (std::sph_legendre works from cos(theta), which loses
  // sin(theta) much closer than this).
  directions.back() = Normalized(directions.back());
  for (int i = 0; i < 500; ++i) directions.push_back(RandomUnit(rng));
  for (const Vec3& u : directions) {
    const double weight = 0.37;
    // Two guard pairs past the end: bands limits what is written.
    std::vector<double> out(2 * kPacked + 4, 0.0);
    AddHarmonics(u, weight, kBands, out.data());
    for (int l = 0; l < kBands; ++l) {
      for (int m = 0; m <= l; ++m) {
        const std::complex<double> want = weight * ConjY(l, m, u);
        const int k = 2 * (l * (l + 1) / 2 + m);
        ASSERT_NEAR(out[k], want.real(), 1e-10)
            << "l " << l << " m " << m << " u " << u.x << "," << u.y << ","
            << u.z;
        ASSERT_NEAR(out[k + 1], want.imag(), 1e-10)
            << "l " << l << " m " << m << " u " << u.x << "," << u.y << ","
            << u.z;
      }
    }
    for (int k = 2 * kPacked; k < 2 * kPacked + 4; ++k) EXPECT_EQ(out[k], 0);
  }
}

TEST(AddHarmonics, Accumulates) {
  const Vec3 a = Normalized(Vec3{0.3, -0.5, 0.8});
  const Vec3 b = Normalized(Vec3{-0.9, 0.1, -0.2});
  constexpr int kBands = 8;
  std::vector<double> both(kBands * (kBands + 1), 0.0);
  std::vector<double> only_a(both.size(), 0.0), only_b(both.size(), 0.0);
  AddHarmonics(a, 0.25, kBands, both.data());
  AddHarmonics(b, 2.0, kBands, both.data());
  AddHarmonics(a, 0.25, kBands, only_a.data());
  AddHarmonics(b, 2.0, kBands, only_b.data());
  for (size_t k = 0; k < both.size(); ++k) {
    EXPECT_NEAR(both[k], only_a[k] + only_b[k], 1e-14) << k;
  }
  // Band 0 is weight / sqrt(4 pi) whatever the direction, with no imaginary
  // part.
  EXPECT_NEAR(only_b[0], 2.0 / std::sqrt(4 * kPi), 1e-15);
  EXPECT_EQ(only_b[1], 0.0);
}

TEST(AreaSamples, ExactCountAllOnTheSurface) {
  const Mesh meshes[] = {testing::AsymmetricBlob(2), Tetrahedra(3, 20),
                         testing::Box({1, 0.5, 0.2})};
  for (const Mesh& mesh : meshes) {
    // Fewer samples than triangles, odd counts and many.
    for (int samples : {16, 97, 1000, 4096}) {
      const std::vector<Vec3> points = AreaSamples(mesh, samples);
      ASSERT_EQ(points.size(), static_cast<size_t>(samples));
      for (const Vec3& p : points) {
        bool inside = false;
        for (const Triangle& t : mesh.triangles) {
          const Vec3& a = mesh.vertices[t[0]];
          const Vec3 e1 = mesh.vertices[t[1]] - a;
          const Vec3 e2 = mesh.vertices[t[2]] - a;
          const Vec3 n = Cross(e1, e2);
          const double nn = SquaredNorm(n);
          if (!(nn > 0)) continue;
          const Vec3 d = p - a;
          // Distance from the plane, then barycentric coordinates.
          if (std::fabs(Dot(d, n)) / std::sqrt(nn) > 1e-9) continue;
          const double v = Dot(Cross(d, e2), n) / nn;
          const double w = Dot(Cross(e1, d), n) / nn;
          if (v >= -1e-9 && w >= -1e-9 && v + w <= 1 + 1e-9) {
            inside = true;
            break;
          }
        }
        ASSERT_TRUE(inside) << p.x << "," << p.y << "," << p.z;
      }
    }
  }
}

TEST(AreaSamples, ProportionalToArea) {
  // Two disjoint right triangles of areas 1.5 and 0.5.
  Mesh m;
  m.vertices = {{0, 0, 0}, {3, 0, 0}, {0, 1, 0},
                {0, 0, 5}, {1, 0, 5}, {0, 1, 5}};
  m.triangles = {{0, 1, 2}, {3, 4, 5}};
  for (int samples : {4000, 1001, 16}) {
    const std::vector<Vec3> points = AreaSamples(m, samples);
    ASSERT_EQ(points.size(), static_cast<size_t>(samples));
    int low = 0;
    for (const Vec3& p : points) low += p.z < 1;
    const double want = 0.75 * samples;
    EXPECT_LE(std::fabs(low - want), 1) << samples;
    EXPECT_LE(std::fabs((samples - low) - 0.25 * samples), 1) << samples;
  }
  // Zero-area triangles get none; a mesh without area gets nothing.
  Mesh with_degenerate = m;
  with_degenerate.vertices.push_back({7, 7, 7});
  with_degenerate.triangles.insert(with_degenerate.triangles.begin(),
                                   {6, 6, 6});
  for (const Vec3& p : AreaSamples(with_degenerate, 500)) {
    EXPECT_FALSE(p == (Vec3{7, 7, 7}));
  }
  Mesh flat;
  flat.vertices = {{0, 0, 0}, {1, 1, 1}, {2, 2, 2}};
  flat.triangles = {{0, 1, 2}, {0, 0, 1}};
  EXPECT_TRUE(AreaSamples(flat, 100).empty());
  EXPECT_TRUE(AreaSamples(Mesh{}, 100).empty());
}

TEST(AreaSamples, RotateWithTheMesh) {
  const Mesh mesh = Tetrahedra(11, 30);
  const Mat3 r = testing::RandomRotation(5);
  const std::vector<Vec3> a = AreaSamples(mesh, 2000);
  const std::vector<Vec3> b = AreaSamples(Transformed(mesh, r), 2000);
  ASSERT_EQ(a.size(), b.size());
  for (size_t k = 0; k < a.size(); ++k) {
    EXPECT_LT(Norm(r * a[k] - b[k]), 1e-12) << k;
  }
}

TEST(HarmonicShellEnergies, MatchesSlowReference) {
  const HarmonicShellParams params{8, 10, 3000};
  for (const Mesh& mesh : {Tetrahedra(1, 25), testing::AsymmetricBlob(2)}) {
    const std::vector<float> e = HarmonicShellEnergies(mesh, params);
    const std::vector<double> want = SlowEnergies(mesh, params);
    ASSERT_EQ(e.size(), want.size());
    for (size_t k = 0; k < e.size(); ++k) {
      EXPECT_NEAR(e[k], want[k], 1e-6 * std::max(want[k], 1e-3))
          << "shell " << k / params.bands << " band " << k % params.bands;
    }
  }
}

// Band 0 of shell s is the shell's sample weight / sqrt(4 pi), and the
// weights sum to 1 over the shells whatever the mesh.
TEST(HarmonicShellEnergies, BandZeroSumsToTheTotalWeight) {
  for (const Mesh& mesh : {Tetrahedra(2, 10), testing::AsymmetricBlob(3),
                           testing::Torus(1, 0.3, 32, 16)}) {
    const HarmonicShellParams params{16, 16, 4096};
    const std::vector<float> e = HarmonicShellEnergies(mesh, params);
    ASSERT_EQ(e.size(), 256u);
    double band0 = 0;
    for (int s = 0; s < 16; ++s) band0 += e[s * 16];
    EXPECT_NEAR(band0, 1 / std::sqrt(4 * kPi), 1e-6);
    for (float v : e) EXPECT_GE(v, 0);
  }
}

TEST(HarmonicShellEnergies, InvariantToRotationsAndReflections) {
  const HarmonicShellParams params{16, 16, 4096};
  for (const Mesh& mesh : {Tetrahedra(4, 30), testing::AsymmetricBlob(3)}) {
    const std::vector<float> e = HarmonicShellEnergies(mesh, params);
    ASSERT_EQ(e.size(), 256u);
    const double top = *std::max_element(e.begin(), e.end());
    for (uint64_t seed = 1; seed <= 8; ++seed) {
      Mat3 r = testing::RandomRotation(seed);
      if (seed % 2 == 0) {
        // A reflection: the band subspaces are O(3)-invariant too.
        for (int c = 0; c < 3; ++c) r.m[0][c] = -r.m[0][c];
      }
      ExpectClose(HarmonicShellEnergies(Transformed(mesh, r), params), e, 1e-4,
                  1e-7 * top, "rotated");
    }
  }
}

TEST(HarmonicShellEnergies, InvariantToScaleAndTranslation) {
  const HarmonicShellParams params{16, 16, 4096};
  const Mesh mesh = testing::AsymmetricBlob(3);
  const std::vector<float> e = HarmonicShellEnergies(mesh, params);
  const double top = *std::max_element(e.begin(), e.end());
  const Mat3 id = Mat3::Identity();
  ExpectClose(HarmonicShellEnergies(Transformed(mesh, id, 3.7), params), e,
              1e-4, 1e-7 * top, "scaled");
  ExpectClose(HarmonicShellEnergies(Transformed(mesh, id, 0.01), params), e,
              1e-4, 1e-7 * top, "shrunk");
  ExpectClose(
      HarmonicShellEnergies(Transformed(mesh, id, 1, {5, -2, 1}), params), e,
      1e-4, 1e-7 * top, "translated");
  ExpectClose(HarmonicShellEnergies(
                  Transformed(mesh, testing::RandomRotation(9), 42, {-3, 8, 2}),
                  params),
              e, 1e-4, 1e-7 * top, "similarity");
}

TEST(HarmonicShellEnergies, SphereIsBandZeroOnTwoShells) {
  // Every sample is at distance ~1 = rms: t = r / (2 rms / 16) - 1/2 ~ 7.5.
  const std::vector<float> e =
      HarmonicShellEnergies(testing::Icosphere(3, 2.5, {1, 2, 3}), {});
  ASSERT_EQ(e.size(), 256u);
  for (int s = 0; s < 16; ++s) {
    for (int l = 0; l < 16; ++l) {
      if (s != 7 && s != 8) {
        EXPECT_EQ(e[s * 16 + l], 0) << s << " " << l;
      }
    }
  }
  // Band 0 carries about half the weight on each; the rest is the
  // icosahedral facets' pattern (band 12 measured at 5% of band 0).
  for (int s : {7, 8}) {
    EXPECT_GT(e[s * 16], 0.1) << s;
    for (int l = 1; l < 16; ++l) {
      EXPECT_LT(e[s * 16 + l], 0.1 * e[s * 16])
          << "shell " << s << " band " << l;
    }
  }
  // Not so for a flat box, whose band 2 is strong on some shell.
  const std::vector<float> box =
      HarmonicShellEnergies(testing::Box({1, 0.6, 0.1}), {});
  double most = 0;
  for (int s = 0; s < 16; ++s) {
    if (box[s * 16] > 0.01)
      most = std::max<double>(most, box[s * 16 + 2] / box[s * 16]);
  }
  EXPECT_GT(most, 0.3);
}

TEST(HarmonicShellEnergies, DifferentShapesDiffer) {
  const HarmonicShellParams params{16, 16, 4096};
  const std::vector<std::vector<float>> e = {
      HarmonicShellEnergies(testing::AsymmetricBlob(3), params),
      HarmonicShellEnergies(testing::Box({1, 0.6, 0.3}), params),
      HarmonicShellEnergies(testing::Torus(1, 0.3, 48, 24), params),
      HarmonicShellEnergies(Tetrahedra(6, 30), params),
      HarmonicShellEnergies(testing::Icosphere(3), params)};
  for (size_t i = 0; i < e.size(); ++i) {
    for (size_t j = i + 1; j < e.size(); ++j) {
      // Far above the invariance tests' 1e-4 relative (band 0 alone sums to
      // 0.28).
      EXPECT_GT(L1(e[i], e[j]), 0.05) << i << " vs " << j;
    }
  }
}

TEST(HarmonicShellEnergies, InvalidParamsOrNoAreaGiveEmpty) {
  const Mesh mesh = testing::AsymmetricBlob(1);
  EXPECT_TRUE(IsValidHarmonicShellParams({}));
  EXPECT_EQ(HarmonicShellEnergies(mesh, {3, 5, 16}).size(), 15u);
  EXPECT_EQ(HarmonicShellEnergies(mesh, {64, 64, 16}).size(), 64u * 64);
  for (const HarmonicShellParams& bad :
       {HarmonicShellParams{0, 16, 4096}, HarmonicShellParams{65, 16, 4096},
        HarmonicShellParams{-1, 16, 4096}, HarmonicShellParams{16, 0, 4096},
        HarmonicShellParams{16, 65, 4096}, HarmonicShellParams{16, 16, 15},
        HarmonicShellParams{16, 16, (1 << 20) + 1}}) {
    EXPECT_FALSE(IsValidHarmonicShellParams(bad))
        << bad.shells << " " << bad.bands << " " << bad.samples;
    EXPECT_TRUE(HarmonicShellEnergies(mesh, bad).empty())
        << bad.shells << " " << bad.bands << " " << bad.samples;
  }
  Mesh flat;
  flat.vertices = {{0, 0, 0}, {1, 2, 3}, {2, 4, 6}};
  flat.triangles = {{0, 1, 2}};
  EXPECT_TRUE(HarmonicShellEnergies(flat, {}).empty());
  EXPECT_TRUE(HarmonicShellEnergies(Mesh{}, {}).empty());
}

TEST(HarmonicShellEnergies, Deterministic) {
  const Mesh mesh = Tetrahedra(8, 15);
  EXPECT_EQ(HarmonicShellEnergies(mesh, {}), HarmonicShellEnergies(mesh, {}));
}

}  // namespace
}  // namespace radish
