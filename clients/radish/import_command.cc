// radish import DIR: loads a folder `radish export` wrote (export_format.h)
// into radish-index over one Import call (a bulk load, index.proto: batches
// written durably, the normalisers and the pre-filter computed once at the
// end), without describing anything. The records keep their identity: an
// index of another profile refuses the folder before anything is sent.
// Items the index refuses are named and the rest load; a folder that turns
// out damaged midway stops the import there, keeping what was sent.
//
// Exit status: 0 every item stored; 1 some failed (named) or a service
// failed; 2 bad usage or a folder that is not an export.
#include <google/protobuf/util/json_util.h>
#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "absl/strings/str_cat.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/export_format.h"
#include "clients/radish/json_line.h"
#include "clients/radish/rpc_channel.h"
#include "services/common/descriptor_convert.h"

namespace radish::cli {
namespace {

// At most this many failures are named; the rest are counted.
constexpr int kNamedFailures = 10;
// Items an ImportRequest carries: ~0.6 MiB of the default record, well
// under the server's 4 MiB message limit.
constexpr int kItemsPerMessage = 128;

// The parameter key of records made from `record`, as the index keys them.
std::string KeyOf(const v1::Descriptor& record) {
  if (!record.params_key().empty()) return record.params_key();
  absl::StatusOr<DescriptorParams> p = ParamsFromProto(record.params());
  return p.ok() ? ParamsKey(*p) : "";
}

void FactsFrom(const Json& j, v1::MeshFacts* f) {
  f->set_vertices(j.value("vertices", uint64_t{0}));
  f->set_triangles(j.value("triangles", uint64_t{0}));
  f->set_total_area(j.value("total_area", 0.0));
  const Json ball = j.value("bounding_ball", Json::array());
  if (ball.size() == 4) {
    v1::Ball* b = f->mutable_bounding_ball();
    b->set_center_x(ball[0].get<double>());
    b->set_center_y(ball[1].get<double>());
    b->set_center_z(ball[2].get<double>());
    b->set_radius(ball[3].get<double>());
  }
}

// The folder's items as insert requests, read one at a time.
class ExportReader {
 public:
  static absl::StatusOr<ExportReader> Open(const std::filesystem::path& dir) {
    ExportReader r;
    std::ifstream manifest_file(dir / "manifest.json");
    if (!manifest_file) {
      return absl::InvalidArgumentError(absl::StrCat(
          dir.string(), " holds no manifest.json: not a radish export"));
    }
    const Json manifest = Json::parse(manifest_file, nullptr, false);
    if (manifest.is_discarded() ||
        manifest.value("format", "") != kExportFormat) {
      return absl::InvalidArgumentError(
          absl::StrCat(dir.string(), "/manifest.json is not a ", kExportFormat,
                       " manifest"));
    }
    r.count_ = manifest.value("count", uint64_t{0});
    const std::string record = manifest.value("record", Json::object()).dump();
    if (!google::protobuf::util::JsonStringToMessage(record, &r.template_)
             .ok()) {
      return absl::InvalidArgumentError(
          "manifest.json's record is not a radish.v1.Descriptor");
    }
    absl::StatusOr<NpyReader> g = NpyReader::Open((dir / "g.npy").string());
    if (!g.ok()) return g.status();
    absl::StatusOr<NpyReader> l = NpyReader::Open((dir / "l.npy").string());
    if (!l.ok()) return l.status();
    if (g->rows() != r.count_ || l->rows() != r.count_) {
      return absl::InvalidArgumentError(absl::StrCat(
          "manifest.json says ", r.count_, " items but g.npy holds ", g->rows(),
          " rows and l.npy ", l->rows()));
    }
    r.g_.emplace(*std::move(g));
    r.l_.emplace(*std::move(l));
    r.items_.open(dir / "items.jsonl");
    if (!r.items_) {
      return absl::InvalidArgumentError(dir.string() + " holds no items.jsonl");
    }
    return r;
  }

  uint64_t count() const { return count_; }
  const v1::Descriptor& record_template() const { return template_; }

  // The next item; OutOfRange after the last.
  absl::Status Next(v1::InsertRequest* request) {
    std::string line;
    if (!std::getline(items_, line)) {
      return read_ == count_ ? absl::OutOfRangeError("done")
                             : absl::InvalidArgumentError(absl::StrCat(
                                   "items.jsonl ends after ", read_, " of ",
                                   count_, " items"));
    }
    const Json item = Json::parse(line, nullptr, false);
    if (item.is_discarded() || !item.contains("id") ||
        !item["id"].is_string()) {
      return absl::InvalidArgumentError(absl::StrCat(
          "items.jsonl line ", read_ + 1, " is not an item with an id"));
    }
    request->Clear();
    request->set_id(item["id"].get<std::string>());
    v1::Descriptor* d = request->mutable_record();
    *d = template_;
    if (absl::Status s = g_->Next(&row_); !s.ok()) return s;
    d->mutable_global()->Assign(row_.begin(), row_.end());
    if (absl::Status s = l_->Next(&row_); !s.ok()) return s;
    d->mutable_local()->Assign(row_.begin(), row_.end());
    FactsFrom(item.value("facts", Json::object()), d->mutable_facts());
    const Json metadata = item.value("metadata", Json::object());
    for (const auto& [k, v] : metadata.items()) {
      if (v.is_string())
        (*request->mutable_metadata())[k] = v.get<std::string>();
    }
    ++read_;
    return absl::OkStatus();
  }

