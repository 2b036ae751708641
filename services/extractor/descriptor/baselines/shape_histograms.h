// 3D shape histograms (Ankerst, Kastenmüller, Kriegel, Seidl, "3D shape
// histograms for similarity search and classification in spatial databases",
// SSD 1999): the share of the surface in each cell of a partition of the unit
// ball about its centre.
//
// Models (a HistogramLayout of `shells` × `sectors` bins, shell outer):
//   - SHELL: 120 concentric shells of equal width over radius [0, 1]; the
//     only pose-invariant model.
//   - SECTOR: 120 sectors, the Voronoi cells on the sphere of 120 nearly
//     uniform directions (SectorDirections: a Fibonacci spiral, radish's
//     choice of an even partition; the paper's own construction was not
//     re-checked); a point goes to the direction closest to it in angle.
//   - SPIDER (their "combined" model, the spiderweb): 6 shells × 20 sectors,
//     120 bins like the others.
// Each histogram counts `samples` points uniform on the surface
// (surface_sampler.h; std::mt19937_64 seeded with `seed` only) and divides by
// their number, so it sums to 1. Radii are those of the mesh as given, so the
// mesh must already lie in the unit ball centred at the origin (baseline.h
// normalises it); a radius ≥ 1 by rounding goes to the outer shell, a point
// at the origin (|p| < 1e-12) to sector 0.
//
// Distance (QuadraticFormDistance): the quadratic form of the paper,
// d(a, b) = sqrt((a − b)ᵀ A (a − b)), A_ij = exp(−σ ‖c_i − c_j‖ / d_max),
// where c_i is the centre of bin i in space (r_s · u_k for shell s at mid
// radius r_s and direction u_k; (r_s, 0, 0) for SHELL, u_k for SECTOR) and
// d_max the largest distance between two centres. A bin thereby counts as
// close to its neighbours, so a shape moved by less than a bin is not scored
// as a different shape. exp(−σ‖x‖) is a positive definite kernel in R³, so A
// is positive definite and d a metric. σ = 10 by default (A between adjacent
// shells ≈ 0.92, 1/e at a tenth of d_max).
//
// Embedding (QuadraticFormDistance::Embed): z = Lᵀx with A = LLᵀ (Cholesky,
// computed once per layout), so ‖z_x − z_y‖₂ = d(x, y) and an index can rank
// by plain Euclidean distance. Should A fail to factor (only positive
// semi-definite in floating point), the factor is diag(√max(λ, 0)) Vᵀ from
// A = V diag(λ) Vᵀ instead; any such factor gives the same distances.
//
// Thread-safe: pure functions; a QuadraticFormDistance is immutable.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_SHAPE_HISTOGRAMS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_SHAPE_HISTOGRAMS_H_

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/baselines/surface_sampler.h"
#include "services/extractor/descriptor/record/vec3.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

struct HistogramLayout {
  int shells = 1;
  int sectors = 1;
  int size() const { return shells * sectors; }
};

inline constexpr HistogramLayout kShellLayout{120, 1};
inline constexpr HistogramLayout kSectorLayout{1, 120};
inline constexpr HistogramLayout kSpiderLayout{6, 20};

inline constexpr int64_t kHistogramSamples = int64_t{1} << 20;
inline constexpr double kQuadraticFormSigma = 10;

// `count` unit directions on a Fibonacci spiral (golden-angle steps in
// longitude, z uniform in (−1, 1)): nearly equal-area Voronoi cells.
// Deterministic; count ≥ 1.
std::vector<Vec3> SectorDirections(int count);

// The histogram of `samples` surface points, layout.size() values, bin
// shell · sectors + sector. InvalidArgumentError for a layout or sample count
// below 1 and for a mesh with zero area.
absl::StatusOr<std::vector<float>> ShapeHistogram(
    const Mesh& mesh, HistogramLayout layout,
    int64_t samples = kHistogramSamples, uint64_t seed = kBaselineSeed);

// The quadratic form distance for one layout; builds A once (size² doubles).
class QuadraticFormDistance {
 public:
  explicit QuadraticFormDistance(HistogramLayout layout,
                                 double sigma = kQuadraticFormSigma);

  // a and b must have layout.size() values.
  double operator()(std::span<const float> a, std::span<const float> b) const;

  double weight(int i, int j) const { return a_[i * n_ + j]; }

  // z = Fx with FᵀF = A (file comment): ‖Embed(a) − Embed(b)‖₂ equals
  // operator()(a, b) up to rounding. x must have layout.size() values.
  std::vector<double> Embed(std::span<const float> x) const;
  // Whether F is the Cholesky factor Lᵀ (else the eigen-decomposition's).
  bool cholesky() const { return cholesky_; }

 private:
  int n_;
  std::vector<double> a_;       // row-major n × n
  std::vector<double> factor_;  // F, row-major n × n
  bool cholesky_ = true;
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_SHAPE_HISTOGRAMS_H_
