#include "clients/radish/profile.h"

#include <optional>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "services/common/descriptor_convert.h"

namespace radish::cli {
namespace {

// The profile an index reports, as the record library's type.
absl::StatusOr<Profile> ProfileOfIndex(const v1::IndexProfile& p) {
  Profile out;
  out.name = p.name();
  // Every field is set for the hybrid; a baseline's carry align alone.
  absl::StatusOr<DescriptorParams> params = ParamsFromProto(p.params());
  if (!params.ok()) {
    return absl::FailedPreconditionError(
        absl::StrCat("the index's profile ", p.name(),
                     " has parameters this client cannot "
                     "read (",
                     params.status().message(), "); give --profile"));
  }
  out.params = *std::move(params);
  out.ranking = {.weight_local = p.weight_local(),
                 .context_k = static_cast<int>(p.context_k())};
  return out;
}

std::optional<Alignment> AlignmentFlag(const std::string& name) {
  Alignment a;
  if (!ParseAlignment(name, &a)) return std::nullopt;
  return a;
}

}  // namespace

absl::StatusOr<ChosenProfile> ChooseProfile(const ProfileOptions& options,
                                            const v1::StatsResponse* stats) {
  ChosenProfile chosen;
  const bool index_has = stats != nullptr && stats->has_profile();
  const std::string descriptor =
      !options.descriptor.empty()
          ? options.descriptor
          : (index_has && !stats->profile().descriptor_kind().empty()
                 ? stats->profile().descriptor_kind()
                 : "hybrid");
  absl::StatusOr<DescriptorChoice> choice = DescriptorNamed(descriptor);
  if (!choice.ok()) return choice.status();
  chosen.descriptor = *std::move(choice);
  if (!options.profile.empty()) {
    absl::StatusOr<Profile> named = ProfileNamed(options.profile);
    if (!named.ok()) {
      return absl::InvalidArgumentError(
          absl::StrCat("--profile: ", named.status().message()));
    }
    chosen.profile = *std::move(named);
    return chosen;
  }
  if (index_has) {
    absl::StatusOr<Profile> p = ProfileOfIndex(stats->profile());
    if (!p.ok()) return p.status();
    chosen.profile = *std::move(p);
    chosen.from_index = true;
    return chosen;
  }
  chosen.profile = *ProfileNamed(kDefaultProfile);
  return chosen;
}

absl::Status CheckProfileFlags(const ProfileOptions& options) {
  if (!(options.weight_local >= 0 && options.weight_local <= 1)) {
    return absl::InvalidArgumentError(
        "--weight_local must be in (0, 1] (0: the index's profile's)");
  }
  if (options.context_k && *options.context_k < 0) {
    return absl::InvalidArgumentError("--context_k must be >= 0 (0: off)");
  }
  absl::StatusOr<ChosenProfile> chosen = ChooseProfile(options, nullptr);
  if (!chosen.ok()) return chosen.status();
  return ParamsFrom(options, *chosen).status();
}

absl::StatusOr<v1::DescriptorParams> ParamsFrom(const ProfileOptions& o,
                                                const ChosenProfile& chosen) {
  DescriptorParams p = chosen.profile.params;
  if (!o.align.empty()) {
    std::optional<Alignment> a = AlignmentFlag(o.align);
    if (!a)
      return absl::InvalidArgumentError("--align must be none, pca or cpca");
    p.align = *a;
    p.frames.clear();  // --align alone asks for that single frame
  }
  v1::DescriptorParams proto;
  if (chosen.descriptor.one_component()) {
    // A baseline reads the alignment alone; the hybrid's parameters do not
    // apply, and one given on the command line is a mistake worth naming.
    const bool hybrid_flag = !o.frames.empty() || o.width || o.grid ||
                             o.offset.has_value() || !o.values.empty();
    if (hybrid_flag) {
      return absl::InvalidArgumentError(absl::StrCat(
          "--frames, --width, --grid, --offset and --values are parameters "
          "of the hybrid descriptor; --descriptor ",
          chosen.descriptor.kind, " takes only --align"));
    }
    v1::DescriptorParams all;
    ParamsToProto(p, &all);
    proto.set_align(all.align());
    return proto;
  }
  if (!o.frames.empty()) {
    // The server checks the list (count, duplicates, --align agreeing).
    p.frames.clear();
    for (const std::string& frame : o.frames) {
      std::optional<Alignment> a = AlignmentFlag(frame);
      if (!a) {
        return absl::InvalidArgumentError(absl::StrCat(
            "--frames: '", frame, "' is not an alignment (none, pca or cpca)"));
      }
      p.frames.push_back(*a);
    }
    if (o.align.empty()) p.align = p.frames.front();
    // Poses permute one frame's record; several frames leave them out.
    if (p.frame_count() > 1) p.pose_group = 1;
  }
  if (o.width < 0)
    return absl::InvalidArgumentError("--width must be positive");
  if (o.width > 0) p.image_size = o.width;
  if (o.grid < 0) return absl::InvalidArgumentError("--grid must be positive");
  if (o.grid > 0) p.grid = o.grid;
  if (o.offset) p.gray_offset = *o.offset;
  if (o.values == "sqrt") {
    p.sqrt_values = true;
  } else if (o.values == "raw") {
    p.sqrt_values = false;
  } else if (!o.values.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat("--values must be raw or sqrt, not '", o.values, "'"));
  }
  ParamsToProto(p, &proto);
  // Several frames: the list as given, for the server to check.
  if (!o.frames.empty()) {
    proto.clear_frames();
    for (Alignment a : p.frames) {
      v1::DescriptorParams one;
      DescriptorParams with;
      with.align = a;
      ParamsToProto(with, &one);
      proto.add_frames(one.align());
    }
  }
  return proto;
}

