#include "services/extractor/descriptor/geometry/harmonic_shells.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <vector>

namespace radish {
namespace {

// The R2 sequence's steps (Roberts 2018): well spread points in the unit
// square for any count, which the stratified in-triangle positions need.
constexpr double kR2StepU = 0.7548776662466927;
constexpr double kR2StepV = 0.5698402909980532;

double Fraction(double x) { return x - std::floor(x); }

// Index of m within band l in the packed (l, m >= 0) layout.
int PackedIndex(int l, int m) { return l * (l + 1) / 2 + m; }

}  // namespace

bool IsValidHarmonicShellParams(const HarmonicShellParams& params) {
  return params.shells >= 1 && params.shells <= 64 && params.bands >= 1 &&
         params.bands <= 64 && params.samples >= 16 &&
         params.samples <= (1 << 20);
}

std::vector<Vec3> AreaSamples(const Mesh& mesh, int samples) {
  std::vector<double> areas(mesh.triangles.size());
  double total = 0;
  for (size_t k = 0; k < areas.size(); ++k) {
    areas[k] = TriangleArea(mesh, mesh.triangles[k]);
    total += areas[k];
  }
  std::vector<Vec3> out;
  if (!(total > 0)) return out;
  out.reserve(samples);
  const double per_area = samples / total;
  double cumulative = 0;
  long placed = 0;
  for (size_t k = 0; k < areas.size(); ++k) {
    cumulative += areas[k] * per_area;
    const long upto = std::min<long>(
        samples, static_cast<long>(std::floor(cumulative + 0.5)));
    const long n = upto - placed;
    if (n <= 0) continue;
    placed = upto;
    const Triangle& t = mesh.triangles[k];
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3 ab = mesh.vertices[t[1]] - a;
    const Vec3 ac = mesh.vertices[t[2]] - a;
    for (long i = 0; i < n; ++i) {
      // i = 0 is the centroid; later points spread over the triangle.
      double u = Fraction(1.0 / 3 + i * kR2StepU);
      double v = Fraction(1.0 / 3 + i * kR2StepV);
      if (u + v > 1) {
        u = 1 - u;
        v = 1 - v;
      }
      out.push_back(a + u * ab + v * ac);
    }
  }
  return out;
}

namespace {

// The recurrences' constants for l, m < bands, computed once per call of
// HarmonicShellEnergies rather than once per sample.
struct LegendreTable {
  explicit LegendreTable(int bands) : bands(bands) {
    diagonal.resize(bands);
    first.resize(bands);
    a.resize(static_cast<size_t>(bands) * bands);
    b.resize(a.size());
    for (int m = 0; m < bands; ++m) {
      diagonal[m] = m > 0 ? -std::sqrt((2.0 * m + 1) / (2.0 * m)) : 1;
      first[m] = std::sqrt(2.0 * m + 3);
      for (int l = m + 2; l < bands; ++l) {
        const double ll = static_cast<double>(l) * l;
        const double mm = static_cast<double>(m) * m;
        const double lm1 = static_cast<double>(l - 1) * (l - 1);
        a[m * bands + l] = std::sqrt((4 * ll - 1) / (ll - mm));
        b[m * bands + l] = std::sqrt((lm1 - mm) / (4 * lm1 - 1));
      }
    }
  }
  int bands;
  std::vector<double> diagonal, first, a, b;
};

// Index of (l, m) in the order-major layout of HarmonicValues and Shell: each
// order's run of l is contiguous.
int OrderMajor(int bands, int l, int m) { return m * bands + l; }

// The functions of one direction for every l, m < bands: p the fully
// normalised associated Legendre values (order-major; l >= m only), and
// cos(m phi), sin(m phi).
struct HarmonicValues {
  explicit HarmonicValues(int bands)
      : p(static_cast<size_t>(bands) * bands), cos_m(bands), sin_m(bands) {}
  std::vector<double> p, cos_m, sin_m;
};

void EvaluateHarmonics(const LegendreTable& t, const Vec3& direction,
                       HarmonicValues& out) {
  const int bands = t.bands;
  const double x = direction.z;  // cos(polar angle), polar axis +z
  const double rho = std::hypot(direction.x, direction.y);  // sin(polar)
  const double cos_phi = rho > 0 ? direction.x / rho : 1;
  const double sin_phi = rho > 0 ? direction.y / rho : 0;
  // Fully normalised associated Legendre functions by the standard stable
  // recurrences, one order m at a time; e^{-i m phi} by rotation.
  double pmm = std::sqrt(1 / (4 * std::numbers::pi));
  double cos_m = 1, sin_m = 0;  // cos(m phi), sin(m phi)
  for (int m = 0; m < bands; ++m) {
    if (m > 0) {
      pmm *= t.diagonal[m] * rho;
      const double c = cos_m * cos_phi - sin_m * sin_phi;
      sin_m = sin_m * cos_phi + cos_m * sin_phi;
      cos_m = c;
    }
    out.cos_m[m] = cos_m;
    out.sin_m[m] = sin_m;
    double p_prev = 0, p = pmm;
    for (int l = m; l < bands; ++l) {
      if (l == m + 1) {
        p_prev = p;
        p = t.first[m] * x * pmm;
      } else if (l > m + 1) {
        const double next =
            t.a[m * bands + l] * (x * p - t.b[m * bands + l] * p_prev);
        p_prev = p;
        p = next;
      }
      out.p[OrderMajor(bands, l, m)] = p;
    }
  }
}

// (re, im) += weight * conj(Y_lm), order-major, 4 or 8 doubles a step where
// the CPU has them (the same products and sums, so the same result).
__attribute__((target_clones("avx512f", "avx2", "default"))) void AddWeighted(
    const double* p, const double* cos_m, const double* sin_m, int bands,
    double weight, double* re, double* im) {
  for (int m = 0; m < bands; ++m) {
    const double wc = weight * cos_m[m], ws = weight * sin_m[m];
    const int row = m * bands;
    for (int l = m; l < bands; ++l) {
      re[row + l] += wc * p[row + l];
      im[row + l] -= ws * p[row + l];
    }
  }
}

// One shell's coefficients c_lm (m >= 0), order-major like HarmonicValues.
struct Shell {
  explicit Shell(int bands)
      : re(static_cast<size_t>(bands) * bands), im(re.size()) {}
  void Add(const HarmonicValues& h, int bands, double weight) {
    AddWeighted(h.p.data(), h.cos_m.data(), h.sin_m.data(), bands, weight,
                re.data(), im.data());
  }
  std::vector<double> re, im;
};

}  // namespace

void AddHarmonics(const Vec3& direction, double weight, int bands,
                  double* out) {
  HarmonicValues values(bands);
  EvaluateHarmonics(LegendreTable(bands), direction, values);
  Shell added(bands);
  added.Add(values, bands, weight);
  for (int l = 0; l < bands; ++l) {
    for (int m = 0; m <= l; ++m) {
      out[2 * PackedIndex(l, m)] += added.re[OrderMajor(bands, l, m)];
      out[2 * PackedIndex(l, m) + 1] += added.im[OrderMajor(bands, l, m)];
    }
  }
}

std::vector<float> HarmonicShellEnergies(const Mesh& mesh,
                                         const HarmonicShellParams& params) {
  if (!IsValidHarmonicShellParams(params)) return {};
  const std::vector<Vec3> samples = AreaSamples(mesh, params.samples);
  if (samples.empty()) return {};
  Vec3 centre;
  for (const Vec3& p : samples) centre += p;
  centre = (1.0 / samples.size()) * centre;
  double sum_sq = 0;
  for (const Vec3& p : samples) sum_sq += SquaredNorm(p - centre);
  const double rms = std::sqrt(sum_sq / samples.size());

  const int shells = params.shells;
  const int bands = params.bands;
  std::vector<Shell> coeffs(shells, Shell(bands));
  const double weight = 1.0 / samples.size();
  const double shell_width = 2 * rms / shells;
  const LegendreTable table(bands);
  HarmonicValues values(bands);  // evaluated once a sample, for both shells
  for (const Vec3& p : samples) {
    const Vec3 d = p - centre;
    const double r = Norm(d);
    if (!(r > 0) || !(shell_width > 0)) {
      // The centre itself has no direction: only band 0 sees it.
      coeffs[0].re[0] += weight / std::sqrt(4 * std::numbers::pi);
      continue;
    }
    const Vec3 u = (1.0 / r) * d;
    // Shell s is centred at (s + 1/2) * width; split between the two nearest.
    const double t = std::clamp(r / shell_width - 0.5, 0.0, shells - 1.0);
    const int s0 = std::min(static_cast<int>(t), shells - 1);
    const double f = t - s0;
    EvaluateHarmonics(table, u, values);
    coeffs[s0].Add(values, bands, weight * (1 - f));
    if (f > 0 && s0 + 1 < shells) coeffs[s0 + 1].Add(values, bands, weight * f);
  }

  std::vector<float> energies(static_cast<size_t>(shells) * bands);
  for (int s = 0; s < shells; ++s) {
    const Shell& c = coeffs[s];
    for (int l = 0; l < bands; ++l) {
      // A real function's coefficients satisfy c_{l,-m} = ±conj(c_lm): the
      // band's energy counts m > 0 twice.
      double e = 0;
      for (int m = 0; m <= l; ++m) {
        const int i = OrderMajor(bands, l, m);
        e += (m == 0 ? 1 : 2) * (c.re[i] * c.re[i] + c.im[i] * c.im[i]);
      }
      energies[s * bands + l] = static_cast<float>(std::sqrt(e));
    }
  }
  return energies;
}

}  // namespace radish
