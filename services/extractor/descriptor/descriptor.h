// The descriptor record (SPEC §1.8) and its parameters: plain data, no
// behaviour beyond validation and identity. Services convert it to and from
// the radish.v1.Descriptor message.
#ifndef RADISH_DESCRIPTOR_DESCRIPTOR_H_
#define RADISH_DESCRIPTOR_DESCRIPTOR_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/status.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/geometry/pose_align.h"

namespace radish {

inline constexpr char kDescriptorVersion[] = "radish-rd/1";

struct DescriptorParams {
  double bin_degrees = 30;             // SPEC §1.4: must divide 180
  int grid = 3;                        // SPEC §1.5: N, local centres N^3
  double gray_offset = 0;              // SPEC §1.5: o in [0, 1)
  int image_size = 256;                // SPEC §1.6: W
  Alignment align = Alignment::kNone;  // SPEC §1.3 (paper-exact default)
  int views = 13;                      // SPEC §1.6: the fixed 13-view set

  int global_size() const;  // (180/bin) * (360/bin): 72 by default
  int local_size() const;   // views * 36: 468
};

bool operator==(const DescriptorParams& a, const DescriptorParams& b);

// InvalidArgumentError naming the bad field and the allowed range.
absl::Status ValidateParams(const DescriptorParams& params);

// "bin=30,grid=3,offset=0,width=256,align=none,views=13": the identity two
// descriptors must share to be compared.
std::string ParamsKey(const DescriptorParams& params);

// Facts about the mesh as read, before normalisation.
struct MeshFacts {
  uint64_t vertices = 0;   // referenced vertices
  uint64_t triangles = 0;  // after triangulation
  double total_area = 0;   // in the file's units
  Ball bounding_ball;      // minimum enclosing ball, in the file's units
};

struct Descriptor {
  std::string version = kDescriptorVersion;
  DescriptorParams params;
  std::vector<float> global;  // G, params.global_size() values
  std::vector<float> local;   // L, params.local_size() values
  MeshFacts facts;
};

}  // namespace radish

#endif  // RADISH_DESCRIPTOR_DESCRIPTOR_H_
