#include "clients/radish/ingest_report.h"

#include <algorithm>
#include <cmath>
#include <utility>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "clients/radish/json_line.h"

namespace radish::cli {

IngestReport::IngestReport(std::ostream& out, bool json, bool terminal)
    : out_(out), json_(json), terminal_(terminal && !json) {}

void IngestReport::Skipped(const IngestItem& item, const std::string& why) {
  absl::MutexLock l(&mu_);
  ++skipped_;
  Line("skipped", item, why);
}

void IngestReport::Failed(const IngestItem& item, const std::string& reason) {
  absl::MutexLock l(&mu_);
  failures_.push_back({item, reason});
  Line("failed", item, reason);
}

void IngestReport::NotMeshes(std::map<std::string, int> by_extension) {
  absl::MutexLock l(&mu_);
  not_meshes_ = std::move(by_extension);
}

void IngestReport::Start(const std::vector<IngestItem>* items, int to_process) {
  absl::MutexLock l(&mu_);
  items_ = items;
  stage_.assign(items->size(), IngestStage::kQueued);
  to_process_ = to_process;
  start_ = Clock::now();
  Draw();
}

void IngestReport::SetStage(size_t i, IngestStage stage) {
  absl::MutexLock l(&mu_);
  stage_[i] = stage;
}

IngestStage IngestReport::GetStage(size_t i) {
  absl::MutexLock l(&mu_);
  return stage_[i];
}

void IngestReport::Ingested(size_t i) {
  absl::MutexLock l(&mu_);
  stage_[i] = IngestStage::kDone;
  ++ingested_;
  Line("ingested", (*items_)[i], "");
  Draw();
}

void IngestReport::SkippedLate(size_t i, const std::string& why) {
  absl::MutexLock l(&mu_);
  stage_[i] = IngestStage::kDone;
  ++skipped_;
  Line("skipped", (*items_)[i], why);
  Draw();
}

void IngestReport::FailedAt(size_t i, const std::string& reason) {
  absl::MutexLock l(&mu_);
  stage_[i] = IngestStage::kDone;
  failures_.push_back({(*items_)[i], reason});
  Line("failed", (*items_)[i], reason);
  Draw();
}

int IngestReport::failed() {
  absl::MutexLock l(&mu_);
  return static_cast<int>(failures_.size());
}

void IngestReport::Summary(int unsent, bool interrupted) {
  absl::MutexLock l(&mu_);
  const double seconds =
      std::chrono::duration<double>(Clock::now() - start_).count();
  if (terminal_) out_ << "\r\033[K";
  if (json_) {
    Json failures = Json::array();
    for (const Failure& f : failures_) {
      failures.push_back(
          Json{{"path", f.item.path}, {"id", f.item.id}, {"reason", f.reason}});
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
    out_.flush();
    return;
  }
  out_ << absl::StrFormat(
      "%singested %d, skipped %d (already stored), failed %zu in %.1f s "
      "(%.1f meshes/s)\n",
      interrupted ? "interrupted: " : "", ingested_, skipped_, failures_.size(),
      seconds, seconds > 0 ? (ingested_ + failures_.size()) / seconds : 0.0);
  if (unsent > 0) {
    out_ << unsent << " files not sent; run the same command again to go on\n";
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
         << " files in the folders are not meshes radish reads (.off, .obj, "
            ".ply, .stl) and were left alone: "
         << list << "\n";
  }
  if (!failures_.empty()) out_ << "failures:\n";
  for (const Failure& f : failures_) {
    out_ << "  " << f.item.path << ": " << f.reason << "\n";
  }
  out_.flush();
}

void IngestReport::Line(const char* what, const IngestItem& item,
                        const std::string& detail) {
  if (json_) {
    Json event = {{"event", what}, {"id", item.id}, {"path", item.path}};
    if (!detail.empty()) event["reason"] = detail;
    out_ << JsonLine(event) << "\n";
  } else if (terminal_) {
    // Only failures get a line of their own above the progress bar.
    if (std::string(what) == "failed") {
      out_ << "\r\033[Kfailed " << item.path << ": " << detail << "\n";
    }
  } else {
    out_ << what << " " << item.id << " (" << item.path << ")"
         << (detail.empty() ? "" : ": ") << detail << "\n";
  }
}

void IngestReport::Draw() {
  if (!terminal_ || items_ == nullptr) return;
  int done = 0;
  for (const IngestStage s : stage_) done += s == IngestStage::kDone;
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
  out_ << absl::StrFormat("\r\033[K[%s] %d/%d  %.1f/s  ETA %s  %zu failed", bar,
                          done, to_process_, rate, eta, failures_.size());
  out_.flush();
}

}  // namespace radish::cli
