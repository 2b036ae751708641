// Every flag of the CLI, and the one place that reads them: each command's
// options (options.h) are filled here, in main.cc, before it runs. Dashed
// spellings (--from-matrix) are accepted by main.cc.
#include "clients/radish/cli_flags.h"

#include <cstdint>
#include <cstdlib>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "absl/flags/flag.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "services/common/bearer_tokens.h"
#include "services/common/server_security.h"

// Defaults come from the options structs (options.h), so a test's
// default-constructed options are the command line's defaults.
ABSL_FLAG(std::string, extractor, radish::cli::ServiceOptions().extractor,
          "radish-extractor address");
ABSL_FLAG(std::string, index, radish::cli::ServiceOptions().index,
          "radish-index address");
ABSL_FLAG(bool, json, false, "machine-readable output: one JSON object a line");
ABSL_FLAG(int, deadline_s, radish::cli::ServiceOptions().deadline_s,
          "deadline of each call, in seconds");
ABSL_FLAG(int64_t, max_mesh_bytes, radish::cli::ServiceOptions().max_mesh_bytes,
          "largest mesh file sent, in bytes: the extractor's "
          "--max_mesh_bytes (a larger file is refused before it is read)");
ABSL_FLAG(std::string, align, "",
          "descriptor alignment: none, pca or cpca (default: the profile's: "
          "cpca for radish, none for paper)");
ABSL_FLAG(std::string, out, "",
          "where results go: render: a folder for the PNG files; eval: a "
          "results JSON file; plot: the SVG file; export: a new folder");
ABSL_FLAG(int, width, 0, "rendered view width W (default: the profile's, 256)");
ABSL_FLAG(int, grid, 0,
          "local centres per axis N, so N^3 centres give each vertex its gray "
          "(default: the profile's: 2 for radish, 3 for paper)");
ABSL_FLAG(std::optional<double>, offset, std::nullopt,
          "gray offset o in [0, 1): grays span [o, 1] instead of [0, 1] "
          "(default: the profile's: 0.25 for radish, 0 for paper)");
ABSL_FLAG(std::vector<std::string>, frames, {},
          "comma list of 2 or 3 distinct alignments (none, pca, cpca) whose "
          "descriptors are concatenated, e.g. none,cpca; the first is the "
          "alignment, so --align may be left out. One rendering per frame. "
          "Default: the profile's single frame (cpca for radish, none for "
          "paper); --align alone asks for that single frame");
ABSL_FLAG(std::string, values, "",
          "descriptor values: raw (spec's) or sqrt (every value replaced by "
          "its square root, so L1 distances compare square roots); default: "
          "the profile's (sqrt for radish, raw for paper)");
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
ABSL_FLAG(
    std::string, profile, radish::cli::ProfileOptions().profile,
    "the configuration to describe and search with: radish (the "
    "measured default: align cpca, 26 views, cube-map G and harmonic "
    "shell energies, the minimum over the 48 cube poses, sqrt values, "
    "grid 2, offset 0.25, weight_local 0.6, context_k 20) or paper (spec's "
    "paper-exact descriptor and distance). Default: the index's own profile "
    "(radish stats shows it), or radish for a new index and for describe "
    "and render. Flags given override it (docs/retrieval.md)");
ABSL_FLAG(double, weight_local, 0,
          "query, eval: the local share w of the hybrid distance, in (0, 1]; "
          "0: the index's profile's (0.6 for radish, 0.5 for paper)");
ABSL_FLAG(std::optional<int>, context_k, std::nullopt,
          "query, eval: contextual ranking, d / sqrt(r_query r_item) with r "
          "the mean distance to the k nearest stored items; 0: off "
          "(default: the index's profile's, 20 for radish, off for paper)");
ABSL_FLAG(std::string, descriptor, radish::cli::ProfileOptions().descriptor,
          "ingest, query, describe, eval: the descriptor. Default: the "
          "index's kind, else hybrid (spec's global + local); eval also "
          "takes global or local (the "
          "hybrid index ranked by one component); or a baseline of the paper: "
          "d2, shell, sector, spider, ingested into an index of its own "
          "(docs/baselines.md). A baseline takes only --align (sector, "
          "spider) of the descriptor flags and ignores the --profile's "
          "descriptor parameters and weight_local; its context_k applies");
ABSL_FLAG(bool, force, false,
          "ingest: describe and store every file again, replacing stored ids; "
          "import: replace stored ids");