absl::Status CheckIndexTakes(const ChosenProfile& chosen,
                             const v1::DescriptorParams& params,
                             const v1::StatsResponse& stats) {
  if (!stats.has_profile() || chosen.descriptor.one_component()) {
    return absl::OkStatus();  // a baseline's identity is the server's to check
  }
  const v1::IndexProfile& held = stats.profile();
  absl::StatusOr<DescriptorParams> p = ParamsFromProto(params);
  if (!p.ok()) return p.status();
  const std::string key = ParamsKey(*p);
  if (held.descriptor_version() == kDescriptorVersion &&
      held.params_key() == key) {
    return absl::OkStatus();
  }
  return absl::FailedPreconditionError(absl::StrCat(
      "the index's profile is ", held.name(), " (", held.descriptor_version(),
      " [", held.params_key(), "]), but these flags describe ",
      kDescriptorVersion, " [", key,
      "]; drop --profile and the descriptor "
      "flags to use the index's, or point --index at an index of this "
      "profile"));
}

absl::Status SetRanking(const ProfileOptions& options,
                        const ChosenProfile& chosen,
                        v1::SearchRequest* request) {
  const bool component = request->component() == v1::COMPONENT_GLOBAL ||
                         request->component() == v1::COMPONENT_LOCAL;
  if (chosen.descriptor.one_component() || component) {
    // Only the hybrid ranking has a local share; contextual ranking is the
    // hybrid's too, and a profile's k is not asked for here.
    if (options.weight_local != 0) {
      return absl::InvalidArgumentError(
          "--weight_local weighs the hybrid's two components; a baseline "
          "descriptor or a single component has one");
    }
    if (options.context_k) {
      if (*options.context_k < 0) {
        return absl::InvalidArgumentError("--context_k must be >= 0 (0: off)");
      }
      request->set_context_k(static_cast<uint32_t>(*options.context_k));
    }
    return absl::OkStatus();
  }
  const Ranking& profile = chosen.profile.ranking;
  const double w = options.weight_local != 0 ? options.weight_local
                   : chosen.from_index       ? 0
                                             : profile.weight_local;
  if (!(w >= 0 && w <= 1)) {  // NaN fails too
    return absl::InvalidArgumentError(
        "--weight_local must be in (0, 1] (0: the index's profile's)");
  }
  request->set_weight_local(w);
  if (options.context_k) {
    if (*options.context_k < 0) {
      return absl::InvalidArgumentError("--context_k must be >= 0 (0: off)");
    }
    request->set_context_k(static_cast<uint32_t>(*options.context_k));
  } else if (!chosen.from_index) {
    request->set_context_k(static_cast<uint32_t>(profile.context_k));
  }
  return absl::OkStatus();
}

std::string DescribeRanking(const v1::Ranking& r) {
  if (r.component() == v1::COMPONENT_GLOBAL ||
      r.component() == v1::COMPONENT_LOCAL) {
    return absl::StrCat(
        "ranking: the ",
        r.component() == v1::COMPONENT_GLOBAL ? "global" : "local",
        " component alone; distance is its d, normalised");
  }
  std::string out = absl::StrFormat(
      "ranking: hybrid, local weight w %g, %s normalisation", r.weight_local(),
      r.normalisation() == v1::NORMALISATION_PER_QUERY ? "per-query"
                                                       : "global");
  if (r.context_k() > 0) {
    absl::StrAppendFormat(
        &out,
        "; contextual over k = %u neighbours: distance is d / sqrt(r_query "
        "r_item), r the mean d to the k nearest stored items (a stored "
        "model's own r leaves it out, so --id and its file give different "
        "distances); --context_k 0 for spec's plain d",
        r.context_k());
  } else {
    absl::StrAppend(&out, "; distance is spec's d");
  }
  return out;
}

std::string IdentityMismatchHint(index::ErrorReason reason) {
  if (reason != index::ErrorReason::kIdentityMismatch) return "";
  return "hint: this index was filled with other descriptor parameters. "
         "Leave out --profile and the descriptor flags to use the index's "
         "own profile (radish stats shows it), or ingest into a fresh --data "
         "directory";
}

}  // namespace radish::cli
