// radish query MESH... | --id ID | --ids FILE [-k 10]: the stored models
// nearest to a mesh (described through radish-extractor, in --poses poses
// when asked) or to a stored model (spec §3). One query is printed as each
// result arrives from radish-index's Search stream; several go over one
// SearchStream call, each mesh described while the earlier ones are
// searched, and print one result list each, in order. --html FILE also
// writes a page of thumbnails: each query's and its hits' (from their stored
// paths), drawn by radish-extractor once the results are in.
//
// Exit status: 0 done; 1 a service failed or refused the query; 2 bad usage.
#include <cstdint>
#include <fstream>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/strip.h"
#include "absl/synchronization/mutex.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/json_line.h"
#include "clients/radish/profile.h"
#include "clients/radish/query_page_recorder.h"
#include "services/common/status_to_grpc.h"

namespace radish::cli {
namespace {

constexpr char kQueryUsage[] =
    "usage: radish query MESH... | --id ID | --ids FILE [-k 10] [--exact] "
    "[--normalisation global|per-query]\n"
    "                    [--component hybrid|global|local] "
    "[--poses 24|48]\n"
    "                    [--profile radish|paper] [--weight_local W] "
    "[--context_k K] [--json]\n"
    "                    [--payload] [--html PAGE.html]";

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
  // --filter key=value,...: the values of one key together.
  std::map<std::string, v1::Filter*> by_key;
  for (const std::string& f : options.filters) {
    const size_t eq = f.find('=');
    if (eq == std::string::npos || eq == 0) {
      return absl::InvalidArgumentError(
          absl::StrCat("--filter '", f, "' is not key=value"));
    }
    const std::string key = f.substr(0, eq);
    v1::Filter*& filter = by_key[key];
    if (filter == nullptr) {
      filter = request->add_filters();
      filter->set_key(key);
    }
    filter->add_values(f.substr(eq + 1));
  }
  // The page draws each hit from its stored path.
  request->set_with_payload(options.payload || !options.html.empty());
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

// One query: a mesh file to describe, or a stored id; `tag` names it in the
// output.
struct QuerySource {
  std::string tag;
  std::string mesh;
  std::string id;
};

// The mesh arguments, then --id, then the ids of --ids FILE.
absl::StatusOr<std::vector<QuerySource>> QuerySources(
    const QueryOptions& options, const Args& args) {
  std::vector<QuerySource> sources;
  for (const std::string& mesh : args) sources.push_back({mesh, mesh, ""});
  if (!options.id.empty()) sources.push_back({options.id, "", options.id});
  if (!options.ids_file.empty()) {
    std::ifstream in(options.ids_file);
    if (!in) {
      return absl::InvalidArgumentError(
          absl::StrCat("--ids: cannot read ", options.ids_file));
    }
    std::string line;
    while (std::getline(in, line)) {
      absl::string_view id = absl::StripAsciiWhitespace(line);
      if (id.empty() || id.front() == '#') continue;
      sources.push_back({std::string(id), "", std::string(id)});
    }
  }
  if (sources.empty()) {
    return absl::InvalidArgumentError(
        "name a mesh file, --id ID or --ids FILE (none holds an id)");
  }
  return sources;
}

// Prints results as `radish query` does, with a header before the first
// in text and each line tagged with its query's name when there are several;
// with a recorder, records them for the page too.
class ResultPrinter {
 public:
  ResultPrinter(const CommandIo& io, bool json, bool payload,
                QueryPageRecorder* page)
      : io_(io), json_(json), payload_(payload), page_(page) {}

