// radish ingest PATH...: describes every mesh file under PATH... through
// radish-extractor and stores the descriptors in radish-index (SPEC §3).
//
// Pipeline, so that both services (and both cores) stay busy:
//   feeder thread    reads files, keeps up to kWindow meshes in flight on one
//                    DescribeStream
//   describe thread  reads DescribeStream responses and writes each
//                    descriptor into one Insert stream
//   main thread      reads the Insert acknowledgements and reports progress.
// Model id = the file's stem, or with --id_from relpath its path below the
// folder given; --id_prefix goes before it. Files of other extensions in a
// folder are counted by extension in the summary. Ids already stored are
// skipped (one Get per id)
// unless --force, which also makes the inserts upserts. A bad file is
// reported and the rest goes on. SIGINT stops sending; what was sent is
// still described, inserted and acknowledged, then the summary is printed.
//
// Exit status: 0 every file ingested or skipped; 1 a file failed or a
// service could not be reached; 2 bad usage; 130 interrupted (no failure).
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <filesystem>
#include <map>
#include <mutex>
#include <ostream>
#include <string>
#include <thread>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/strings/ascii.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/json_line.h"
#include "clients/radish/profile.h"

namespace radish::cli {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

constexpr int kWindow = 8;  // meshes in flight on the DescribeStream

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
  return ext == ".off" || ext == ".obj" || ext == ".ply" || ext == ".stl";
}

struct Item {
  std::string path;
  std::string id;
};

enum class Stage { kQueued, kDescribing, kInserting, kDone };

// Outcomes and their printing; every method may be called from any thread.
class Report {
 public:
  Report(std::ostream& out, bool json, bool tty)
      : out_(out), json_(json), tty_(tty) {}

  void Start(const std::vector<Item>* items, int to_process) {
    std::lock_guard<std::mutex> l(mu_);
    items_ = items;
    stage_.assign(items->size(), Stage::kQueued);
    to_process_ = to_process;
    start_ = Clock::now();
    DrawLocked();
  }
  void SetStage(size_t i, Stage s) {
    std::lock_guard<std::mutex> l(mu_);
    stage_[i] = s;
  }
  Stage GetStage(size_t i) {
    std::lock_guard<std::mutex> l(mu_);
    return stage_[i];
  }
  void Ingested(size_t i) {
    std::lock_guard<std::mutex> l(mu_);
    stage_[i] = Stage::kDone;
    ++ingested_;
    Line("ingested", i, "");
    DrawLocked();
  }
  // Before Start(): no progress is drawn yet.
  void Skipped(const Item& item, const std::string& why) {
    std::lock_guard<std::mutex> l(mu_);
    ++skipped_;
    LineFor("skipped", item, why);
  }
  void SkippedLate(size_t i, const std::string& why) {
    std::lock_guard<std::mutex> l(mu_);
    stage_[i] = Stage::kDone;
    ++skipped_;
    Line("skipped", i, why);
    DrawLocked();
  }
  void Failed(const Item& item, const std::string& reason) {
    std::lock_guard<std::mutex> l(mu_);
    failures_.push_back({item, reason});
    LineFor("failed", item, reason);
  }
  void FailedAt(size_t i, const std::string& reason) {
    std::lock_guard<std::mutex> l(mu_);
    stage_[i] = Stage::kDone;
    failures_.push_back({(*items_)[i], reason});
    Line("failed", i, reason);
    DrawLocked();
  }

  int failed() {
    std::lock_guard<std::mutex> l(mu_);
    return static_cast<int>(failures_.size());
  }
  // Files a folder walk passed over, by lower-case extension ("" for none).
  void NotMeshes(std::map<std::string, int> by_extension) {
    std::lock_guard<std::mutex> l(mu_);
    not_meshes_ = std::move(by_extension);
  }

  void Summary(int unsent, bool interrupted) {
    std::lock_guard<std::mutex> l(mu_);
    const double seconds =
        std::chrono::duration<double>(Clock::now() - start_).count();
    if (tty_) out_ << "\r\033[K";
    if (json_) {
      Json failures = Json::array();
      for (const Failure& f : failures_) {
        failures.push_back(Json{
            {"path", f.item.path}, {"id", f.item.id}, {"reason", f.reason}});
      }
      const Json summary = {{"ingested", ingested_},
                            {"skipped", skipped_},
                            {"failed", failures_.size()},
                            {"not_sent", unsent},
                            {"interrupted", interrupted},
                            {"seconds", std::round(seconds * 1000) / 1000},
                            {"not_meshes", Json(not_meshes_)},
                            {"failures", std::move(failures)}};
      out_ << JsonLine(summary) << "\n";
    } else {
      out_ << absl::StrFormat(
          "%singested %d, skipped %d (already stored), failed %zu in %.1f s "
          "(%.1f meshes/s)\n",
          interrupted ? "interrupted: " : "", ingested_, skipped_,
          failures_.size(), seconds,
          seconds > 0 ? (ingested_ + failures_.size()) / seconds : 0.0);
      if (unsent > 0) {
        out_ << unsent
             << " files not sent; run the same command again to go on\n";
      }
      if (!not_meshes_.empty()) {
        std::string list;
        int total = 0;
        for (const auto& [ext, n] : not_meshes_) {
          absl::StrAppend(&list, list.empty() ? "" : ", ", n, " ",
                          ext.empty() ? "without extension" : ext);
          total += n;
        }
        out_ << total
             << " files in the folders are not meshes radish reads (.off, "
                ".obj, .ply, .stl) and were left alone: "
             << list << "\n";
      }
      if (!failures_.empty()) out_ << "failures:\n";
      for (const Failure& f : failures_) {
        out_ << "  " << f.item.path << ": " << f.reason << "\n";
      }
    }
    out_.flush();
  }

