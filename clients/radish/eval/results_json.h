// Evaluation results as JSON, for `radish eval --json/--out` and `radish plot`.
//
// One result is one JSON object on one line:
//   {"label": "lightfield-v1.8", "NN": 0.67667, "FT": …, "ST": …, "E": …,
//    "DCG": …, "AP": …, "queries": 300, "models": 300, "skipped": 0,
//    "recall": [0.05, …, 1.0], "pr": [0.76555, …], "cla": "…", "matrix": "…"}
// With per-class results (`radish eval --per_class`) it also holds
//   "per_class": [{"class": "chair", "size": 12, "queries": 12, "NN": …,
//                  "FT": …, "ST": …, "E": …, "DCG": …, "AP": …}, …]
// in class-file order; readers that do not know the key ignore it.
// The metric keys are those of the dev set's baselines/metrics.json. Reading
// also accepts that file's shape: an object whose members are such objects,
// each labelled by its key when it has no "label", and JSON lines: one result
// a line, as `radish eval --baseline` writes them.
//
// Written and read with nlohmann-json (clients/radish/json_line.h). Plain
// functions; no state.
#ifndef RADISH_CLIENTS_RADISH_EVAL_RESULTS_JSON_H_
#define RADISH_CLIENTS_RADISH_EVAL_RESULTS_JSON_H_

#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"
#include "clients/radish/eval/metrics.h"

namespace radish::eval {

struct Results {
  std::string label;  // legend text; may be empty
  Scores metrics;     // the means over queries
  int queries = 0;
  int models = 0;
  int skipped = 0;
  std::string cla;     // provenance, optional: the class file
  std::string matrix;  // and the matrix evaluated
  // Per class (ClassResult.mean without "pr"); empty: none in the JSON.
  std::vector<ClassResult> per_class;
};

Results ResultsFrom(const Evaluation& ev, std::string label);

// One line, no trailing newline; numbers in shortest round-trip form.
std::string ResultsToJson(const Results& r);

// Parses one result object, an object of them, or lines of them (see above).
// Requires the keys NN, FT, ST, E, DCG, AP and a 20-value "pr" in each (and
// class, size, queries and the six metrics in each per_class entry);
// `source` names the text in error messages.
absl::StatusOr<std::vector<Results>> ParseResultsJson(
    absl::string_view text, absl::string_view source = "results");
absl::StatusOr<std::vector<Results>> ReadResultsJsonFile(
    const std::string& path);

}  // namespace radish::eval

#endif  // RADISH_CLIENTS_RADISH_EVAL_RESULTS_JSON_H_
