// The D2 shape distribution (Osada, Funkhouser, Chazelle, Dobkin, "Shape
// distributions", ACM TOG 21(4), 2002): the distribution of the distance
// between two random points on the surface.
//
// Construction, with the paper's parameters as defaults:
//   - N = 1024² pairs of points, each point uniform on the surface
//     (surface_sampler.h), drawn from std::mt19937_64 seeded with `seed` only.
//   - Scale: distances are divided by their mean over the N pairs (the
//     paper's preferred normalisation), so the variable is s = d / mean(d).
//   - A histogram of B = 1024 equal bins over [0, range) (range = 4 means),
//     divided by N and by the bin width: a density. Pairs at s ≥ range are
//     counted by N but fall in no bin, so the density integrates to the share
//     of pairs below the range (1.0000 to four places for every dev-set mesh).
//   - V = 64 vertices of a piecewise-linear function: vertex k is the mean
//     density of bins [k·B/V, (k+1)·B/V) and sits at the centre of that span.
// The feature is the V vertex values (floats). With scale_by_mean = false the
// distances stay in the units of the mesh (after the unit-ball normalisation,
// d ∈ [0, 2]) and range is in those units.
//
// Distance (D2Distance): the L1 norm of the difference of the two
// piecewise-linear PDFs (the paper's "PDF L1"), integrated exactly: linear
// between neighbouring vertices, constant over the half spans at both ends.
//
// Pure functions; thread-safe.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_D2_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_D2_H_

#include <cstdint>
#include <span>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/baselines/surface_sampler.h"
#include "services/extractor/descriptor/mesh/mesh.h"

namespace radish {

struct D2Options {
  int64_t pairs = int64_t{1024} * 1024;  // N
  int bins = 1024;                       // B
  int vertices = 64;                     // V; must divide B
  bool scale_by_mean = true;
  double range = 4;  // in means (or in mesh units without scale_by_mean)
  uint64_t seed = kBaselineSeed;
};

// InvalidArgumentError for options out of range (pairs < 1, bins < 1,
// vertices not dividing bins, range ≤ 0) and for a mesh with zero area or
// whose sampled distances are all zero. The mesh is taken as it is: callers
// normalise first (baseline.h does).
absl::StatusOr<std::vector<float>> D2Descriptor(const Mesh& mesh,
                                                const D2Options& options = {});

// L1 between the two PDFs; `vertex_spacing` = range / V, the width between
// vertices (4 / 64 for the defaults). a and b must have the same size.
double D2Distance(std::span<const float> a, std::span<const float> b,
                  double vertex_spacing = 4.0 / 64);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_BASELINES_D2_H_