  void Ranking(const v1::Ranking& ranking) {
    if (!json_) io_.out << DescribeRanking(ranking) << "\n";
    if (page_ != nullptr) page_->Ranking(DescribeRanking(ranking));
  }
  // The next query's results follow; `announce` prints its name (several
  // queries).
  void Query(const QuerySource& source, bool announce = true) {
    tag_ = announce ? source.tag : "";
    header_ = false;
    if (announce && !json_) io_.out << "query " << source.tag << "\n";
    if (page_ != nullptr) page_->Query(source.tag, source.mesh, source.id);
  }
  void Result(const v1::SearchResult& r) {
    if (page_ != nullptr) page_->Result(r);
    // Sorted: a protobuf map has no order of its own. The payload may have
    // come for the page alone.
    std::map<std::string, std::string> metadata;
    if (payload_) metadata.insert(r.metadata().begin(), r.metadata().end());
    if (json_) {
      Json line = {{"rank", r.rank()},
                   {"id", r.id()},
                   {"distance", r.distance()},
                   {"d_global", r.d_global()},
                   {"d_local", r.d_local()}};
      if (!tag_.empty()) line["query"] = tag_;
      if (!metadata.empty()) {
        Json m = Json::object();
        for (const auto& [k, v] : metadata) m[k] = v;
        line["metadata"] = m;
      }
      io_.out << JsonLine(line) << "\n";
    } else {
      if (!header_) {
        io_.out << absl::StrFormat("%5s  %-24s %12s %12s %12s\n", "rank", "id",
                                   "distance", "d_global", "d_local");
        header_ = true;
      }
      std::string line =
          absl::StrFormat("%5u  %-24s %12.6f %12.6f %12.6f", r.rank(), r.id(),
                          r.distance(), r.d_global(), r.d_local());
      for (const auto& [k, v] : metadata)
        absl::StrAppend(&line, "  ", k, "=", v);
      io_.out << line << "\n";
    }
    io_.out.flush();
  }
  // A query the services refused; the others go on.
  void Refused(const std::string& message) {
    if (page_ != nullptr) page_->Refused(message);
    if (json_) {
      io_.out << JsonLine({{"query", tag_}, {"error", message}}) << "\n";
    } else {
      io_.err << "radish query: " << tag_ << ": " << message << "\n";
    }
  }