 private:
  ExportReader() = default;

  uint64_t count_ = 0;
  uint64_t read_ = 0;
  v1::Descriptor template_;
  std::optional<NpyReader> g_, l_;
  std::ifstream items_;
  std::vector<float> row_;
};

}  // namespace

int RunImport(const ImportOptions& options, const Args& args,
              const CommandIo& io) {
  if (args.size() != 1) {
    return Fail(io, "import", "usage: radish import DIR [--force]", 2);
  }
  absl::StatusOr<ExportReader> reader = ExportReader::Open(args[0]);
  if (!reader.ok()) {
    return Fail(io, "import", std::string(reader.status().message()), 2);
  }
  IndexClient index = MakeIndexClient(options.common.services);
  absl::StatusOr<v1::StatsResponse> stats = index.Stats();
  if (!stats.ok()) {
    return Fail(io, "import", std::string(stats.status().message()), 1);
  }
  // Records of another identity would each be refused: say so once, first.
  const v1::Descriptor& t = reader->record_template();
  const bool held = stats->has_profile() || stats->count() > 0;
  const std::string held_version = stats->has_profile()
                                       ? stats->profile().descriptor_version()
                                       : stats->descriptor_version();
  const std::string held_key = stats->has_profile()
                                   ? stats->profile().params_key()
                                   : stats->params_key();
  if (held && reader->count() > 0 &&
      (t.version() != held_version || KeyOf(t) != held_key)) {
    return Fail(io, "import",
                absl::StrCat("the folder holds ", t.version(), " [", KeyOf(t),
                             "] records but the index takes ", held_version,
                             " [", held_key,
                             "]; import into an empty index (a new --data "
                             "directory)"),
                1);
  }
  // The Import call's stub (IndexClient has no Import yet).
  const ServiceOptions& services = options.common.services;
  std::unique_ptr<v1::Index::Stub> stub = v1::Index::NewStub(
      MakeChannel(services.index, 64 << 20, 64 << 20, services.security));
  grpc::ClientContext ctx;
  ctx.set_deadline(
      std::chrono::system_clock::now() +
      CallDeadline(services) *
          static_cast<int>(std::max<uint64_t>(1, reader->count() / 1000 + 1)));
  v1::ImportResponse response;
  std::unique_ptr<grpc::ClientWriter<v1::ImportRequest>> writer =
      stub->Import(&ctx, &response);
  absl::Status read_status;
  v1::ImportRequest request;
  request.set_upsert(options.force);
  bool sending = true;
  while (sending) {
    absl::Status s = reader->Next(request.add_items());
    const bool end = absl::IsOutOfRange(s);
    if (!s.ok()) {
      request.mutable_items()->RemoveLast();
      if (!end) read_status = s;
    }
    if (!s.ok() || request.items_size() == kItemsPerMessage) {
      if (request.items_size() > 0 && !writer->Write(request)) break;
      request.clear_items();
    }
    sending = s.ok();
  }
  writer->WritesDone();
  const grpc::Status finished = writer->Finish();
  absl::Status s = absl::OkStatus();
  if (!finished.ok()) {
    // A load already running is UNAVAILABLE too, but the server was reached.
    s = finished.error_message().find("bulk load") != std::string::npos
            ? absl::UnavailableError(finished.error_message())
            : ExplainRpcError(finished, "radish-index", services.index,
                              "index");
  }
  const uint64_t stored = response.stored(), failed = response.refused();
  for (int i = 0; i < response.errors_size() && i < kNamedFailures; ++i) {
    io.err << "radish import: " << response.errors(i).id() << ": "
           << response.errors(i).error().message() << "\n";
  }
  if (failed > kNamedFailures) {
    io.err << "radish import: and " << failed - kNamedFailures
           << " more failed\n";
  }
  if (options.common.json) {
    io.out << JsonLine({{"imported", stored}, {"failed", failed}}) << "\n";
  } else {
    io.out << "imported " << stored << " models";
    if (failed > 0) io.out << ", " << failed << " failed";
    io.out << "\n";
  }
  if (!read_status.ok()) {
    return Fail(io, "import", std::string(read_status.message()), 1);
  }
  if (!s.ok()) return Fail(io, "import", std::string(s.message()), 1);
  return failed > 0 || stored < reader->count() ? 1 : 0;
}

}  // namespace radish::cli
