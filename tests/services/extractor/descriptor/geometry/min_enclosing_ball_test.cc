#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "gtest/gtest.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

// Containment slack and radius agreement, relative to the radius.
constexpr double kSlack = 1e-9;

// The smallest ball with every point of `s` (1 to 4 points) on its boundary,
// or nullopt when they are (nearly) affinely dependent. Closed forms, so that
// this shares nothing with the incremental code under test.
std::optional<Ball> BallThrough(const std::vector<Vec3>& s) {
  Vec3 c;
  switch (s.size()) {
    case 1:
      c = s[0];
      break;
    case 2:
      c = 0.5 * (s[0] + s[1]);
      break;
    case 3: {
      const Vec3 a = s[1] - s[0], b = s[2] - s[0];
      const Vec3 axb = Cross(a, b);
      const double d = 2 * SquaredNorm(axb);
      if (!(d > 1e-20 * SquaredNorm(a) * SquaredNorm(b))) return std::nullopt;
      c = s[0] + (1 / d) * Cross(SquaredNorm(a) * b - SquaredNorm(b) * a, axb);
      break;
    }
    case 4: {
      // 2 (s_i - s_0) . x = |s_i - s_0|^2, by Cramer's rule.
      const Vec3 r1 = 2.0 * (s[1] - s[0]), r2 = 2.0 * (s[2] - s[0]),
                 r3 = 2.0 * (s[3] - s[0]);
      const double det = Dot(r1, Cross(r2, r3));
      if (!(std::abs(det) > 1e-10 * Norm(r1) * Norm(r2) * Norm(r3))) {
        return std::nullopt;
      }
      const double h1 = SquaredNorm(s[1] - s[0]) / 1,
                   h2 = SquaredNorm(s[2] - s[0]), h3 = SquaredNorm(s[3] - s[0]);
      c = s[0] + (1 / det) * (h1 * Cross(r2, r3) + h2 * Cross(r3, r1) +
                              h3 * Cross(r1, r2));
      break;
    }
    default:
      return std::nullopt;
  }
  double r = 0;
  for (const Vec3& p : s) r = std::max(r, Norm(p - c));
  return Ball{c, r};
}

bool Contains(const Ball& b, const Vec3& p, double slack) {
  return Norm(p - b.center) <= b.radius * (1 + slack) + 1e-300;
}

// Every ball through 1 to 4 of the points; the smallest that holds them all.
Ball BruteForceBall(const std::vector<Vec3>& points) {
  std::optional<Ball> best;
  const int n = static_cast<int>(points.size());
  std::vector<Vec3> subset;
  auto consider = [&]() {
    std::optional<Ball> b = BallThrough(subset);
    if (!b || (best && b->radius >= best->radius)) return;
    for (const Vec3& p : points) {
      if (!Contains(*b, p, 1e-12)) return;
    }
    best = b;
  };
  for (int i = 0; i < n; ++i) {
    subset = {points[i]};
    consider();
    for (int j = i + 1; j < n; ++j) {
      subset = {points[i], points[j]};
      consider();
      for (int k = j + 1; k < n; ++k) {
        subset = {points[i], points[j], points[k]};
        consider();
        for (int l = k + 1; l < n; ++l) {
          subset = {points[i], points[j], points[k], points[l]};
          consider();
        }
      }
    }
  }
  return best.value_or(Ball{});
}

void ExpectContainsAll(const Ball& ball, const std::vector<Vec3>& points,
                       const std::string& label) {
  for (size_t i = 0; i < points.size(); ++i) {
    ASSERT_TRUE(Contains(ball, points[i], kSlack))
        << label << ": point " << i << " at distance "
        << Norm(points[i] - ball.center) << " of radius " << ball.radius;
  }
}

// Coordinates are rounded to 1e-16 of their magnitude, so no ball (the brute
// force's included) is pinned down better than that in absolute terms; it
// matters only for clusters much smaller than their distance from the origin.
double AbsoluteTolerance(const std::vector<Vec3>& points) {
  double scale = 0;
  for (const Vec3& p : points) {
    scale = std::max({scale, std::abs(p.x), std::abs(p.y), std::abs(p.z)});
  }
  return 1e-15 * scale;
}