 private:
  struct Failure {
    Item item;
    std::string reason;
  };

  void Line(const char* what, size_t i, const std::string& detail) {
    LineFor(what, (*items_)[i], detail);
  }
  void LineFor(const char* what, const Item& item, const std::string& detail) {
    if (json_) {
      Json event = {{"event", what}, {"id", item.id}, {"path", item.path}};
      if (!detail.empty()) event["reason"] = detail;
      out_ << JsonLine(event) << "\n";
    } else if (tty_) {
      // Only failures get a line of their own above the progress bar.
      if (std::string(what) == "failed") {
        out_ << "\r\033[Kfailed " << item.path << ": " << detail << "\n";
      }
    } else {
      out_ << what << " " << item.id << " (" << item.path << ")"
           << (detail.empty() ? "" : ": ") << detail << "\n";
    }
  }
  void DrawLocked() {
    if (!tty_ || json_ || items_ == nullptr) return;
    int done = 0;
    for (const Stage s : stage_) done += s == Stage::kDone;
    // Items skipped before Start() are not in the work; late ones are.
    const double seconds =
        std::chrono::duration<double>(Clock::now() - start_).count();
    const double rate = seconds > 0 ? done / seconds : 0;
    const int width = 30;
    const int filled =
        to_process_ > 0 ? std::min(width, done * width / to_process_) : width;
    std::string bar(filled, '#');
    bar.resize(width, '.');
    std::string eta = "-";
    if (rate > 0 && done < to_process_) {
      eta = absl::StrFormat("%.0fs", (to_process_ - done) / rate);
    }
    out_ << absl::StrFormat("\r\033[K[%s] %d/%d  %.1f/s  ETA %s  %zu failed",
                            bar, done, to_process_, rate, eta,
                            failures_.size());
    out_.flush();
  }

