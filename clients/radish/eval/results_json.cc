#include "clients/radish/eval/results_json.h"

#include <array>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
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

// The six metric keys and where each goes in `m`.
std::array<std::pair<const char*, double*>, 6> MetricFields(Scores& m) {
  return {{{"NN", &m.nn},
           {"FT", &m.ft},
           {"ST", &m.st},
           {"E", &m.e},
           {"DCG", &m.dcg},
           {"AP", &m.ap}}};
}

absl::Status ReadNumber(const Json& v, absl::string_view key,
                        absl::string_view where, double& out) {
  const Json* f = Find(v, key);
  if (f == nullptr || !f->is_number()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": missing the number \"", key, "\""));
  }
  out = f->get<double>();
  return absl::OkStatus();
}

absl::StatusOr<ClassResult> ClassResultFromJson(const Json& v,
                                                absl::string_view where) {
  ClassResult c;
  const Json* name = Find(v, "class");
  if (!v.is_object() || name == nullptr || !name->is_string()) {
    return absl::InvalidArgumentError(
        absl::StrCat(where, ": missing the string \"class\""));
  }
  c.name = name->get<std::string>();
  const std::string at = absl::StrCat(where, " (class '", c.name, "')");
  double size = 0, queries = 0;
  if (absl::Status s = ReadNumber(v, "size", at, size); !s.ok()) return s;
  if (absl::Status s = ReadNumber(v, "queries", at, queries); !s.ok()) return s;
  c.size = static_cast<int>(size);
  c.queries = static_cast<int>(queries);
  for (const auto& [key, out] : MetricFields(c.mean)) {
    if (absl::Status s = ReadNumber(v, key, at, *out); !s.ok()) return s;
  }
  return c;
}

absl::StatusOr<Results> ResultFromJson(const Json& v, absl::string_view where) {
  Results r;
  for (const auto& [key, out] : MetricFields(r.metrics)) {
    if (absl::Status s = ReadNumber(v, key, where, *out); !s.ok()) return s;
  }
  Scores& m = r.metrics;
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
  if (const Json* per_class = Find(v, "per_class"); per_class != nullptr) {
    if (!per_class->is_array()) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": \"per_class\" must be an array"));
    }
    for (size_t i = 0; i < per_class->size(); ++i) {
      absl::StatusOr<ClassResult> c = ClassResultFromJson(
          (*per_class)[i], absl::StrCat(where, ": \"per_class\"[", i, "]"));
      if (!c.ok()) return c.status();
      r.per_class.push_back(*std::move(c));
    }
  }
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
  r.per_class = ev.per_class;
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
  if (!r.per_class.empty()) {
    Json& per_class = j["per_class"] = Json::array();
    for (const ClassResult& c : r.per_class) {
      const Scores& s = c.mean;
      per_class.push_back({{"class", c.name},
                           {"size", c.size},
                           {"queries", c.queries},
                           {"NN", s.nn},
                           {"FT", s.ft},
                           {"ST", s.st},
                           {"E", s.e},
                           {"DCG", s.dcg},
                           {"AP", s.ap}});
    }
  }
  return cli::JsonLine(j);
}

absl::StatusOr<std::vector<Results>> ParseResultsJson(
    absl::string_view text, absl::string_view source) {
  absl::StatusOr<Json> doc = ParseDocument(text);
  if (!doc.ok()) {
    // Several results, one a line (`radish eval --baseline ... --out`)?
    std::vector<absl::string_view> lines =
        absl::StrSplit(text, '\n', absl::SkipWhitespace());
    if (lines.size() < 2) {
      return absl::InvalidArgumentError(
          absl::StrCat(source, ": not valid JSON at ", doc.status().message()));
    }
    std::vector<Results> out;
    for (size_t i = 0; i < lines.size(); ++i) {
      const std::string where = absl::StrCat(source, " result ", i + 1);
      absl::StatusOr<Json> line = ParseDocument(lines[i]);
      if (!line.ok()) {
        return absl::InvalidArgumentError(absl::StrCat(
            where, ": not valid JSON at ", line.status().message()));
      }
      if (!LooksLikeResult(*line)) {
        return absl::InvalidArgumentError(
            absl::StrCat(where, ": not an evaluation result (no \"pr\")"));
      }
      absl::StatusOr<Results> r = ResultFromJson(*line, where);
      if (!r.ok()) return r.status();
      out.push_back(*std::move(r));
    }
    return out;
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