ABSL_FLAG(std::vector<std::string>, tag, {},
          "ingest: tags stored with every item, key=value,... (e.g. "
          "source=shapenet,licence=cc-by); search filters on them");
ABSL_FLAG(std::string, tags, "",
          "ingest: per-item tags, a .csv with a header id,key... or a .json "
          "object {\"id\": {\"key\": \"value\"}}");
ABSL_FLAG(std::vector<std::string>, filter, {},
          "query: only items whose tags match, key=value,...: one key "
          "several times is any of its values, different keys all (e.g. "
          "class=chair,class=table,source=shapenet)");
ABSL_FLAG(bool, payload, false,
          "query: print each result's metadata (path, format, bytes, tags)");
ABSL_FLAG(std::string, html, "",
          "query: also write this self-contained HTML page: each query's "
          "thumbnail and its hits' (drawn by the extractor from their stored "
          "paths) with rank, id and distance; images inline, no scripts. "
          "eval: write a self-contained HTML report: overall and per-class "
          "tables, the PR plot and the worst queries, e.g. report.html");
ABSL_FLAG(bool, thumbnail, false,
          "render: one shaded thumbnail a mesh, DIR/<name>.png (256 px, as "
          "query --html shows them), instead of the descriptor's views");
ABSL_FLAG(std::string, after, "",
          "list: start after this id (a previous page's last)");
ABSL_FLAG(int, limit, 0, "list: print at most this many models; 0: all");
ABSL_FLAG(std::string, id_from, radish::cli::IngestOptions().id_from,
          "ingest: each model's id: stem (the file name without its "
          "extension) or relpath (its path below the folder given, without "
          "the extension, '/' kept: ShapeNet's <synset>/<model>/models/"
          "model_normalized)");
ABSL_FLAG(std::string, id_prefix, "",
          "ingest: put before every id, e.g. 'shapenet/'");
ABSL_FLAG(std::string, id, "", "query: search with this stored model");
ABSL_FLAG(std::string, ids, "",
          "query: a file of stored model ids, one a line ('#' comments), each "
          "a query; with mesh files too, all in one call");
ABSL_FLAG(int, k, radish::cli::QueryOptions().k,
          "query: results wanted (1..the index's max_k)");
ABSL_FLAG(bool, exact, false,
          "query: skip the pre-filter and scan every stored descriptor");
ABSL_FLAG(std::string, normalisation, radish::cli::QueryOptions().normalisation,
          "query: global (the stored set's maxima) or per-query");
ABSL_FLAG(std::string, component, radish::cli::QueryOptions().component,
          "query: the distance ranked by: hybrid, global or local");
ABSL_FLAG(int, poses, 0,
          "query: match the mesh in this many cube-group poses, 24 (the "
          "rotations) or 48 (with mirror images); an item's distance is the "
          "minimum over them (docs/retrieval.md). 0 or 1: the mesh as it is. "
          "Not with --id");
ABSL_FLAG(std::string, cla, "",
          "eval: the PSB class file, e.g. --cla shapes-dev.cla (spec §4)");
ABSL_FLAG(std::string, models, "",
          "eval: the models list (one id a line) giving the matrix's row and "
          "column order; "
          "default: the class file's order");
ABSL_FLAG(std::string, from_matrix, "",
          "eval: evaluate this N x N float32 little-endian row-major distance "
          "matrix, "
          "e.g. --from_matrix lightfield.f32");
ABSL_FLAG(std::string, matrix, "",
          "eval: write the all-pairs distance matrix of the stored models to "
          "this file");
ABSL_FLAG(std::string, plot, "",
          "eval: also draw the PR curve as an SVG file, e.g. pr.svg");
ABSL_FLAG(std::string, label, "",
          "eval: the name of this result in tables, JSON and plot legends "
          "(default: the matrix file's stem)");
ABSL_FLAG(std::vector<std::string>, baseline, {},
          "eval: LABEL=M.f32,...: distance matrices of the same models (same "
          "--models, --cla) evaluated beside the main result in every table, "
          "JSON line, plot and page, e.g. --baseline "
          "lightfield=baselines/lightfield-v1.8.f32,shapesph=baselines/"
          "shapesph.f32 (or --baseline once for each)");
ABSL_FLAG(bool, per_class, false,
          "eval: also the per-class table (class, size, NN, FT, ST, DCG; "
          "baselines beside), and per_class in the JSON");
