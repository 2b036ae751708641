// radish export --out DIR: every stored item, its payload and its
// descriptor, into a new folder numpy reads (export_format.h,
// docs/operations.md "Export format"), a page of radish-index's List at a
// time. radish import reads it back.
//
// Exit status: 0 done; 1 the index or the folder failed; 2 bad usage.
#include <google/protobuf/util/json_util.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <string>

#include "absl/strings/str_cat.h"
#include "clients/radish/cli_common.h"
#include "clients/radish/commands.h"
#include "clients/radish/export_format.h"
#include "clients/radish/json_line.h"

namespace radish::cli {
namespace {

Json FactsJson(const v1::MeshFacts& f) {
  const v1::Ball& b = f.bounding_ball();
  return {{"vertices", f.vertices()},
          {"triangles", f.triangles()},
          {"total_area", f.total_area()},
          {"bounding_ball",
           {b.center_x(), b.center_y(), b.center_z(), b.radius()}}};
}

// A record's shared fields: everything but its vectors and facts.
std::string TemplateJson(v1::Descriptor record) {
  record.clear_global();
  record.clear_local();
  record.clear_facts();
  std::string json;
  google::protobuf::util::JsonPrintOptions options;
  options.preserve_proto_field_names = true;
  (void)google::protobuf::util::MessageToJsonString(record, &json, options);
  return json;
}

}  // namespace

int RunExport(const CommonOptions& options, const Args& args,
              const CommandIo& io) {
  namespace fs = std::filesystem;
  if (!args.empty() || options.out.empty()) {
    return Fail(io, "export", "usage: radish export --out DIR", 2);
  }
  const fs::path dir = options.out;
  std::error_code ec;
  if (fs::exists(dir, ec) && !fs::is_empty(dir, ec)) {
    return Fail(io, "export",
                absl::StrCat(dir.string(),
                             " exists and is not empty; export writes a new "
                             "folder"),
                2);
  }
  IndexClient index = MakeIndexClient(options.services);
  absl::StatusOr<v1::StatsResponse> stats = index.Stats();
  if (!stats.ok()) {
    return Fail(io, "export", std::string(stats.status().message()), 1);
  }
  fs::create_directories(dir, ec);
  if (ec) {
    return Fail(
        io, "export",
        absl::StrCat("cannot create ", dir.string(), ": ", ec.message()), 1);
  }
  std::ofstream items(dir / "items.jsonl", std::ios::trunc);
  std::optional<NpyWriter> g, l;
  std::string record_template;
  size_t g_size = 0, l_size = 0;
  std::string after;
  do {
    absl::StatusOr<v1::ListResponse> page =
        index.List(after, 1000, /*with_descriptors=*/true);
    if (!page.ok()) {
      return Fail(io, "export", std::string(page.status().message()), 1);
    }
    for (const v1::GetResponse& item : page->items()) {
      const v1::Descriptor& r = item.record();
      if (!g) {
        g_size = static_cast<size_t>(r.global_size());
        l_size = static_cast<size_t>(r.local_size());
        absl::StatusOr<NpyWriter> gw =
            NpyWriter::Open((dir / "g.npy").string(), g_size);
        absl::StatusOr<NpyWriter> lw =
            NpyWriter::Open((dir / "l.npy").string(), l_size);
        if (!gw.ok() || !lw.ok()) {
          return Fail(
              io, "export",
              std::string((gw.ok() ? lw.status() : gw.status()).message()), 1);
        }
        g.emplace(*std::move(gw));
        l.emplace(*std::move(lw));
        record_template = TemplateJson(r);
      }
      if (static_cast<size_t>(r.global_size()) != g_size ||
          static_cast<size_t>(r.local_size()) != l_size) {
        return Fail(io, "export",
                    absl::StrCat("item '", item.id(),
                                 "' has other vector "
                                 "sizes than the first; the index changed "
                                 "during the export"),
                    1);
      }
      const std::map<std::string, std::string> metadata(item.metadata().begin(),
                                                        item.metadata().end());
      Json meta = Json::object();
      for (const auto& [k, v] : metadata) meta[k] = v;
      items << JsonLine({{"id", item.id()},
                         {"metadata", meta},
                         {"facts", FactsJson(r.facts())}})
            << "\n";
      absl::Status s = g->Append(r.global().data());
      if (s.ok()) s = l->Append(r.local().data());
      if (!s.ok()) return Fail(io, "export", std::string(s.message()), 1);
    }
    after = page->next_after();
  } while (!after.empty());
  const uint64_t count = g ? g->rows() : 0;
  if (g) {
    absl::Status s = g->Close();
    if (s.ok()) s = l->Close();
    if (!s.ok()) return Fail(io, "export", std::string(s.message()), 1);
  } else {
    // An empty index: empty arrays, so a reader need not special-case it.
    for (const char* name : {"g.npy", "l.npy"}) {
      absl::StatusOr<NpyWriter> w = NpyWriter::Open((dir / name).string(), 0);
      if (!w.ok() || !w->Close().ok()) {
        return Fail(io, "export", absl::StrCat("cannot write ", name), 1);
      }
    }
  }
  items.close();
  Json manifest = {
      {"format", kExportFormat},
      {"count", count},
      {"g_size", g_size},
      {"l_size", l_size},
      {"record", record_template.empty() ? Json::object()
                                         : Json::parse(record_template)}};
  if (stats->has_profile()) {
    manifest["profile"] = {{"name", stats->profile().name()},
                           {"weight_local", stats->profile().weight_local()},
                           {"context_k", stats->profile().context_k()}};
  }
  std::ofstream(dir / "manifest.json", std::ios::trunc)
      << manifest.dump(2) << "\n";
  if (!items) return Fail(io, "export", "cannot write items.jsonl", 1);
  if (options.json) {
    io.out << JsonLine({{"exported", count}, {"out", dir.string()}}) << "\n";
  } else {
    io.out << "exported " << count << " models to " << dir.string() << "\n";
  }
  return 0;
}

}  // namespace radish::cli
