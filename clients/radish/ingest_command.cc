// radish ingest PATH...: describes every mesh file under PATH... through
// radish-extractor and stores the descriptors in radish-index (spec §3).
//
// Walks the paths, skips what the index holds, then streams the rest
// through both services at once (IngestPipeline, ingest_pipeline.h) and
// prints what became of each file (IngestReport, ingest_report.h).
// Model id = the file's stem, or with --id_from relpath its path below the
// folder given; --id_prefix goes before it. Files of other extensions in a
// folder are counted by extension in the summary. Ids already stored are
// skipped (one Get per id) unless --force, which also makes the inserts
// upserts. A bad file is reported and the rest goes on. SIGINT stops sending;
// what was sent is still described, inserted and acknowledged, then the summary
// is printed.
//
// Exit status: 0 every file ingested or skipped; 1 a file failed or a
// service could not be reached; 2 bad usage; 130 interrupted (no failure).
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <filesystem>
#include <map>
#include <string>
#include <utility>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/ingest_pipeline.h"
#include "clients/radish/ingest_report.h"
#include "clients/radish/ingest_tags.h"

namespace radish::cli {
namespace {

namespace fs = std::filesystem;

std::atomic<bool> g_interrupted{false};

extern "C" void OnSigint(int) { g_interrupted.store(true); }

void InstallSigint() {
  struct sigaction sa = {};
  sa.sa_handler = &OnSigint;
  sa.sa_flags = SA_RESETHAND;  // a second Ctrl-C kills at once
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
}

bool HasMeshExtension(const fs::path& p) {
  const std::string ext = absl::AsciiStrToLower(p.extension().string());
  // A .gltf whose buffers are files of their own is refused by the
  // extractor, which gets one file's bytes, with a message naming the fix.
  for (const char* mesh : {".off", ".obj", ".ply", ".stl", ".glb", ".gltf",
                           ".dae", ".3mf", ".fbx", ".3ds", ".x", ".dxf"}) {
    if (ext == mesh) return true;
  }
  return false;
}

// How ids are made from paths (--id_from, --id_prefix).
struct IdRule {
  bool relpath = false;
  std::string prefix;
};

absl::StatusOr<IdRule> IdRuleFrom(const IngestOptions& options) {
  IdRule rule;
  const std::string& from = options.id_from;
  if (from == "relpath") {
    rule.relpath = true;
  } else if (from != "stem") {
    return absl::InvalidArgumentError(
        absl::StrCat("--id_from must be stem or relpath, not '", from, "'"));
  }
  rule.prefix = options.id_prefix;
  return rule;
}

// The id of mesh `p`, found under folder `root` (empty for a file named on
// the command line, whose id is its stem either way).
std::string IdOf(const IdRule& rule, const fs::path& p, const fs::path& root) {
  std::string id = p.stem().string();
  if (rule.relpath && !root.empty()) {
    fs::path rel = p.lexically_relative(root);
    id = rel.replace_extension().generic_string();
  }
  return rule.prefix + id;
}

// Expands PATH... into mesh files: folders recursively (by extension), files
// as named. Unknown paths and repeated ids go to `report` as failures, files
// of other extensions in folders to its count of them.
std::vector<IngestItem> CollectFiles(const Args& paths, const IdRule& rule,
                                     IngestReport* report) {
  std::vector<IngestItem> items;
  absl::flat_hash_map<std::string, std::string> path_of_id;
  std::map<std::string, int> not_meshes;
  auto add = [&](const fs::path& p, const fs::path& root) {
    IngestItem item{p.string(), IdOf(rule, p, root)};
    auto [it, inserted] = path_of_id.try_emplace(item.id, item.path);
    if (!inserted) {
      if (it->second != item.path) {
        report->Failed(item, absl::StrCat("model id '", item.id,
                                          "' is also the id of ", it->second,
                                          "; rename one or use --id_from "
                                          "relpath"));
      }
      return;
    }
    items.push_back(std::move(item));
  };
  for (const std::string& arg : paths) {
    std::error_code ec;
    if (fs::is_directory(arg, ec)) {
      std::vector<fs::path> found;
      for (auto it = fs::recursive_directory_iterator(
               arg, fs::directory_options::skip_permission_denied, ec);
           !ec && it != fs::recursive_directory_iterator(); it.increment(ec)) {
        if (!it->is_regular_file(ec)) continue;
        if (HasMeshExtension(it->path())) {
          found.push_back(it->path());
        } else {
          ++not_meshes[absl::AsciiStrToLower(it->path().extension().string())];
        }
      }
      if (ec) {
        report->Failed({arg, fs::path(arg).stem().string()},
                       absl::StrCat("cannot walk the folder: ", ec.message()));
      }
      std::sort(found.begin(), found.end());
      for (const fs::path& p : found) add(p, fs::path(arg));
    } else if (fs::exists(arg, ec)) {
      add(fs::path(arg), fs::path());
    } else {
      report->Failed({arg, fs::path(arg).stem().string()},
                     "no such file or folder");
    }
  }
  report->NotMeshes(std::move(not_meshes));
  return items;
}

}  // namespace

int RunIngest(const IngestOptions& options, const Args& paths,
              const CommandIo& io) {
  const CommonOptions& common = options.common;
  if (paths.empty()) {
    return Fail(io, "ingest",
                "name at least one mesh file or folder, e.g. radish ingest "
                "meshes/",
                2);
  }
  if (absl::Status s = CheckProfileFlags(common.profile); !s.ok())
    return Fail(io, "ingest", std::string(s.message()), 2);
  const bool force = options.force;
  const bool json = common.json;
  absl::StatusOr<IdRule> ids = IdRuleFrom(options);
  if (!ids.ok())
    return Fail(io, "ingest", std::string(ids.status().message()), 2);
  absl::StatusOr<Tags> common_tags = ParseTagFlags(options.tags);
  if (!common_tags.ok()) {
    return Fail(io, "ingest", std::string(common_tags.status().message()), 2);
  }
  std::map<std::string, Tags> tags_by_id;
  if (!options.tags_file.empty()) {
    absl::StatusOr<std::map<std::string, Tags>> read =
        ReadTagsFile(options.tags_file);
    if (!read.ok()) {
      return Fail(io, "ingest", std::string(read.status().message()), 2);
    }
    tags_by_id = *std::move(read);
  }
  IngestReport report(io.out, json, io.out_is_terminal);

  std::vector<IngestItem> items = CollectFiles(paths, *ids, &report);
  AttachPayloads(*common_tags, tags_by_id, &items);
  IndexClient index = MakeIndexClient(common.services);
  absl::StatusOr<v1::StatsResponse> stats = index.Stats();
  if (!stats.ok())
    return Fail(io, "ingest", std::string(stats.status().message()), 1);
  // The index's profile unless --profile says otherwise; a new index takes
  // the default's with its first records.
  absl::StatusOr<ChosenProfile> chosen = ChooseProfile(common.profile, &*stats);
  if (!chosen.ok())
    return Fail(io, "ingest", std::string(chosen.status().message()), 2);
  absl::StatusOr<v1::DescriptorParams> params =
      ParamsFrom(common.profile, *chosen);
  if (!params.ok())
    return Fail(io, "ingest", std::string(params.status().message()), 2);
  if (absl::Status s = CheckIndexTakes(*chosen, *params, *stats); !s.ok())
    return Fail(io, "ingest", std::string(s.message()), 1);

  // Resumable: ids already stored are skipped.
  std::vector<size_t> todo;
  for (size_t i = 0; i < items.size(); ++i) {
    if (!force && stats->count() > 0) {
      absl::StatusOr<v1::GetResponse> got = index.Get(items[i].id);
      if (got.ok()) {
        report.Skipped(items[i], "already stored");
        continue;
      }
      if (got.status().code() != absl::StatusCode::kNotFound) {
        return Fail(io, "ingest", std::string(got.status().message()), 1);
      }
    }
    todo.push_back(i);
  }
  if (items.empty() && report.failed() == 0) {
    return Fail(io, "ingest",
                "no mesh files (.off .obj .ply .stl .glb .gltf) found", 1);
  }

  report.Start(&items, static_cast<int>(todo.size()));
  if (todo.empty()) {
    report.Summary(0, false);
    return report.failed() > 0 ? 1 : 0;
  }
  g_interrupted.store(false);
  if (options.catch_sigint) InstallSigint();
  ExtractorClient extractor = MakeExtractorClient(common, *chosen);
  IngestPipelineOptions pipeline_options;
  pipeline_options.params = *std::move(params);
  pipeline_options.upsert = force;
  // A stream's deadline: --deadline_s per mesh it carries.
  pipeline_options.stream_deadline =
      CallDeadline(common.services) * std::max<size_t>(1, todo.size());
  pipeline_options.interrupted = &g_interrupted;
  IngestPipeline pipeline(&extractor, &index, &items, std::move(todo), &report,
                          std::move(pipeline_options));
  const IngestPipeline::Outcome outcome = pipeline.Run();
  if (options.catch_sigint) signal(SIGINT, SIG_DFL);

  report.Summary(outcome.not_sent, outcome.interrupted);
  if (!outcome.hint.empty())
    io.err << "radish ingest: " << outcome.hint << "\n";
  if (report.failed() > 0) return 1;
  return outcome.interrupted ? 130 : 0;
}

}  // namespace radish::cli
