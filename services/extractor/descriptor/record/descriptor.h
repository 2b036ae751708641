// The descriptor record (spec §1.8) and its parameters: plain data, no
// behaviour beyond validation and identity. Services convert it to and from
// the radish.v1.Descriptor message.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_DESCRIPTOR_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_DESCRIPTOR_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "services/extractor/descriptor/record/alignment.h"
#include "services/extractor/descriptor/record/ball.h"

namespace radish {

inline constexpr char kDescriptorVersion[] = "radish-rd/1";

// Most frames one descriptor may concatenate (there are three alignments).
inline constexpr int kMaxFrames = 3;

struct DescriptorParams {
  double bin_degrees = 30;             // spec §1.4: must divide 180
  int grid = 3;                        // spec §1.5: N, local centres N^3
  double gray_offset = 0;              // spec §1.5: o in [0, 1)
  int image_size = 256;                // spec §1.6: W
  Alignment align = Alignment::kNone;  // spec §1.3 (paper-exact default)
  // spec §1.6's 13 views, or 26: those and their opposites
  // (StandardAndOppositeViews), which every cube pose permutes (poses.h).
  int views = 13;
  // Frames (docs/descriptor.md): the alignments whose descriptors are
  // concatenated, G = [G_a1 | G_a2 ...] and L = [L_a1 | L_a2 ...]. Empty:
  // the single frame `align`, as spec defines. Otherwise 1 to kMaxFrames
  // distinct alignments with frames[0] == align.
  std::vector<Alignment> frames;
  // Every value of G and L replaced by sqrt(max(v, 0)) at the end, so L1
  // over the result is the L1 of square roots. Not in spec; off by default.
  bool sqrt_values = false;
  // G over a cube map of cube_cells x cube_cells cells a face
  // (geometry/cube_radial_histogram.h) instead of spec's (phi, theta) bins;
  // 0: spec's bins.
  int cube_cells = 0;
  // Rotation-invariant spherical-harmonic shell energies
  // (geometry/harmonic_shells.h), harmonic_shells x harmonic_bands values
  // times harmonic_scale, appended to G after every frame (and after
  // sqrt_values, which they do not take); 0 shells: none.
  int harmonic_shells = 0;
  int harmonic_bands = 16;
  double harmonic_scale = 1;
  // 1, or 24 / 48: two records compare by the minimum over the cube group's
  // poses of one of them (RecordPosePermutations, poses.h). Needs 26 views,
  // a cube-map G and one frame, so that every pose permutes the values.
  int pose_group = 1;

  // `frames`, or {align} when it is empty.
  std::vector<Alignment> FrameAlignments() const;
  int frame_count() const;  // FrameAlignments().size()
  // Per frame: (180/bin) * (360/bin) = 72 and views * 36 = 468 by default;
  // the totals scale by frame_count().
  int frame_global_size() const;
  int frame_local_size() const;
  int harmonic_size() const;  // harmonic_shells * harmonic_bands
  int global_size() const;    // frames * frame_global_size + harmonic_size
  int local_size() const;
};

// Frames compare by FrameAlignments(): {} and {align} are the same.
bool operator==(const DescriptorParams& a, const DescriptorParams& b);

// InvalidArgumentError naming the bad field and the allowed range.
absl::Status ValidateParams(const DescriptorParams& params);

// "bin=30,grid=3,offset=0,width=256,align=none,views=13": the identity two
// descriptors must share to be compared. Several frames join their names
// with '+' ("align=none+cpca") and sqrt values add "values=sqrt" before
// views; single-frame raw keys are exactly those of spec's descriptor.
std::string ParamsKey(const DescriptorParams& params);

// The inverse of ParamsKey. ParamsKey prints doubles with %g, so bin and
// offset come back to 6 significant digits. InvalidArgumentError for any
// other text; the values themselves are not validated.
absl::StatusOr<DescriptorParams> ParseParamsKey(absl::string_view key);

// Facts about the mesh as read, before normalisation.
struct MeshFacts {
  uint64_t vertices = 0;   // referenced vertices
  uint64_t triangles = 0;  // after triangulation
  double total_area = 0;   // in the file's units
  Ball bounding_ball;      // minimum enclosing ball, in the file's units
};

// How the index compares two records' vectors (docs/baselines.md): spec's
// mean L1, or the Euclidean norm of the difference (the shape histograms,
// whose stored vectors are Cholesky-transformed so that it equals their
// quadratic form distance).
enum class DescriptorMetric { kMeanL1, kL2 };

// The hybrid's record, and the record of every other descriptor kind
// (descriptor_kind.h) with the same fields: a kind other than the hybrid
// sets its own version and params_key, puts its feature in `global` and
// leaves `local` empty (one component); its `params` are then unused.
struct Descriptor {
  std::string version = kDescriptorVersion;
  DescriptorParams params;
  // Empty for the hybrid, whose key is ParamsKey(params); otherwise the
  // kind's parameter identity, e.g. "shells=6,sectors=20,...,align=cpca".
  std::string params_key;
  std::vector<float> global;  // G, params.global_size() values
  std::vector<float> local;   // L, params.local_size() values
  DescriptorMetric metric = DescriptorMetric::kMeanL1;
  MeshFacts facts;
};

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RECORD_DESCRIPTOR_H_
