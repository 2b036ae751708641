#include "services/common/descriptor_convert.h"

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace radish {
namespace {

v1::Alignment AlignmentToProto(Alignment a) {
  switch (a) {
    case Alignment::kNone:
      return v1::ALIGNMENT_NONE;
    case Alignment::kPca:
      return v1::ALIGNMENT_PCA;
    case Alignment::kCpca:
      return v1::ALIGNMENT_CPCA;
  }
  return v1::ALIGNMENT_UNSPECIFIED;
}

// `field` names the value in the error; UNSPECIFIED is the caller's case.
absl::StatusOr<Alignment> AlignmentFromProto(int a, absl::string_view field) {
  switch (a) {
    case v1::ALIGNMENT_NONE:
      return Alignment::kNone;
    case v1::ALIGNMENT_PCA:
      return Alignment::kPca;
    case v1::ALIGNMENT_CPCA:
      return Alignment::kCpca;
    default:
      return absl::InvalidArgumentError(absl::StrCat(
          field, " is ", a,
          "; it must be ALIGNMENT_NONE, ALIGNMENT_PCA or ALIGNMENT_CPCA"));
  }
}

}  // namespace

absl::StatusOr<DescriptorParams> ParamsFromProto(
    const v1::DescriptorParams& proto, const DescriptorParams& defaults) {
  DescriptorParams p = defaults;
  if (proto.has_bin_degrees()) p.bin_degrees = proto.bin_degrees();
  if (proto.has_grid()) p.grid = static_cast<int>(proto.grid());
  if (proto.has_gray_offset()) p.gray_offset = proto.gray_offset();
  if (proto.has_image_size())
    p.image_size = static_cast<int>(proto.image_size());
  if (proto.has_views()) p.views = static_cast<int>(proto.views());
  if (proto.align() != v1::ALIGNMENT_UNSPECIFIED) {
    absl::StatusOr<Alignment> a = AlignmentFromProto(proto.align(), "align");
    if (!a.ok()) return a.status();
    p.align = *a;
    // An alignment without frames asks for that single frame, whatever
    // frames the defaults have.
    p.frames.clear();
  }
  if (proto.frames_size() > 0) {
    p.frames.clear();
    for (int i = 0; i < proto.frames_size(); ++i) {
      absl::StatusOr<Alignment> a =
          AlignmentFromProto(proto.frames(i), absl::StrCat("frames[", i, "]"));
      if (!a.ok()) return a.status();
      p.frames.push_back(*a);
    }
    if (proto.align() == v1::ALIGNMENT_UNSPECIFIED) p.align = p.frames.front();
  }
  // As grid and views: an out-of-range value (a cast may make it negative)
  // is refused by ValidateParams below.
  if (proto.has_cube_cells())
    p.cube_cells = static_cast<int>(proto.cube_cells());
  if (proto.has_harmonic_shells())
    p.harmonic_shells = static_cast<int>(proto.harmonic_shells());
  if (proto.has_harmonic_bands())
    p.harmonic_bands = static_cast<int>(proto.harmonic_bands());
  if (proto.has_harmonic_scale()) p.harmonic_scale = proto.harmonic_scale();
  if (proto.has_pose_group())
    p.pose_group = static_cast<int>(proto.pose_group());
  switch (proto.values()) {
    case v1::VALUES_UNSPECIFIED:
      break;
    case v1::VALUES_RAW:
      p.sqrt_values = false;
      break;
    case v1::VALUES_SQRT:
      p.sqrt_values = true;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("values is ", proto.values(),
                       "; it must be VALUES_RAW or VALUES_SQRT"));
  }
  if (absl::Status s = ValidateParams(p); !s.ok()) return s;
  return p;
}

void ParamsToProto(const DescriptorParams& p, v1::DescriptorParams* proto) {
  proto->set_bin_degrees(p.bin_degrees);
  proto->set_grid(p.grid);
  proto->set_gray_offset(p.gray_offset);
  proto->set_image_size(p.image_size);
  proto->set_align(AlignmentToProto(p.align));
  proto->set_views(p.views);
  proto->clear_frames();
  if (p.frame_count() > 1) {
    for (Alignment a : p.frames) proto->add_frames(AlignmentToProto(a));
  }
  proto->set_values(p.sqrt_values ? v1::VALUES_SQRT : v1::VALUES_RAW);
  proto->set_cube_cells(p.cube_cells);
  proto->set_harmonic_shells(p.harmonic_shells);
  if (p.harmonic_shells > 0) {
    proto->set_harmonic_bands(p.harmonic_bands);
    proto->set_harmonic_scale(p.harmonic_scale);
  }
  proto->set_pose_group(p.pose_group);
}