void ExpectMatchesBruteForce(const std::vector<Vec3>& points,
                             const std::string& label) {
  const Ball ball = MinEnclosingBall(points);
  const Ball expected = BruteForceBall(points);
  const double absolute = AbsoluteTolerance(points);
  ExpectContainsAll(ball, points, label);
  EXPECT_NEAR(ball.radius, expected.radius, kSlack * expected.radius + absolute)
      << label;
  // The minimum ball is unique, so the centre must agree too (its error is
  // larger than the radius's: the radius is stationary at the optimum).
  EXPECT_LE(Norm(ball.center - expected.center),
            1e-6 * expected.radius + absolute)
      << label;
}

std::vector<Vec3> UniformCube(std::mt19937_64& rng, int n) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Vec3> points(n);
  for (Vec3& p : points) p = {u(rng), u(rng), u(rng)};
  return points;
}

Vec3 UnitVector(std::mt19937_64& rng) {
  std::normal_distribution<double> g(0, 1);
  return Normalized(Vec3{g(rng), g(rng), g(rng)});
}

TEST(MinEnclosingBall, EmptySetIsOriginWithRadiusZero) {
  const Ball b = MinEnclosingBall({});
  EXPECT_EQ(b.center, (Vec3{0, 0, 0}));
  EXPECT_EQ(b.radius, 0);
}

TEST(MinEnclosingBall, OnePointIsThatPoint) {
  const std::vector<Vec3> points = {{0.3, -2.5, 7}};
  const Ball b = MinEnclosingBall(points);
  EXPECT_EQ(b.center, points[0]);
  EXPECT_EQ(b.radius, 0);
}

TEST(MinEnclosingBall, EqualPointsGiveRadiusZero) {
  const std::vector<Vec3> points(100, Vec3{1.25, -3, 0.5});
  const Ball b = MinEnclosingBall(points);
  EXPECT_EQ(b.center, points[0]);
  EXPECT_EQ(b.radius, 0);
}

TEST(MinEnclosingBall, TwoPointsGiveTheDiametralBall) {
  const std::vector<Vec3> points = {{1, 2, 3}, {-3, 0, 1}};
  const Ball b = MinEnclosingBall(points);
  EXPECT_NEAR(Norm(b.center - Vec3{-1, 1, 2}), 0, 1e-15);
  EXPECT_NEAR(b.radius, std::sqrt(6.0), 1e-15);
  ExpectMatchesBruteForce(points, "two points");
  ExpectMatchesBruteForce({points[0], points[1], points[0], points[1]},
                          "two points twice");
}

TEST(MinEnclosingBall, MatchesBruteForceOnRandomSets) {
  for (uint64_t seed = 0; seed < 400; ++seed) {
    std::mt19937_64 rng(seed);
    const int n = 1 + static_cast<int>(seed % 15);
    ExpectMatchesBruteForce(UniformCube(rng, n),
                            "seed " + std::to_string(seed));
  }
}

TEST(MinEnclosingBall, MatchesBruteForceOnThinSets) {
  // Nearly collinear or coplanar (but not exactly): badly conditioned
  // support sets.
  for (uint64_t seed = 0; seed < 200; ++seed) {
    std::mt19937_64 rng(seed);
    const Mat3 r = testing::RandomRotation(seed);
    const double thin = seed % 2 ? 1e-6 : 1e-3;
    std::vector<Vec3> points = UniformCube(rng, 4 + seed % 11);
    for (Vec3& p : points) {
      p = r * Vec3{p.x, thin * p.y, (seed % 4 < 2 ? thin : 1.0) * p.z};
    }
    ExpectMatchesBruteForce(points, "seed " + std::to_string(seed));
  }
}

