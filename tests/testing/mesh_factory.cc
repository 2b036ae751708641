#include "tests/testing/mesh_factory.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <utility>

namespace radish::testing {
namespace {

uint32_t Midpoint(Mesh& m,
                  std::map<std::pair<uint32_t, uint32_t>, uint32_t>& cache,
                  uint32_t a, uint32_t b) {
  auto key = std::minmax(a, b);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  Vec3 p = Normalized(m.vertices[a] + m.vertices[b]);
  m.vertices.push_back(p);
  uint32_t idx = static_cast<uint32_t>(m.vertices.size() - 1);
  cache.emplace(key, idx);
  return idx;
}

}  // namespace

Mesh Icosphere(int subdivisions, double radius, Vec3 center) {
  const double t = (1.0 + std::sqrt(5.0)) / 2.0;
  Mesh m;
  const Vec3 base[12] = {{-1, t, 0}, {1, t, 0}, {-1, -t, 0}, {1, -t, 0},
                         {0, -1, t}, {0, 1, t}, {0, -1, -t}, {0, 1, -t},
                         {t, 0, -1}, {t, 0, 1}, {-t, 0, -1}, {-t, 0, 1}};
  for (const Vec3& v : base) m.vertices.push_back(Normalized(v));
  m.triangles = {{0, 11, 5}, {0, 5, 1},  {0, 1, 7},   {0, 7, 10}, {0, 10, 11},
                 {1, 5, 9},  {5, 11, 4}, {11, 10, 2}, {10, 7, 6}, {7, 1, 8},
                 {3, 9, 4},  {3, 4, 2},  {3, 2, 6},   {3, 6, 8},  {3, 8, 9},
                 {4, 9, 5},  {2, 4, 11}, {6, 2, 10},  {8, 6, 7},  {9, 8, 1}};
  for (int s = 0; s < subdivisions; ++s) {
    std::map<std::pair<uint32_t, uint32_t>, uint32_t> cache;
    std::vector<Triangle> next;
    next.reserve(m.triangles.size() * 4);
    for (const Triangle& tri : m.triangles) {
      uint32_t a = Midpoint(m, cache, tri[0], tri[1]);
      uint32_t b = Midpoint(m, cache, tri[1], tri[2]);
      uint32_t c = Midpoint(m, cache, tri[2], tri[0]);
      next.push_back({tri[0], a, c});
      next.push_back({tri[1], b, a});
      next.push_back({tri[2], c, b});
      next.push_back({a, b, c});
    }
    m.triangles = std::move(next);
  }
  for (Vec3& v : m.vertices) v = center + radius * v;
  m.source_faces = m.triangles.size();
  return m;
}

Mesh Box(Vec3 h, Vec3 c) {
  Mesh m;
  for (int i = 0; i < 8; ++i)
    m.vertices.push_back({c.x + ((i & 1) ? h.x : -h.x),
                          c.y + ((i & 2) ? h.y : -h.y),
                          c.z + ((i & 4) ? h.z : -h.z)});
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6},
                 {0, 1, 4}, {1, 5, 4}, {2, 6, 3}, {3, 6, 7},
                 {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  m.source_faces = m.triangles.size();
  return m;
}

Mesh Torus(double R, double r, int nu, int nv) {
  Mesh m;
  const double two_pi = 2 * std::numbers::pi;
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      double u = two_pi * i / nu, v = two_pi * j / nv;
      m.vertices.push_back({(R + r * std::cos(v)) * std::cos(u),
                            (R + r * std::cos(v)) * std::sin(u),
                            r * std::sin(v)});
    }
  auto idx = [&](int i, int j) {
    return static_cast<uint32_t>((i % nu) * nv + (j % nv));
  };
  for (int i = 0; i < nu; ++i)
    for (int j = 0; j < nv; ++j) {
      m.triangles.push_back({idx(i, j), idx(i + 1, j), idx(i + 1, j + 1)});
      m.triangles.push_back({idx(i, j), idx(i + 1, j + 1), idx(i, j + 1)});
    }
  m.source_faces = m.triangles.size();
  return m;
}

Mesh AsymmetricBlob(int subdivisions) {
  Mesh m = Icosphere(subdivisions);
  for (Vec3& v : m.vertices) {
    // Stretch differently along each axis, then add lumps and an arm along
    // a skewed direction, so no principal axis is degenerate.
    double bump = 0.15 * std::sin(3 * v.x + 1) * std::cos(2 * v.y - 0.5) +
                  0.1 * std::sin(5 * v.z + 0.3);
    Vec3 arm_dir = Normalized(Vec3{0.6, 0.3, -0.74});
    double along = Dot(v, arm_dir);
    double arm = along > 0.6 ? 1.2 * (along - 0.6) : 0.0;
    v = Vec3{1.6 * v.x, 1.0 * v.y, 0.6 * v.z} * (1 + bump) + arm * arm_dir;
  }
  return m;
}

Mat3 RandomRotation(uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> n(0, 1);
  // Uniform unit quaternion.
  double q[4];
  double len = 0;
  for (double& c : q) {
    c = n(rng);
    len += c * c;
  }
  len = std::sqrt(len);
  double w = q[0] / len, x = q[1] / len, y = q[2] / len, z = q[3] / len;
  Mat3 r;
  r.m[0][0] = 1 - 2 * (y * y + z * z);
  r.m[0][1] = 2 * (x * y - z * w);
  r.m[0][2] = 2 * (x * z + y * w);
  r.m[1][0] = 2 * (x * y + z * w);
  r.m[1][1] = 1 - 2 * (x * x + z * z);
  r.m[1][2] = 2 * (y * z - x * w);
  r.m[2][0] = 2 * (x * z - y * w);
  r.m[2][1] = 2 * (y * z + x * w);
  r.m[2][2] = 1 - 2 * (x * x + y * y);
  return r;
}

}  // namespace radish::testing
