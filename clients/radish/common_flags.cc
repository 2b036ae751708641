#include "clients/radish/common_flags.h"

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "clients/radish/descriptor_flag.h"
#include "clients/radish/profile.h"
#include "services/common/bearer_tokens.h"
#include "services/common/server_security.h"

ABSL_FLAG(std::string, extractor, "127.0.0.1:50051",
          "radish-extractor address");
ABSL_FLAG(std::string, index, "127.0.0.1:50052", "radish-index address");
ABSL_FLAG(bool, json, false, "machine-readable output: one JSON object a line");
ABSL_FLAG(int, deadline_s, 60, "deadline of each call, in seconds");
ABSL_FLAG(int64_t, max_mesh_bytes, radish::cli::kDefaultMaxMeshBytes,
          "largest mesh file sent, in bytes: the extractor's "
          "--max_mesh_bytes (a larger file is refused before it is read)");
ABSL_FLAG(std::string, align, "",
          "descriptor alignment: none, pca or cpca (default: the server's)");
ABSL_FLAG(std::string, out, "",
          "where results go: render: a folder for the PNG files; eval: a "
          "results JSON file; plot: the SVG file");
ABSL_FLAG(int, width, 0, "rendered view width W (default: the server's, 256)");
ABSL_FLAG(int, grid, 0,
          "local centres per axis N, so N^3 centres give each vertex its gray "
          "(default: the --profile's: 2 for radish; the server's, 3, for "
          "paper)");
ABSL_FLAG(std::optional<double>, offset, std::nullopt,
          "gray offset o in [0, 1): grays span [o, 1] instead of [0, 1] "
          "(default: the --profile's: 0.25 for radish; the server's, 0, for "
          "paper)");
ABSL_FLAG(std::vector<std::string>, frames, {},
          "comma list of 2 or 3 distinct alignments (none, pca, cpca) whose "
          "descriptors are concatenated, e.g. none,cpca; the first is the "
          "alignment, so --align may be left out. One rendering per frame. "
          "Default: the --profile's (radish: none,cpca; paper: the server's "
          "single frame); --align alone asks for that single frame");
ABSL_FLAG(std::string, values, "",
          "descriptor values: raw (SPEC's) or sqrt (every value replaced by "
          "its square root, so L1 distances compare square roots); default: "
          "the --profile's (sqrt for radish, raw for paper)");
ABSL_FLAG(std::string, tls_ca, "",
          "CA certificate of the services, PEM; enables TLS (default: "
          "plaintext)");
ABSL_FLAG(std::string, tls_cert, "",
          "client certificate chain, PEM, for services that require one");
ABSL_FLAG(std::string, tls_key, "", "private key of --tls_cert, PEM");
ABSL_FLAG(std::string, tls_server_name, "",
          "name to check the services' certificates against instead of the "
          "host of --extractor / --index");
ABSL_FLAG(std::string, token_file, "",
          "file whose first line (after '#' comments) is the bearer token; "
          "default: the RADISH_TOKEN environment variable");