TEST(MinEnclosingBall, MatchesBruteForceWithDuplicates) {
  for (uint64_t seed = 0; seed < 100; ++seed) {
    std::mt19937_64 rng(seed);
    const std::vector<Vec3> distinct = UniformCube(rng, 1 + seed % 5);
    std::vector<Vec3> points;
    for (int copy = 0; copy < 3; ++copy) {
      points.insert(points.end(), distinct.begin(), distinct.end());
    }
    std::shuffle(points.begin(), points.end(), rng);
    ExpectMatchesBruteForce(points, "seed " + std::to_string(seed));
  }
}

TEST(MinEnclosingBall, MatchesBruteForceOnNearDuplicates) {
  // Clusters of points 1e-12 apart: pushing one onto the support of another
  // is where a naive implementation divides noise by noise.
  for (uint64_t seed = 0; seed < 100; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec3> points;
    for (const Vec3& p : UniformCube(rng, 1 + seed % 5)) {
      for (int k = 0; k < 3; ++k) points.push_back(p + 1e-12 * UnitVector(rng));
    }
    ExpectMatchesBruteForce(points, "seed " + std::to_string(seed));
  }
}

TEST(MinEnclosingBall, MatchesBruteForceOnCollinearSets) {
  for (uint64_t seed = 0; seed < 100; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    const int n = 2 + seed % 13;
    // Exactly collinear (an axis, the diagonal) and rounded (any direction).
    std::vector<Vec3> axis, diagonal, rounded;
    const Vec3 origin = {u(rng), u(rng), u(rng)}, dir = UnitVector(rng);
    for (int i = 0; i < n; ++i) {
      const double t = u(rng);
      axis.push_back({t, 0.5, -0.25});
      diagonal.push_back({t, t, t});
      rounded.push_back(origin + t * dir);
    }
    const std::string label = "seed " + std::to_string(seed);
    ExpectMatchesBruteForce(axis, label + " axis");
    ExpectMatchesBruteForce(diagonal, label + " diagonal");
    ExpectMatchesBruteForce(rounded, label + " rounded");
  }
}

TEST(MinEnclosingBall, MatchesBruteForceOnCoplanarSets) {
  for (uint64_t seed = 0; seed < 100; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    const int n = 3 + seed % 12;
    std::vector<Vec3> exact, rounded;
    const Mat3 r = testing::RandomRotation(seed);
    const Vec3 shift = {u(rng), u(rng), u(rng)};
    for (int i = 0; i < n; ++i) {
      const Vec3 p = {u(rng), u(rng), 0};
      exact.push_back(p);
      rounded.push_back(r * p + shift);
    }
    const std::string label = "seed " + std::to_string(seed);
    ExpectMatchesBruteForce(exact, label + " z=0");
    ExpectMatchesBruteForce(rounded, label + " rotated");
  }
}

TEST(MinEnclosingBall, MatchesBruteForceOnCosphericalSets) {
  for (uint64_t seed = 0; seed < 100; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec3> points;
    const Vec3 centre = {0.5, -1, 2};
    for (int i = 0; i < 2 + static_cast<int>(seed % 13); ++i) {
      points.push_back(centre + 3.0 * UnitVector(rng));
    }
    ExpectMatchesBruteForce(points, "seed " + std::to_string(seed));
  }
  // Symmetric ones, where many points are on the boundary at once.
  ExpectMatchesBruteForce(testing::Box({1, 2, 3}, {1, 1, 1}).vertices,
                          "box corners");
  ExpectMatchesBruteForce(testing::Icosphere(0).vertices, "icosahedron");
  std::vector<Vec3> polygon;
  for (int i = 0; i < 12; ++i) {
    const double a = 2 * std::numbers::pi * i / 12;
    polygon.push_back({std::cos(a), std::sin(a), 0.5});
  }
  ExpectMatchesBruteForce(polygon, "regular 12-gon");
}

TEST(MinEnclosingBall, CosphericalNearDuplicatesGiveTheSphere) {
  // Each point has a twin on the sphere 1e-9 away: both are on the boundary,
  // and the pair spans a direction that rounding noise must not be divided
  // by.
  for (uint64_t seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec3> points;
    for (int i = 0; i < 2000; ++i) {
      const Vec3 p = UnitVector(rng);
      points.push_back(p);
      points.push_back(Normalized(p + 1e-9 * UnitVector(rng)));
    }
    const Ball b = MinEnclosingBall(points);
    EXPECT_NEAR(b.radius, 1, 1e-12) << seed;
    EXPECT_LE(Norm(b.center), 1e-9) << seed;
  }
}

