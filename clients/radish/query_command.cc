// radish query MESH | --id ID [-k 10]: the stored models nearest to a mesh
// (described through radish-extractor, in --poses poses when asked) or to a
// stored model, printed as each result arrives from radish-index's Search
// stream (spec §3).
//
// Exit status: 0 done; 1 a service failed or refused the query; 2 bad usage.
#include <cstdint>
#include <string>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/json_line.h"
#include "clients/radish/profile.h"
#include "services/common/status_to_grpc.h"

namespace radish::cli {
namespace {

constexpr char kQueryUsage[] =
    "usage: radish query MESH | --id ID [-k 10] [--exact] "
    "[--normalisation global|per-query]\n"
    "                    [--component hybrid|global|local] "
    "[--poses 24|48]\n"
    "                    [--profile radish|paper] [--weight_local W] "
    "[--context_k K] [--json]";

// Everything but the ranking, which needs the index's profile.
absl::Status FillOptions(const QueryOptions& options,
                         v1::SearchRequest* request) {
  const int k = options.k;
  if (k < 1) return absl::InvalidArgumentError("-k must be at least 1");
  request->set_k(k);
  request->set_exact(options.exact);
  const std::string& norm = options.normalisation;
  if (norm == "global") {
    request->set_normalisation(v1::NORMALISATION_GLOBAL);
  } else if (norm == "per-query" || norm == "per_query") {
    request->set_normalisation(v1::NORMALISATION_PER_QUERY);
  } else {
    return absl::InvalidArgumentError(
        "--normalisation must be global or per-query");
  }
  const std::string& component = options.component;
  if (component == "hybrid") {
    request->set_component(v1::COMPONENT_HYBRID);
  } else if (component == "global") {
    request->set_component(v1::COMPONENT_GLOBAL);
  } else if (component == "local") {
    request->set_component(v1::COMPONENT_LOCAL);
  } else {
    return absl::InvalidArgumentError(
        "--component must be hybrid, global or local");
  }
  return CheckProfileFlags(options.common.profile);
}

// The --poses value as DescribeRequest.poses.
absl::StatusOr<uint32_t> PoseCount(int poses, bool by_id) {
  if (poses != 0 && poses != 1 && poses != 24 && poses != 48) {
    return absl::InvalidArgumentError(
        absl::StrCat("--poses must be 24 or 48 (or 0, 1: none), not ", poses));
  }
  if (by_id && poses > 1) {
    return absl::InvalidArgumentError(
        "--poses needs a mesh file: a stored model (--id) has no poses to "
        "send");
  }
  return static_cast<uint32_t>(poses);
}

}  // namespace

int RunQuery(const QueryOptions& options, const Args& args,
             const CommandIo& io) {
  const CommonOptions& common = options.common;
  const std::string& id = options.id;
  if (args.size() > 1 || (args.empty() == id.empty())) {
    return Fail(io, "query",
                absl::StrCat("name one mesh file or --id ID\n", kQueryUsage),
                2);
  }
  v1::SearchRequest request;
  if (absl::Status s = FillOptions(options, &request); !s.ok()) {
    return Fail(io, "query", absl::StrCat(s.message(), "\n", kQueryUsage), 2);
  }
  absl::StatusOr<uint32_t> poses = PoseCount(options.poses, !id.empty());
  if (!poses.ok()) {
    return Fail(io, "query",
                absl::StrCat(poses.status().message(), "\n", kQueryUsage), 2);
  }
  IndexClient index = MakeIndexClient(common.services);
  absl::StatusOr<v1::StatsResponse> stats = index.Stats();
  if (!stats.ok())
    return Fail(io, "query", std::string(stats.status().message()), 1);
  absl::StatusOr<ChosenProfile> chosen = ChooseProfile(common.profile, &*stats);
  if (!chosen.ok())
    return Fail(io, "query", std::string(chosen.status().message()), 2);
  if (absl::Status s = SetRanking(common.profile, *chosen, &request); !s.ok())
    return Fail(io, "query", absl::StrCat(s.message(), "\n", kQueryUsage), 2);
  if (!id.empty()) {
    request.set_id(id);
  } else {
    absl::StatusOr<v1::DescriptorParams> params =
        ParamsFrom(common.profile, *chosen);
    if (!params.ok())
      return Fail(io, "query", std::string(params.status().message()), 2);
    if (absl::Status s = CheckIndexTakes(*chosen, *params, *stats); !s.ok())
      return Fail(io, "query", std::string(s.message()), 1);
    if (*poses > 1 && params->pose_group() > 1) {
      return Fail(io, "query",
                  "--poses is not needed: the profile's records are compared "
                  "over the 48 cube poses by the index itself (pose group); "
                  "--poses is for spec's 13-view records (--profile paper)",
                  2);
    }
    if (*poses > 1 && params->frames_size() > 1) {
      return Fail(io, "query",
                  "--poses needs single-frame descriptors, and these "
                  "parameters describe in several frames; for --poses, ingest "
                  "and query with --profile paper",
                  2);
    }
    absl::StatusOr<v1::DescribeResponse> d =
        MakeExtractorClient(common, *chosen)
            .DescribeFilePoses(args[0], *params, *poses);
    if (!d.ok()) {
      return Fail(io, "query",
                  absl::StrCat(args[0], ": ", d.status().message()), 1);
    }
    // The index takes the record as pose 0 and `poses` as the others.
    *request.mutable_record() = d->record();
    for (int i = 1; i < d->poses_size(); ++i)
      *request.add_poses() = d->poses(i);
  }

  const bool json = common.json;
  // The header comes with the first result, so a refused search prints
  // only its error.
  bool header = json;
  absl::Status s = index.Search(request, [&](const v1::SearchResult& r) {
    if (!header) {
      io.out << absl::StrFormat("%5s  %-24s %12s %12s %12s\n", "rank", "id",
                                "distance", "d_global", "d_local");
      header = true;
    }
    if (json) {
      const Json line = {{"rank", r.rank()},
                         {"id", r.id()},
                         {"distance", r.distance()},
                         {"d_global", r.d_global()},
                         {"d_local", r.d_local()}};
      io.out << JsonLine(line) << "\n";
    } else {
      io.out << absl::StrFormat("%5u  %-24s %12.6f %12.6f %12.6f\n", r.rank(),
                                r.id(), r.distance(), r.d_global(),
                                r.d_local());
    }
    io.out.flush();
  }, [&](const v1::Ranking& ranking) {
    // Before the table: distances read differently under contextual ranking.
    if (!json) io.out << DescribeRanking(ranking) << "\n";
  });
  if (!s.ok()) {
    const std::string hint = IdentityMismatchHint(ErrorReasonOf(s));
    return Fail(io, "query",
                absl::StrCat(s.message(), hint.empty() ? "" : "\n", hint), 1);
  }
  return 0;
}

}  // namespace radish::cli
