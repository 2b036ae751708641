#include "clients/radish/help.h"

#include <cstring>
#include <set>

#include "absl/strings/str_cat.h"
#include "absl/strings/str_join.h"
#include "services/common/program_flags.h"

namespace radish::cli {
namespace {

// `own`, then the descriptor flags of every command that describes meshes.
std::vector<const char*> WithDescriptorFlags(std::vector<const char*> own) {
  for (const char* flag : {"profile", "descriptor", "align", "frames", "width",
                           "grid", "offset", "values", "max_mesh_bytes"}) {
    own.push_back(flag);
  }
  return own;
}

// Flags every command takes: where the services are and how to reach them.
const std::vector<const char*>& ServiceFlags() {
  static const auto* flags = new std::vector<const char*>{
      "extractor", "index",           "deadline_s", "tls_ca",   "tls_cert",
      "tls_key",   "tls_server_name", "token_file", "log_level"};
  return *flags;
}

std::vector<std::string> Names(const std::vector<const char*>& flags) {
  return {flags.begin(), flags.end()};
}

}  // namespace

const std::vector<CommandHelp>& CommandHelps() {
  static const auto* helps = new std::vector<CommandHelp>{
      {"ingest",
       "ingest PATH... [--force]",
       "describe meshes and folders and store them in the index",
       WithDescriptorFlags(
           {"force", "id_from", "id_prefix", "tag", "tags", "json"}),
       {"radish ingest meshes/                  # resumable; --force redoes "
        "all",
        "radish ingest ShapeNetCore/ --id_from relpath --id_prefix sn/",
        "radish ingest chairs/ --tag class=chair --tags licences.csv",
        "radish ingest meshes/ --profile paper  # the paper-exact descriptor",
        "radish ingest meshes/ --descriptor d2 --index ADDR  # a baseline, "
        "own index"}},
      {"query",
       "query MESH... | --id ID | --ids FILE [-k 10]",
       "the nearest stored models, streamed; several queries in one call",
       WithDescriptorFlags({"id", "ids", "k", "exact", "normalisation",
                            "component", "filter", "payload", "poses",
                            "weight_local", "context_k", "json", "html"}),
       {"radish query chair.obj -k 10", "radish query --id m42 --json",
        "radish query --id m42 --exact --component local --normalisation "
        "per-query",
        "radish query a.obj b.obj c.obj --json  # one result list each",
        "radish query --ids ids.txt -k 5  # one stored id a line",
        "radish query chair.obj --filter class=chair,source=shapenet "
        "--payload",
        "radish query chair.obj --poses 48  # a paper index: 48 cube poses",
        "radish query chair.obj -k 8 --html hits.html  # thumbnails, one "
        "page"}},
      {"eval",
       "eval --cla F.cla [--matrix F | --from_matrix F]",
       "retrieval metrics (NN FT ST E DCG AP, PR) of the index or a matrix",
       {"cla", "models", "from_matrix", "matrix", "plot", "label", "baseline",
        "per_class", "html", "worst", "out", "json", "weight_local",
        "context_k", "profile", "descriptor"},
       {"radish eval --cla shapes-dev.cla --matrix radish.f32 --json",
        "radish eval --cla shapes-dev.cla --models models.txt \\\n"
        "      --from_matrix lf.f32 --out lf.json --plot pr.svg",
        "radish eval --cla shapes-dev.cla --from_matrix radish.f32 \\\n"
        "      --baseline lightfield=lf.f32,shapesph=sph.f32 --per_class "
        "--html report.html",
        "radish eval --descriptor d2 --cla shapes-dev.cla --index ADDR"}},
      {"plot",
       "plot A.json... --out F.svg",
       "PR curves of several eval results in one SVG",
       {"out"},
       {"radish plot lf.json sph.json --out pr.svg"}},
      {"render",
       "render MESH --out DIR | render MESH... --thumbnail --out DIR",
       "the descriptor's views of a mesh, or shaded thumbnails, as PNG files",
       WithDescriptorFlags({"out", "thumbnail"}),
       {"radish render chair.obj --out views/",
        "radish render chair.obj table.obj --thumbnail --out pictures/"}},
      {"stats",
       "stats [--json]",
       "what radish-index holds: items, descriptor identity, maxima",
       {"json"},
       {"radish stats --json"}},
      {"delete",
       "delete ID...",
       "remove stored models (all or nothing)",
       {"json"},
       {"radish delete m42 m43"}},
      {"describe",
       "describe MESH...",
       "each mesh's descriptor, without storing it",
       WithDescriptorFlags({"json"}),
       {"radish describe chair.obj --json"}},
      {"list",
       "list [--after ID] [--limit N]",
       "the stored ids and their payloads, in id order",
       {"after", "limit", "json"},
       {"radish list --limit 20", "radish list --after m42 --json"}},
      {"export",
       "export --out DIR",
       "every stored model, payload and descriptor, as files numpy reads",
       {"out", "json"},
       {"radish export --out backup/  # then np.load('backup/g.npy')"}},
      {"import",
       "import DIR [--force]",
       "load a folder radish export wrote, without describing anything",
       {"force", "json"},
       {"radish import backup/ --index NEW_ADDR"}},
  };
  return *helps;
}

std::string OverviewHelp() {
  std::string s =
      "radish: find 3D models by their shape.\n\n"
      "Usage: radish COMMAND [ARGS] [FLAGS]\n\nCommands:\n";
  for (const CommandHelp& c : CommandHelps()) {
    absl::StrAppend(&s, "  ", c.name,
                    std::string(10 - std::strlen(c.name), ' '), c.summary,
                    "\n");
  }
  absl::StrAppend(
      &s,
      "\nradish help COMMAND (or radish COMMAND --help) shows its flags and "
      "examples;\nradish help services the flags that reach the services "
      "(--extractor\n[127.0.0.1:50051], --index [127.0.0.1:50052], TLS, "
      "tokens). Start them with\n`radish-extractor` and `radish-index --data "
      "DIR`.\n"
      "Flags take dashes or underscores (--id-from = --id_from). Exit codes: "
      "0 done,\n1 failed (some items or the call), 2 usage.\n");
  return s;
}

std::string TopicHelp(absl::string_view topic) {
  if (topic == "services") {
    return absl::StrCat("Flags of every command that reach the services:\n",
                        DescribeFlags(Names(ServiceFlags())));
  }
  for (const CommandHelp& c : CommandHelps()) {
    if (topic != c.name) continue;
    std::string s = absl::StrCat(
        "Usage: radish ", c.synopsis, "\n\n", c.summary, ".\n\nFlags:\n",
        DescribeFlags(Names(c.flags)), "\nExamples:\n");
    for (const char* e : c.examples) absl::StrAppend(&s, "  ", e, "\n");
    absl::StrAppend(&s,
                    "\nService flags (--extractor, --index, TLS, tokens): "
                    "radish help services\n");
    return s;
  }
  return "";
}

std::vector<std::string> FlagsInNoHelp() {
  std::set<std::string> listed(ServiceFlags().begin(), ServiceFlags().end());
  for (const CommandHelp& c : CommandHelps()) {
    listed.insert(c.flags.begin(), c.flags.end());
  }
  std::vector<std::string> missing;
  for (const std::string& name :
       FlagsDefinedUnder({"clients/", "services/common/"})) {
    if (!listed.contains(name)) missing.push_back(name);
  }
  return missing;
}

}  // namespace radish::cli