TEST(MinEnclosingBall, SphereVerticesGiveTheSphere) {
  const Mesh sphere = testing::Icosphere(6, 2.5, {1, -2, 3});
  const Ball b = MinEnclosingBall(sphere.vertices);
  EXPECT_NEAR(b.radius, 2.5, 1e-12);
  EXPECT_LE(Norm(b.center - Vec3{1, -2, 3}), 1e-9);
  ExpectContainsAll(b, sphere.vertices, "icosphere");
}

// For large sets: no brute force, but a certificate. The ball contains every
// point, and it is no larger than the exact ball of its 12 farthest points,
// which is a lower bound of the optimum (a subset's ball is never larger).
void ExpectOptimalLarge(const std::vector<Vec3>& points,
                        const std::string& label) {
  const Ball ball = MinEnclosingBall(points);
  ExpectContainsAll(ball, points, label);
  std::vector<Vec3> farthest = points;
  std::partial_sort(farthest.begin(), farthest.begin() + 12, farthest.end(),
                    [&](const Vec3& a, const Vec3& b) {
                      return SquaredNorm(a - ball.center) >
                             SquaredNorm(b - ball.center);
                    });
  farthest.resize(12);
  const Ball lower = BruteForceBall(farthest);
  EXPECT_LE(ball.radius, lower.radius * (1 + kSlack)) << label;
}

TEST(MinEnclosingBall, LargeRandomSetsAreOptimal) {
  for (uint64_t seed = 0; seed < 3; ++seed) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> g(0, 1);
    std::vector<Vec3> cube = UniformCube(rng, 100000);
    std::vector<Vec3> gaussian(100000), ball(100000), thin(100000);
    for (Vec3& p : gaussian) p = {g(rng), 0.5 * g(rng), 0.1 * g(rng)};
    for (Vec3& p : ball)
      p = std::cbrt(std::uniform_real_distribution<>()(rng)) * UnitVector(rng);
    const Mat3 r = testing::RandomRotation(seed);
    for (size_t i = 0; i < thin.size(); ++i) {
      thin[i] = r * Vec3{cube[i].x, 1e-7 * cube[i].y, cube[i].z};
    }
    const std::string label = "seed " + std::to_string(seed);
    ExpectOptimalLarge(cube, label + " cube");
    ExpectOptimalLarge(gaussian, label + " gaussian");
    ExpectOptimalLarge(ball, label + " ball");
    ExpectOptimalLarge(thin, label + " thin");
  }
}

TEST(MinEnclosingBall, MeshVerticesAreOptimal) {
  ExpectOptimalLarge(testing::AsymmetricBlob(4).vertices, "blob");
  // The torus's ball is its outer equator, 64 cocircular vertices: the
  // certificate's 12 farthest points are ties, so check the known answer.
  const Mesh torus = testing::Torus(2, 0.5, 64, 32);
  const Ball b = MinEnclosingBall(torus.vertices);
  EXPECT_NEAR(b.radius, 2.5, 1e-12);
  EXPECT_LE(Norm(b.center), 1e-12);
}

