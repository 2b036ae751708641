#include "clients/radish/eval/results_json.h"

#include <initializer_list>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "clients/radish/eval/cla.h"
#include "clients/radish/json_line.h"

namespace radish::eval {
namespace {

using cli::Json;

// The member `key` of object `v`; null when there is none.
const Json* Find(const Json& v, absl::string_view key) {
  const auto it = v.find(std::string(key));
  return it == v.end() ? nullptr : &*it;
}

bool LooksLikeResult(const Json& v) {
  return v.is_object() && Find(v, "pr") != nullptr;
}

absl::StatusOr<Results> ResultFromJson(const Json& v, absl::string_view where) {
  Results r;
  const auto number = [&](absl::string_view key, double& out) -> absl::Status {
    const Json* f = Find(v, key);
    if (f == nullptr || !f->is_number()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": missing the number \"", key, "\""));
    }
    out = f->get<double>();
    return absl::OkStatus();
  };
  Scores& m = r.metrics;
  for (const auto& [key, out] :
       std::initializer_list<std::pair<const char*, double*>>{{"NN", &m.nn},
                                                              {"FT", &m.ft},
                                                              {"ST", &m.st},
                                                              {"E", &m.e},
                                                              {"DCG", &m.dcg},
                                                              {"AP", &m.ap}}) {
    if (absl::Status s = number(key, *out); !s.ok()) return s;
  }
  const Json& pr = *Find(v, "pr");
  if (!pr.is_array() || pr.size() != kRecallLevels) {
    return absl::InvalidArgumentError(absl::StrCat(
        where, ": \"pr\" must be an array of ", kRecallLevels, " precisions"));
  }
  for (int l = 0; l < kRecallLevels; ++l) {
    if (!pr[l].is_number()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": \"pr\"[", l, "] is not a number"));
    }
    m.pr[l] = pr[l].get<double>();
  }
  const auto integer = [&](absl::string_view key, int& out) {
    const Json* f = Find(v, key);
    if (f != nullptr && f->is_number())
      out = static_cast<int>(f->get<double>());
  };
  integer("queries", r.queries);
  integer("models", r.models);
  integer("skipped", r.skipped);
  const auto text = [&](absl::string_view key, std::string& out) {
    const Json* f = Find(v, key);
    if (f != nullptr && f->is_string()) out = f->get<std::string>();
  };
  text("label", r.label);
  text("cla", r.cla);
  text("matrix", r.matrix);
  return r;
}

// `text` as a JSON document; InvalidArgument naming the byte offset.
absl::StatusOr<Json> ParseDocument(absl::string_view text) {
  // nlohmann-json reports a syntax error by exception; it stops here.
  try {
    return Json::parse(text.begin(), text.end());
  } catch (const Json::parse_error& e) {
    return absl::InvalidArgumentError(
        absl::StrCat("byte ", e.byte, ": ", e.what()));
  }
}

}  // namespace

Results ResultsFrom(const Evaluation& ev, std::string label) {
  Results r;
  r.label = std::move(label);
  r.metrics = ev.mean;
  r.queries = ev.queries;
  r.models = ev.models;
  r.skipped = ev.skipped;
  return r;
}

std::string ResultsToJson(const Results& r) {
  const Scores& m = r.metrics;
  Json j = {{"label", r.label},   {"NN", m.nn},
            {"FT", m.ft},         {"ST", m.st},
            {"E", m.e},           {"DCG", m.dcg},
            {"AP", m.ap},         {"queries", r.queries},
            {"models", r.models}, {"skipped", r.skipped}};
  Json& recall = j["recall"] = Json::array();
  for (int l = 0; l < kRecallLevels; ++l) recall.push_back(RecallLevel(l));
  j["pr"] = m.pr;
  if (!r.cla.empty()) j["cla"] = r.cla;
  if (!r.matrix.empty()) j["matrix"] = r.matrix;
  return cli::JsonLine(j);
}

absl::StatusOr<std::vector<Results>> ParseResultsJson(
    absl::string_view text, absl::string_view source) {
  absl::StatusOr<Json> doc = ParseDocument(text);
  if (!doc.ok()) {
    return absl::InvalidArgumentError(
        absl::StrCat(source, ": not valid JSON at ", doc.status().message()));
  }
  std::vector<Results> out;
  if (LooksLikeResult(*doc)) {
    absl::StatusOr<Results> r = ResultFromJson(*doc, source);
    if (!r.ok()) return r.status();
    out.push_back(*std::move(r));
    return out;
  }
  if (doc->is_object()) {
    for (auto it = doc->begin(); it != doc->end(); ++it) {
      const std::string& key = it.key();
      if (!LooksLikeResult(it.value())) continue;
      absl::StatusOr<Results> r =
          ResultFromJson(it.value(), absl::StrCat(source, ": \"", key, "\""));
      if (!r.ok()) return r.status();
      if (r->label.empty()) r->label = key;
      out.push_back(*std::move(r));
    }
  }
  if (out.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(source,
                     ": no evaluation result in it (an object with NN, FT, ST, "
                     "E, DCG, AP and \"pr\", "
                     "as `radish eval --json` prints)"));
  }
  return out;
}

absl::StatusOr<std::vector<Results>> ReadResultsJsonFile(
    const std::string& path) {
  absl::StatusOr<std::string> text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  return ParseResultsJson(*text, path);
}

}  // namespace radish::eval