void DescriptorToProto(const Descriptor& d, v1::Descriptor* proto) {
  proto->set_version(d.version);
  if (d.params_key.empty()) {
    ParamsToProto(d.params, proto->mutable_params());
  } else {
    // Another kind: its key is its identity; of the params only align means
    // anything to it.
    proto->set_params_key(d.params_key);
    proto->mutable_params()->set_align(AlignmentToProto(d.params.align));
  }
  proto->mutable_global()->Assign(d.global.begin(), d.global.end());
  proto->mutable_local()->Assign(d.local.begin(), d.local.end());
  // Mean L1 stays unset, as every record was before metrics existed.
  if (d.metric == DescriptorMetric::kL2) proto->set_metric(v1::METRIC_L2);
  v1::MeshFacts* f = proto->mutable_facts();
  f->set_vertices(d.facts.vertices);
  f->set_triangles(d.facts.triangles);
  f->set_total_area(d.facts.total_area);
  v1::Ball* b = f->mutable_bounding_ball();
  b->set_center_x(d.facts.bounding_ball.center.x);
  b->set_center_y(d.facts.bounding_ball.center.y);
  b->set_center_z(d.facts.bounding_ball.center.z);
  b->set_radius(d.facts.bounding_ball.radius);
}

absl::StatusOr<Descriptor> DescriptorFromProto(const v1::Descriptor& proto) {
  Descriptor d;
  d.version = proto.version();
  if (!proto.params_key().empty()) {
    if (d.version == kDescriptorVersion) {
      return absl::InvalidArgumentError(
          absl::StrCat("a ", kDescriptorVersion,
                       " descriptor has no params_key (its identity is its "
                       "params); params_key is for other descriptor kinds"));
    }
    // Another kind: its sizes are its own, checked against the index's
    // locked identity.
    d.params_key = proto.params_key();
    if (proto.params().align() != v1::ALIGNMENT_UNSPECIFIED) {
      absl::StatusOr<Alignment> a =
          AlignmentFromProto(proto.params().align(), "params.align");
      if (!a.ok()) return a.status();
      d.params.align = *a;
    }
  } else {
    absl::StatusOr<DescriptorParams> params = ParamsFromProto(proto.params());
    if (!params.ok()) return params.status();
    d.params = *params;
  }
  if (d.params_key.empty() && (proto.global_size() != d.params.global_size() ||
                               proto.local_size() != d.params.local_size())) {
    return absl::InvalidArgumentError(
        absl::StrCat("descriptor has ", proto.global_size(), " global and ",
                     proto.local_size(), " local values; its parameters need ",
                     d.params.global_size(), " and ", d.params.local_size()));
  }
  switch (proto.metric()) {
    case v1::METRIC_UNSPECIFIED:
    case v1::METRIC_MEAN_L1:
      d.metric = DescriptorMetric::kMeanL1;
      break;
    case v1::METRIC_L2:
      if (d.params_key.empty()) {
        return absl::InvalidArgumentError(
            absl::StrCat("a ", kDescriptorVersion,
                         " descriptor is compared by mean L1 (spec §1.7); "
                         "metric METRIC_L2 is for other descriptor kinds"));
      }
      d.metric = DescriptorMetric::kL2;
      break;
    default:
      return absl::InvalidArgumentError(
          absl::StrCat("metric is ", static_cast<int>(proto.metric()),
                       "; it must be METRIC_MEAN_L1 or METRIC_L2"));
  }
  d.global.assign(proto.global().begin(), proto.global().end());
  d.local.assign(proto.local().begin(), proto.local().end());
  const v1::MeshFacts& f = proto.facts();
  d.facts.vertices = f.vertices();
  d.facts.triangles = f.triangles();
  d.facts.total_area = f.total_area();
  d.facts.bounding_ball.center = {f.bounding_ball().center_x(),
                                  f.bounding_ball().center_y(),
                                  f.bounding_ball().center_z()};
  d.facts.bounding_ball.radius = f.bounding_ball().radius();
  return d;
}

}  // namespace radish