ABSL_FLAG(int, worst, radish::cli::EvalOptions().worst,
          "eval: how many worst queries (lowest DCG) --html shows, each with "
          "its top 5 results");

namespace radish::cli {
namespace {

// Filled once by LoadChannelSecurityFlags(), before any command runs.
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

CommonOptions CommonOptionsFromFlags() {
  CommonOptions o;
  o.services.extractor = absl::GetFlag(FLAGS_extractor);
  o.services.index = absl::GetFlag(FLAGS_index);
  o.services.deadline_s = absl::GetFlag(FLAGS_deadline_s);
  o.services.max_mesh_bytes = absl::GetFlag(FLAGS_max_mesh_bytes);
  o.services.security = Security();
  ProfileOptions& p = o.profile;
  p.profile = absl::GetFlag(FLAGS_profile);
  p.descriptor = absl::GetFlag(FLAGS_descriptor);
  p.align = absl::GetFlag(FLAGS_align);
  p.frames = absl::GetFlag(FLAGS_frames);
  p.width = absl::GetFlag(FLAGS_width);
  p.grid = absl::GetFlag(FLAGS_grid);
  p.offset = absl::GetFlag(FLAGS_offset);
  p.values = absl::GetFlag(FLAGS_values);
  p.weight_local = absl::GetFlag(FLAGS_weight_local);
  p.context_k = absl::GetFlag(FLAGS_context_k);
  o.json = absl::GetFlag(FLAGS_json);
  o.out = absl::GetFlag(FLAGS_out);
  return o;
}

RenderOptions RenderOptionsFromFlags() {
  RenderOptions o;
  o.common = CommonOptionsFromFlags();
  o.thumbnail = absl::GetFlag(FLAGS_thumbnail);
  return o;
}

ListOptions ListOptionsFromFlags() {
  ListOptions o;
  o.common = CommonOptionsFromFlags();
  o.after = absl::GetFlag(FLAGS_after);
  o.limit = absl::GetFlag(FLAGS_limit);
  return o;
}

ImportOptions ImportOptionsFromFlags() {
  ImportOptions o;
  o.common = CommonOptionsFromFlags();
  o.force = absl::GetFlag(FLAGS_force);
  return o;
}

IngestOptions IngestOptionsFromFlags() {
  IngestOptions o;
  o.common = CommonOptionsFromFlags();
  o.force = absl::GetFlag(FLAGS_force);
  o.id_from = absl::GetFlag(FLAGS_id_from);
  o.id_prefix = absl::GetFlag(FLAGS_id_prefix);
  o.tags = absl::GetFlag(FLAGS_tag);
  o.tags_file = absl::GetFlag(FLAGS_tags);
  o.catch_sigint = true;
  return o;
}

QueryOptions QueryOptionsFromFlags() {
  QueryOptions o;
  o.common = CommonOptionsFromFlags();
  o.id = absl::GetFlag(FLAGS_id);
  o.ids_file = absl::GetFlag(FLAGS_ids);
  o.filters = absl::GetFlag(FLAGS_filter);
  o.payload = absl::GetFlag(FLAGS_payload);
  o.html = absl::GetFlag(FLAGS_html);
  o.k = absl::GetFlag(FLAGS_k);
  o.exact = absl::GetFlag(FLAGS_exact);
  o.normalisation = absl::GetFlag(FLAGS_normalisation);
  o.component = absl::GetFlag(FLAGS_component);
  o.poses = absl::GetFlag(FLAGS_poses);
  return o;
}

EvalOptions EvalOptionsFromFlags() {
  EvalOptions o;
  o.common = CommonOptionsFromFlags();
  o.cla = absl::GetFlag(FLAGS_cla);
  o.models = absl::GetFlag(FLAGS_models);
  o.from_matrix = absl::GetFlag(FLAGS_from_matrix);
  o.matrix = absl::GetFlag(FLAGS_matrix);
  o.plot = absl::GetFlag(FLAGS_plot);
  o.label = absl::GetFlag(FLAGS_label);
  o.baselines = absl::GetFlag(FLAGS_baseline);
  o.per_class = absl::GetFlag(FLAGS_per_class);
  o.html = absl::GetFlag(FLAGS_html);
  o.worst = absl::GetFlag(FLAGS_worst);
  return o;
}

}  // namespace radish::cli