  std::ostream& out_;
  const bool json_;
  const bool tty_;
  std::mutex mu_;
  const std::vector<Item>* items_ = nullptr;
  std::vector<Stage> stage_;
  int to_process_ = 0;
  int ingested_ = 0;
  int skipped_ = 0;
  std::map<std::string, int> not_meshes_;
  std::vector<Failure> failures_;
  Clock::time_point start_ = Clock::now();
};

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
std::vector<Item> CollectFiles(const Args& paths, const IdRule& rule,
                               Report* report) {
  std::vector<Item> items;
  absl::flat_hash_map<std::string, std::string> path_of_id;
  std::map<std::string, int> not_meshes;
  auto add = [&](const fs::path& p, const fs::path& root) {
    Item item{p.string(), IdOf(rule, p, root)};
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
  absl::StatusOr<v1::DescriptorParams> params = ParamsFrom(common.profile);
  if (!params.ok())
    return Fail(io, "ingest", std::string(params.status().message()), 2);
  const bool force = options.force;
  const bool json = common.json;
  absl::StatusOr<IdRule> ids = IdRuleFrom(options);
  if (!ids.ok())
    return Fail(io, "ingest", std::string(ids.status().message()), 2);
  Report report(io.out, json, !json && io.out_is_terminal);

  const std::vector<Item> items = CollectFiles(paths, *ids, &report);
  IndexClient index = MakeIndexClient(common.services);
  absl::StatusOr<v1::StatsResponse> stats = index.Stats();
  if (!stats.ok())
    return Fail(io, "ingest", std::string(stats.status().message()), 1);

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
    return Fail(io, "ingest", "no mesh files (.off .obj .ply .stl) found", 1);
  }

  report.Start(&items, static_cast<int>(todo.size()));
  if (todo.empty()) {
    report.Summary(0, false);
    return report.failed() > 0 ? 1 : 0;
  }
  absl::flat_hash_map<std::string, size_t> index_of_id;
  for (size_t i : todo) index_of_id[items[i].id] = i;

  g_interrupted.store(false);
  if (options.catch_sigint) InstallSigint();
  // A stream's deadline: --deadline_s per mesh it carries.
  const auto stream_deadline =
      CallDeadline(common.services) * std::max<size_t>(1, todo.size());
  ExtractorClient extractor = MakeExtractorClient(common);
  std::unique_ptr<ExtractorClient::DescribeStream> describe =
      extractor.OpenDescribeStream(stream_deadline);
  std::unique_ptr<IndexClient::InsertStream> insert =
      index.OpenInsert(stream_deadline);

  std::mutex mu;
  std::condition_variable cv;
  int in_flight = 0;           // guarded by mu
  bool stop_feeding = false;   // guarded by mu: a stream ended early
  std::vector<size_t> unsent;  // guarded by mu: never sent (interrupted)

  std::thread feeder([&] {
    for (size_t n = 0; n < todo.size(); ++n) {
      const size_t i = todo[n];
      {
        std::unique_lock<std::mutex> l(mu);
        while (in_flight >= kWindow && !stop_feeding && !g_interrupted.load()) {
          cv.wait_for(l, std::chrono::milliseconds(100));
        }
        if (g_interrupted.load() || stop_feeding) {
          unsent.insert(unsent.end(), todo.begin() + n, todo.end());
          break;
        }
      }
      absl::StatusOr<std::string> bytes = extractor.ReadMesh(items[i].path);
      if (!bytes.ok()) {
        report.FailedAt(i, std::string(bytes.status().message()));
        continue;
      }
      v1::DescribeStreamRequest request;
      request.set_tag(std::to_string(i));
      request.mutable_mesh()->set_data(*std::move(bytes));
      request.mutable_mesh()->set_filename(
          fs::path(items[i].path).filename().string());
      *request.mutable_params() = *params;
      request.set_descriptor_kind(extractor.descriptor_kind());
      report.SetStage(i, Stage::kDescribing);
      {
        std::lock_guard<std::mutex> l(mu);
        ++in_flight;
      }
      if (!describe->Write(request)) break;  // the stream failed; see Finish
    }
    describe->WritesDone();
  });

  absl::Status describe_status;
  bool insert_ok = true;
  std::thread describer([&] {
    v1::DescribeStreamResponse response;
    while (describe->Read(&response)) {
      {
        std::lock_guard<std::mutex> l(mu);
        --in_flight;
      }
      cv.notify_all();
      size_t i = 0;
      if (!absl::SimpleAtoi(response.tag(), &i) || i >= items.size()) continue;
      if (response.has_error()) {
        report.FailedAt(i, response.error().message());
        continue;
      }
      v1::InsertRequest request;
      request.set_id(items[i].id);
      *request.mutable_record() = std::move(*response.mutable_record());
      (*request.mutable_metadata())["path"] = items[i].path;
      request.set_upsert(force);
      report.SetStage(i, Stage::kInserting);
      if (insert_ok && !insert->Write(request)) {
        insert_ok = false;  // the index stream failed: stop feeding
        {
          std::lock_guard<std::mutex> l(mu);
          stop_feeding = true;
        }
        cv.notify_all();
      }
    }
    describe_status = describe->Finish();
    {
      std::lock_guard<std::mutex> l(mu);
      stop_feeding = true;
    }
    cv.notify_all();
    insert->WritesDone();
  });

  v1::InsertResponse ack;
  std::string hint;  // printed once, however many items it explains
  while (insert->Read(&ack)) {
    auto it = index_of_id.find(ack.id());
    if (it == index_of_id.end()) continue;
    if (!ack.has_error()) {
      report.Ingested(it->second);
    } else if (ack.error().code() ==
               static_cast<int>(absl::StatusCode::kAlreadyExists)) {
      report.SkippedLate(it->second, "already stored");
    } else {
      report.FailedAt(it->second, ack.error().message());
      if (hint.empty()) hint = IdentityMismatchHint(ack.error().message());
    }
  }
  // Finish only once nothing else uses the stream.
  feeder.join();
  describer.join();
  const absl::Status insert_status = insert->Finish();
  if (options.catch_sigint) signal(SIGINT, SIG_DFL);

  // Whatever has no outcome yet failed with its stream.
  const bool interrupted = g_interrupted.load();
  std::sort(unsent.begin(), unsent.end());
  int not_sent = 0;
  for (size_t i : todo) {
    const bool was_unsent = std::binary_search(unsent.begin(), unsent.end(), i);
    const Stage stage = report.GetStage(i);
    if (stage == Stage::kDone) continue;
    if (was_unsent && interrupted) {
      ++not_sent;
    } else if (was_unsent) {
      const absl::Status& why =
          !describe_status.ok() ? describe_status : insert_status;
      report.FailedAt(i, why.ok() ? "not sent: a stream ended early"
                                  : absl::StrCat("not sent: ", why.message()));
    } else if (stage == Stage::kInserting) {
      report.FailedAt(i, insert_status.ok()
                             ? "radish-index sent no acknowledgement"
                             : std::string(insert_status.message()));
    } else {
      report.FailedAt(i, describe_status.ok()
                             ? "radish-extractor sent no descriptor"
                             : std::string(describe_status.message()));
    }
  }
  report.Summary(not_sent, interrupted);
  if (!hint.empty()) io.err << "radish ingest: " << hint.substr(1) << "\n";
  if (report.failed() > 0) return 1;
  return interrupted ? 130 : 0;
}

}  // namespace radish::cli