TEST(MinEnclosingBall, LargeDegenerateSetsAreOptimal) {
  for (uint64_t seed = 0; seed < 5; ++seed) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(-1, 1);
    const Mat3 r = testing::RandomRotation(seed);
    const Vec3 shift = {u(rng), u(rng), u(rng)}, dir = UnitVector(rng);
    const std::string label = "seed " + std::to_string(seed);

    // Collinear but rounded: the ball is the extreme points' diametral one.
    std::vector<Vec3> line;
    double lo = 1, hi = -1;
    for (int i = 0; i < 20000; ++i) {
      const double t = u(rng);
      lo = std::min(lo, t);
      hi = std::max(hi, t);
      line.push_back(shift + t * dir);
    }
    const Ball line_ball = MinEnclosingBall(line);
    ExpectContainsAll(line_ball, line, label + " line");
    EXPECT_NEAR(line_ball.radius, (hi - lo) / 2, 1e-14) << label;

    // Coplanar but rounded.
    std::vector<Vec3> plane;
    for (int i = 0; i < 20000; ++i) {
      plane.push_back(shift + r * Vec3{u(rng), u(rng), 0});
    }
    ExpectOptimalLarge(plane, label + " plane");

    // A rotated lattice: many exactly coplanar, collinear and cospherical
    // subsets (in exact arithmetic), and 8 corners on the ball.
    std::vector<Vec3> lattice;
    for (int i = 0; i <= 10; ++i) {
      for (int j = 0; j <= 10; ++j) {
        for (int k = 0; k <= 10; ++k) {
          lattice.push_back(shift + r * Vec3{0.1 * i, 0.1 * j, 0.1 * k});
        }
      }
    }
    const Ball lattice_ball = MinEnclosingBall(lattice);
    ExpectContainsAll(lattice_ball, lattice, label + " lattice");
    EXPECT_NEAR(lattice_ball.radius, std::sqrt(3.0) / 2, 1e-14) << label;

    // Clusters of near-duplicates (1e-12 apart) around a few points: the
    // ball is that of the cluster centres, to the jitter.
    const std::vector<Vec3> centres = UniformCube(rng, 2 + seed % 4);
    std::vector<Vec3> clusters;
    for (int i = 0; i < 5000; ++i) {
      clusters.push_back(centres[i % centres.size()] + 1e-12 * UnitVector(rng));
    }
    const Ball cluster_ball = MinEnclosingBall(clusters);
    ExpectContainsAll(cluster_ball, clusters, label + " clusters");
    EXPECT_NEAR(cluster_ball.radius, BruteForceBall(centres).radius, 2e-12)
        << label;
  }
}

TEST(MinEnclosingBall, PermutationGivesTheSameBall) {
  for (uint64_t seed = 0; seed < 20; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec3> points = UniformCube(rng, 1000);
    const Ball first = MinEnclosingBall(points);
    for (int k = 0; k < 5; ++k) {
      std::shuffle(points.begin(), points.end(), rng);
      const Ball b = MinEnclosingBall(points);
      EXPECT_NEAR(b.radius, first.radius, 1e-12 * first.radius);
      EXPECT_LE(Norm(b.center - first.center), 1e-9 * first.radius);
    }
  }
  // Small sets too, where the support is most of the set.
  for (uint64_t seed = 0; seed < 100; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec3> points = UniformCube(rng, 2 + seed % 8);
    const Ball first = MinEnclosingBall(points);
    std::shuffle(points.begin(), points.end(), rng);
    EXPECT_NEAR(MinEnclosingBall(points).radius, first.radius,
                1e-12 * first.radius);
  }
}

TEST(MinEnclosingBall, IsDeterministic) {
  std::mt19937_64 rng(7);
  const std::vector<Vec3> points = UniformCube(rng, 5000);
  const Ball a = MinEnclosingBall(points);
  const Ball b = MinEnclosingBall(points);
  EXPECT_EQ(a.center, b.center);
  EXPECT_EQ(a.radius, b.radius);
}

TEST(MinEnclosingBall, FarFromOriginKeepsPrecision) {
  for (uint64_t seed = 0; seed < 50; ++seed) {
    std::mt19937_64 rng(seed);
    std::vector<Vec3> points = UniformCube(rng, 2 + seed % 13);
    const Ball near = MinEnclosingBall(points);
    const Vec3 far = {1e6, -2e6, 3e6};
    for (Vec3& p : points) p += far;
    const Ball b = MinEnclosingBall(points);
    // Translating by 1e6 rounds the inputs by ~1e-10 already.
    EXPECT_NEAR(b.radius, near.radius, 1e-9 * near.radius);
    ExpectContainsAll(b, points, "seed " + std::to_string(seed));
  }
}

}  // namespace
}  // namespace radish