 private:
  const CommandIo& io_;
  const bool json_;
  const bool payload_;
  QueryPageRecorder* const page_;  // null: no page
  std::string tag_;
  bool header_ = false;
};

// The query as a request: `base`'s knobs, and the descriptor (with its
// poses) of a mesh, or the stored id.
absl::Status FillQuery(const QuerySource& source, const CommonOptions& common,
                       const ChosenProfile& chosen,
                       const v1::DescriptorParams& params, uint32_t poses,
                       v1::SearchRequest* request) {
  if (!source.id.empty()) {
    request->set_id(source.id);
    return absl::OkStatus();
  }
  absl::StatusOr<v1::DescribeResponse> d =
      MakeExtractorClient(common, chosen)
          .DescribeFilePoses(source.mesh, params, poses);
  if (!d.ok()) {
    return absl::Status(d.status().code(),
                        absl::StrCat(source.mesh, ": ", d.status().message()));
  }
  // The index takes the record as pose 0 and `poses` as the others.
  *request->mutable_record() = d->record();
  for (int i = 1; i < d->poses_size(); ++i) *request->add_poses() = d->poses(i);
  return absl::OkStatus();
}

// Several queries over one SearchStream: a writer thread describes each mesh
// and sends its query while this thread prints the answers in order.
int RunQueries(const std::vector<QuerySource>& sources,
               const QueryOptions& options, const v1::SearchRequest& base,
               const ChosenProfile& chosen, const v1::DescriptorParams& params,
               uint32_t poses, IndexClient& index, ResultPrinter& printer,
               const CommandIo& io) {
  const CommonOptions& common = options.common;
  std::unique_ptr<IndexClient::SearchStream> stream = index.OpenSearchStream(
      CallDeadline(common.services) * static_cast<int>(sources.size()));
  // Queries that failed before they were sent, by source index; the writer
  // sets them, this thread reads them.
  absl::Mutex mu;
  std::vector<std::string> local_errors(sources.size());
  std::vector<bool> sent(sources.size(), false);
  std::thread writer([&] {
    for (size_t i = 0; i < sources.size(); ++i) {
      v1::SearchStreamRequest request;
      request.set_tag(std::to_string(i));
      *request.mutable_query() = base;
      if (absl::Status s = FillQuery(sources[i], common, chosen, params, poses,
                                     request.mutable_query());
          !s.ok()) {
        absl::MutexLock lock(&mu);
        local_errors[i] = std::string(s.message());
        continue;
      }
      {
        absl::MutexLock lock(&mu);
        sent[i] = true;
      }
      if (!stream->Write(request)) break;
    }
    stream->WritesDone();
  });
  int failed = 0;
  bool ranked = false;
  size_t next = 0;  // sources printed
  // Prints sources that failed locally, up to (not including) `upto`.
  auto flush_local = [&](size_t upto) {
    absl::MutexLock lock(&mu);
    for (; next < upto; ++next) {
      printer.Query(sources[next]);
      printer.Refused(local_errors[next]);
      ++failed;
    }
  };
  v1::SearchStreamResponse response;
  while (stream->Read(&response)) {
    const size_t i = std::stoul(response.tag());
    flush_local(i);
    printer.Query(sources[i]);
    next = i + 1;
    if (response.has_error()) {
      printer.Refused(response.error().message());
      ++failed;
      continue;
    }
    if (!ranked) {
      printer.Ranking(response.ranking());
      ranked = true;
    }
    for (const v1::SearchResult& r : response.results()) printer.Result(r);
  }
  writer.join();
  absl::Status s = stream->Finish();
  // Local failures after the last answer (the writer has finished).
  absl::MutexLock lock(&mu);
  for (size_t i = next; i < sources.size(); ++i) {
    if (!sent[i]) {
      printer.Query(sources[i]);
      printer.Refused(local_errors[i]);
      ++failed;
    }
  }
  if (!s.ok()) return Fail(io, "query", std::string(s.message()), 1);
  return failed > 0 ? 1 : 0;
}

// --html: the recorded queries with their thumbnails, written to the page;
// `code` is the queries' exit status, kept unless the page fails.
int WritePage(QueryPageRecorder& page, const QueryOptions& options,
              const ChosenProfile& chosen, IndexClient& index, int code,
              const CommandIo& io) {
  ExtractorClient extractor = MakeExtractorClient(options.common, chosen);
  page.AddThumbnails(extractor, index);
  if (absl::Status s = WriteQueryPage(page.page(), options.html); !s.ok()) {
    return Fail(io, "query", std::string(s.message()), 1);
  }
  io.err << "radish query: wrote " << options.html << " ("
         << page.page().sections.size() << " queries, " << page.thumbnails()
         << " thumbnails";
  if (page.missing() > 0) io.err << ", " << page.missing() << " missing";
  io.err << ")\n";
  return code;
}

}  // namespace

int RunQuery(const QueryOptions& options, const Args& args,
             const CommandIo& io) {
  const CommonOptions& common = options.common;
  absl::StatusOr<std::vector<QuerySource>> sources =
      QuerySources(options, args);
  if (!sources.ok()) {
    return Fail(io, "query",
                absl::StrCat(sources.status().message(), "\n", kQueryUsage), 2);
  }
  bool by_id = false, by_mesh = false;
  for (const QuerySource& q : *sources) (q.id.empty() ? by_mesh : by_id) = true;
  v1::SearchRequest request;
  if (absl::Status s = FillOptions(options, &request); !s.ok()) {
    return Fail(io, "query", absl::StrCat(s.message(), "\n", kQueryUsage), 2);
  }
  absl::StatusOr<uint32_t> poses = PoseCount(options.poses, by_id);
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
  absl::StatusOr<v1::DescriptorParams> params =
      ParamsFrom(common.profile, *chosen);
  if (!params.ok())
    return Fail(io, "query", std::string(params.status().message()), 2);
  if (by_mesh) {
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
  }
  QueryPageRecorder recorder;
  QueryPageRecorder* page = options.html.empty() ? nullptr : &recorder;
  ResultPrinter printer(io, common.json, options.payload, page);
  if (sources->size() > 1) {
    const int code = RunQueries(*sources, options, request, *chosen, *params,
                                *poses, index, printer, io);
    return page == nullptr
               ? code
               : WritePage(*page, options, *chosen, index, code, io);
  }
  if (absl::Status s = FillQuery(sources->front(), common, *chosen, *params,
                                 *poses, &request);
      !s.ok()) {
    return Fail(io, "query", std::string(s.message()), 1);
  }
  // One query: each result printed as it arrives; a refused search prints
  // only its error (and writes no page).
  printer.Query(sources->front(), /*announce=*/false);
  absl::Status s = index.Search(
      request, [&](const v1::SearchResult& r) { printer.Result(r); },
      [&](const v1::Ranking& ranking) { printer.Ranking(ranking); });
  if (!s.ok()) {
    const std::string hint = IdentityMismatchHint(ErrorReasonOf(s));
    return Fail(io, "query",
                absl::StrCat(s.message(), hint.empty() ? "" : "\n", hint), 1);
  }
  return page == nullptr ? 0 : WritePage(*page, options, *chosen, index, 0, io);
}

}  // namespace radish::cli
