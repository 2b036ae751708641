// Spherical-harmonic shell energies: a rotation-invariant description of how
// a surface's area is spread over directions at each distance from the
// centre (after Kazhdan, Funkhouser and Rusinkiewicz, "Rotation invariant
// spherical harmonic representation of 3D shape descriptors", SGP 2003).
//
// The surface is sampled at `samples` points placed by area: sample j lies in
// the triangle whose cumulative area passes (j + 1/2) A / samples, at a
// stratified position inside it. The placement depends on the triangles'
// order and areas only, so rotating the mesh rotates the samples with it.
// Each sample of weight A / samples at distance r from the centre (the
// area-weighted centroid) is split linearly between the two nearest of
// `shells` shells spread evenly over r in [0, 2 rms] (rms: the samples' root
// mean square distance; farther samples go to the last shell), and adds its
// weight times Y_lm(direction) to that shell's coefficients. The energy of
// band l on shell s is sqrt(sum_m |c_slm|^2), which no rotation about the
// centre changes; the values are divided by the total area, so the result
// is also invariant to scale.
//
// Thread-safe (pure functions). O(samples * bands^2).
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_HARMONIC_SHELLS_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_HARMONIC_SHELLS_H_

#include <vector>

#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/vec3.h"

namespace radish {

struct HarmonicShellParams {
  int shells = 16;     // radial shells over [0, 2 rms]
  int bands = 16;      // harmonic degrees l = 0 .. bands - 1
  int samples = 4096;  // surface samples placed by area
};

// True when every field is in its range (shells, bands 1..64, samples
// 16..1<<20).
bool IsValidHarmonicShellParams(const HarmonicShellParams& params);

// Row-major, shell outer, band inner: shells * bands values. Empty for
// invalid params or a mesh without area.
std::vector<float> HarmonicShellEnergies(const Mesh& mesh,
                                         const HarmonicShellParams& params);

// The area-weighted surface samples HarmonicShellEnergies uses: positions
// and one common weight (A / samples). Exposed for tests.
std::vector<Vec3> AreaSamples(const Mesh& mesh, int samples);

// Fully normalised complex spherical harmonics' coefficients of point masses:
// out[l * (l + 1) / 2 + m] (m = 0..l, re and im interleaved) += weight *
// conj(Y_lm(direction)) for l < bands. direction must have unit length.
// Exposed for tests (checked against std::sph_legendre).
void AddHarmonics(const Vec3& direction, double weight, int bands, double* out);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_GEOMETRY_HARMONIC_SHELLS_H_
