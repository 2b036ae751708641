#include "clients/radish/cli_common.h"

#include <algorithm>
#include <chrono>
#include <string>

#include "absl/strings/str_cat.h"
#include "clients/radish/commands.h"
#include "clients/radish/descriptor_choice.h"
#include "clients/radish/profile.h"

namespace radish::cli {
namespace {

// "none", "pca" or "cpca" as the proto enum; false for anything else.
bool AlignmentFromName(const std::string& name, v1::Alignment* out) {
  if (name == "none") {
    *out = v1::ALIGNMENT_NONE;
  } else if (name == "pca") {
    *out = v1::ALIGNMENT_PCA;
  } else if (name == "cpca") {
    *out = v1::ALIGNMENT_CPCA;
  } else {
    return false;
  }
  return true;
}

}  // namespace

int Fail(const CommandIo& io, const char* command, const std::string& message,
         int code) {
  io.err << "radish " << command << ": " << message << "\n";
  io.err.flush();
  return code;
}

absl::StatusOr<v1::DescriptorParams> ParamsFrom(const ProfileOptions& o) {
  absl::StatusOr<Profile> profile = ProfileNamed(o.profile);
  if (!profile.ok()) return profile.status();
  absl::StatusOr<DescriptorChoice> descriptor = DescriptorNamed(o.descriptor);
  if (!descriptor.ok()) return descriptor.status();
  v1::DescriptorParams p;
  if (!o.align.empty()) {
    v1::Alignment a;
    if (!AlignmentFromName(o.align, &a)) {
      return absl::InvalidArgumentError("--align must be none, pca or cpca");
    }
    p.set_align(a);
  }
  if (descriptor->one_component()) {
    // A baseline reads --align alone; the profile's hybrid parameters do not
    // apply, and one given on the command line is a mistake worth naming.
    const bool hybrid_flag = !o.frames.empty() || o.width || o.grid ||
                             o.offset.has_value() || !o.values.empty();
    if (hybrid_flag) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--frames, --width, --grid, --offset and --values are parameters "
          "of the hybrid descriptor; --descriptor ",
          descriptor->kind, " takes only --align"));
    }
    return p;
  }
  // The server checks the list (count, duplicates, --align agreeing).
  for (const std::string& frame : o.frames) {
    v1::Alignment a;
    if (!AlignmentFromName(frame, &a)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--frames: '", frame, "' is not an alignment (none, pca or cpca)"));
    }
    p.add_frames(a);
  }
  // --align alone asks for that single frame, whatever the profile's.
  if (o.align.empty() && o.frames.empty()) {
    for (v1::Alignment a : profile->frames) p.add_frames(a);
  }
  if (o.width < 0)
    return absl::InvalidArgumentError("--width must be positive");
  p.set_image_size(o.width);
  if (o.grid < 0) return absl::InvalidArgumentError("--grid must be positive");
  p.set_grid(o.grid != 0 ? o.grid : profile->grid);
  p.set_gray_offset(o.offset.value_or(profile->gray_offset));
  // The profile's record layout; no flag of its own (docs/retrieval.md).
  p.set_views(profile->views);
  p.set_cube_cells(profile->cube_cells);
  p.set_harmonic_shells(profile->harmonic_shells);
  p.set_harmonic_bands(profile->harmonic_bands);
  p.set_harmonic_scale(profile->harmonic_scale);
  // Poses permute one frame's record; several frames leave them out.
  p.set_pose_group(
      p.frames_size() > 1 && profile->pose_group > 1 ? 1 : profile->pose_group);
  if (o.values == "sqrt" || (o.values.empty() && profile->sqrt_values)) {
    p.set_values(v1::VALUES_SQRT);
  } else if (o.values == "raw") {
    p.set_values(v1::VALUES_RAW);
  } else if (!o.values.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--values must be raw or sqrt, not '", o.values, "'"));
  }
  return p;
}

ExtractorClient MakeExtractorClient(const CommonOptions& options) {
  const ServiceOptions& s = options.services;
  ExtractorClient client(s.extractor, CallDeadline(s), s.security);
  // ParamsFrom() has refused a bad descriptor name before any describe.
  absl::StatusOr<DescriptorChoice> descriptor =
      DescriptorNamed(options.profile.descriptor);
  if (descriptor.ok()) client.set_descriptor_kind(descriptor->kind);
  client.set_max_mesh_bytes(
      static_cast<uint64_t>(std::max<int64_t>(0, s.max_mesh_bytes)));
  return client;
}

IndexClient MakeIndexClient(const ServiceOptions& options) {
  return IndexClient(options.index, CallDeadline(options), options.security);
}

std::chrono::milliseconds CallDeadline(const ServiceOptions& options) {
  return std::chrono::seconds(options.deadline_s);
}

}  // namespace radish::cli
