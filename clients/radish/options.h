// What the commands read instead of flags. cli_flags.cc fills these from the
// command line, in one place; tests build them directly. Every default here
// is the flag's default (the flags take theirs from these structs).
#ifndef RADISH_CLIENTS_RADISH_OPTIONS_H_
#define RADISH_CLIENTS_RADISH_OPTIONS_H_

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "clients/radish/extractor_client.h"
#include "clients/radish/rpc_channel.h"

namespace radish::cli {

// Where the services are and how to call them.
struct ServiceOptions {
  std::string extractor = "127.0.0.1:50051";  // --extractor
  std::string index = "127.0.0.1:50052";      // --index
  int deadline_s = 60;                        // --deadline_s, per call
  // --max_mesh_bytes: the largest mesh file sent.
  int64_t max_mesh_bytes = static_cast<int64_t>(kDefaultMaxMeshBytes);
  // From --tls_ca, --tls_cert, --tls_key, --tls_server_name and the token
  // (LoadChannelSecurityFlags in cli_flags.h).
  ChannelSecurity security;
};

// --profile (profile.h), --descriptor (descriptor_choice.h) and the flags
// that override the profile: the descriptor parameters (ParamsFrom in
// cli_common.h) and the ranking (SetRanking in profile.h). Empty / 0 /
// nullopt: the profile's value.
struct ProfileOptions {
  // Empty: the index's (profile.h), or the default for a new index.
  std::string profile;
  std::string descriptor;
  std::string align;                // none, pca or cpca
  std::vector<std::string> frames;  // --frames none,cpca
  int width = 0;
  int grid = 0;
  std::optional<double> offset;
  std::string values;  // raw or sqrt
  double weight_local = 0;
  std::optional<int> context_k;
};

// What every command may read.
struct CommonOptions {
  ServiceOptions services;
  ProfileOptions profile;
  bool json = false;  // --json
  std::string out;    // --out: render's folder, eval's results, plot's SVG
};

struct IngestOptions {
  CommonOptions common;
  bool force = false;             // --force
  std::string id_from = "stem";   // --id_from: stem or relpath
  std::string id_prefix;          // --id_prefix
  std::vector<std::string> tags;  // --tag key=value,...: every item's
  std::string tags_file;          // --tags FILE: per id (ingest_tags.h)
  // The first Ctrl-C stops sending (the rest is still answered and the
  // summary printed), a second kills; off for tests.
  bool catch_sigint = false;
};

struct QueryOptions {
  CommonOptions common;
  std::string id;                        // --id
  std::string ids_file;                  // --ids
  int k = 10;                            // -k
  bool exact = false;                    // --exact
  std::string normalisation = "global";  // or per-query
  std::string component = "hybrid";      // or global, local
  int poses = 0;                         // --poses: 0, 1, 24 or 48
  // --filter key=value,...: a key given several times matches any of its
  // values; different keys must all match.
  std::vector<std::string> filters;
  bool payload = false;  // --payload: print each result's metadata
  // --html: also write this self-contained page of thumbnails (the query's
  // and its hits', from their stored paths); "" none.
  std::string html;
};

struct RenderOptions {
  CommonOptions common;
  // --thumbnail: one shaded picture a mesh (RenderThumbnail) instead of the
  // descriptor's views.
  bool thumbnail = false;
};

struct ListOptions {
  CommonOptions common;
  std::string after;  // --after: start after this id
  int limit = 0;      // --limit: items at most; 0: all
};

struct ImportOptions {
  CommonOptions common;
  bool force = false;  // --force: replace stored ids
};

struct EvalOptions {
  CommonOptions common;
  std::string cla;          // --cla
  std::string models;       // --models
  std::string from_matrix;  // --from_matrix
  std::string matrix;       // --matrix
  std::string plot;         // --plot
  std::string label;        // --label
  // --baseline LABEL=PATH, each: more matrices of the same models, evaluated
  // beside the main one.
  std::vector<std::string> baselines;
  bool per_class = false;  // --per_class
  std::string html;        // --html: the report page
  int worst = 10;          // --worst: worst queries on the page
};

}  // namespace radish::cli

#endif  // RADISH_CLIENTS_RADISH_OPTIONS_H_