namespace radish::cli {
namespace {

// Filled once by LoadChannelSecurityFlags(), before any client exists.
ChannelSecurity& Security() {
  static ChannelSecurity* security = new ChannelSecurity();
  return *security;
}

}  // namespace

absl::Status LoadChannelSecurityFlags() {
  ChannelSecurity security;
  const std::string ca = absl::GetFlag(FLAGS_tls_ca);
  const std::string cert = absl::GetFlag(FLAGS_tls_cert);
  const std::string key = absl::GetFlag(FLAGS_tls_key);
  if (cert.empty() != key.empty()) {
    return absl::InvalidArgumentError(
        "--tls_cert and --tls_key go together: give both or neither");
  }
  if (ca.empty() &&
      (!cert.empty() || !absl::GetFlag(FLAGS_tls_server_name).empty())) {
    return absl::InvalidArgumentError(
        "--tls_cert and --tls_server_name need --tls_ca (the services' CA), "
        "which turns TLS on");
  }
  if (!ca.empty()) {
    absl::StatusOr<std::string> pem = ReadSecretFile(ca, "--tls_ca");
    if (!pem.ok()) return pem.status();
    security.root_certs = *std::move(pem);
  }
  if (!cert.empty()) {
    absl::StatusOr<std::string> pem = ReadSecretFile(cert, "--tls_cert");
    if (!pem.ok()) return pem.status();
    security.client_cert = *std::move(pem);
    pem = ReadSecretFile(key, "--tls_key");
    if (!pem.ok()) return pem.status();
    security.client_key = *std::move(pem);
  }
  security.server_name = absl::GetFlag(FLAGS_tls_server_name);
  const std::string token_file = absl::GetFlag(FLAGS_token_file);
  if (!token_file.empty()) {
    absl::StatusOr<std::string> contents =
        ReadSecretFile(token_file, "--token_file");
    if (!contents.ok()) return contents.status();
    std::vector<std::string> tokens = ParseTokenFile(*contents);
    if (tokens.empty()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--token_file ", token_file, " holds no token"));
    }
    security.token = tokens.front();
  } else if (const char* env = std::getenv("RADISH_TOKEN"); env != nullptr) {
    security.token = std::string(absl::StripAsciiWhitespace(env));
  }
  Security() = std::move(security);
  return absl::OkStatus();
}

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

absl::StatusOr<v1::DescriptorParams> ParamsFromFlags() {
  absl::StatusOr<Profile> profile = ProfileFromFlags();
  if (!profile.ok()) return profile.status();
  absl::StatusOr<DescriptorChoice> descriptor = DescriptorFromFlags();
  if (!descriptor.ok()) return descriptor.status();
  v1::DescriptorParams p;
  const std::string align = absl::GetFlag(FLAGS_align);
  if (!align.empty()) {
    v1::Alignment a;
    if (!AlignmentFromName(align, &a)) {
      return absl::InvalidArgumentError("--align must be none, pca or cpca");
    }
    p.set_align(a);
  }
  if (descriptor->one_component()) {
    // A baseline reads --align alone; the profile's hybrid parameters do not
    // apply, and one given on the command line is a mistake worth naming.
    const bool hybrid_flag =
        !absl::GetFlag(FLAGS_frames).empty() || absl::GetFlag(FLAGS_width) ||
        absl::GetFlag(FLAGS_grid) || absl::GetFlag(FLAGS_offset).has_value() ||
        !absl::GetFlag(FLAGS_values).empty();
    if (hybrid_flag) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--frames, --width, --grid, --offset and --values are parameters "
          "of the hybrid descriptor; --descriptor ",
          descriptor->kind, " takes only --align"));
    }
    return p;
  }
  // The server checks the list (count, duplicates, --align agreeing).
  for (const std::string& frame : absl::GetFlag(FLAGS_frames)) {
    v1::Alignment a;
    if (!AlignmentFromName(frame, &a)) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--frames: '", frame, "' is not an alignment (none, pca or cpca)"));
    }
    p.add_frames(a);
  }
  // --align alone asks for that single frame, whatever the profile's.
  if (align.empty() && absl::GetFlag(FLAGS_frames).empty()) {
    for (v1::Alignment a : profile->frames) p.add_frames(a);
  }
  if (absl::GetFlag(FLAGS_width) < 0) {
    return absl::InvalidArgumentError("--width must be positive");
  }
  p.set_image_size(absl::GetFlag(FLAGS_width));
  if (absl::GetFlag(FLAGS_grid) < 0) {
    return absl::InvalidArgumentError("--grid must be positive");
  }
  p.set_grid(absl::GetFlag(FLAGS_grid) != 0 ? absl::GetFlag(FLAGS_grid)
                                            : profile->grid);
  p.set_gray_offset(absl::GetFlag(FLAGS_offset).value_or(profile->gray_offset));
  // The profile's record layout; no flag of its own (docs/retrieval.md).
  p.set_views(profile->views);
  p.set_cube_cells(profile->cube_cells);
  p.set_harmonic_shells(profile->harmonic_shells);
  p.set_harmonic_bands(profile->harmonic_bands);
  p.set_harmonic_scale(profile->harmonic_scale);
  // Poses permute one frame's record; several frames leave them out.
  p.set_pose_group(
      p.frames_size() > 1 && profile->pose_group > 1 ? 1 : profile->pose_group);
  const std::string values = absl::GetFlag(FLAGS_values);
  if (values == "sqrt" || (values.empty() && profile->sqrt_values)) {
    p.set_values(v1::VALUES_SQRT);
  } else if (values == "raw") {
    p.set_values(v1::VALUES_RAW);
  } else if (!values.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--values must be raw or sqrt, not '", values, "'"));
  }
  return p;
}

ExtractorClient MakeExtractorClient() {
  ExtractorClient client(absl::GetFlag(FLAGS_extractor),
                         std::chrono::seconds(absl::GetFlag(FLAGS_deadline_s)),
                         Security());
  // ParamsFromFlags() has refused a bad --descriptor before any describe.
  absl::StatusOr<DescriptorChoice> descriptor = DescriptorFromFlags();
  if (descriptor.ok()) client.set_descriptor_kind(descriptor->kind);
  client.set_max_mesh_bytes(static_cast<uint64_t>(
      std::max<int64_t>(0, absl::GetFlag(FLAGS_max_mesh_bytes))));
  return client;
}

IndexClient MakeIndexClient() {
  return IndexClient(absl::GetFlag(FLAGS_index), CallDeadline(), Security());
}

std::chrono::milliseconds CallDeadline() {
  return std::chrono::seconds(absl::GetFlag(FLAGS_deadline_s));
}

}  // namespace radish::cli
