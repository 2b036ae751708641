#include "clients/radish/eval/results_json.h"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <initializer_list>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "clients/radish/eval/cla.h"

namespace radish::eval {
namespace {

std::string Number(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, end);
}

// A minimal JSON reader: enough for result files (objects, arrays, strings,
// numbers, true/false/null); the error names the byte offset.
struct Json {
  enum class Kind { kNull, kBool, kNumber, kString, kArray, kObject };
  Kind kind = Kind::kNull;
  double number = 0;
  std::string string;
  std::vector<Json> array;
  std::vector<std::pair<std::string, Json>> object;

  const Json* Find(absl::string_view key) const {
    for (const auto& [k, v] : object) {
      if (k == key) return &v;
    }
    return nullptr;
  }
};

class Reader {
 public:
  explicit Reader(absl::string_view text) : text_(text) {}

  absl::StatusOr<Json> Document() {
    Json v;
    if (absl::Status s = Value(v, 0); !s.ok()) return s;
    Space();
    if (pos_ != text_.size())
      return Error("unexpected text after the JSON value");
    return v;
  }

 private:
  absl::Status Error(absl::string_view what) const {
    return absl::InvalidArgumentError(absl::StrCat("byte ", pos_, ": ", what));
  }
  void Space() {
    while (pos_ < text_.size() &&
           (text_[pos_] == ' ' || text_[pos_] == '\n' || text_[pos_] == '\t' ||
            text_[pos_] == '\r')) {
      ++pos_;
    }
  }
  bool Eat(char c) {
    Space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }
  bool Word(absl::string_view w) {
    if (text_.substr(pos_, w.size()) != w) return false;
    pos_ += w.size();
    return true;
  }

  absl::Status String(std::string& out) {
    if (!Eat('"')) return Error("expected a string");
    while (pos_ < text_.size() && text_[pos_] != '"') {
      char c = text_[pos_++];
      if (c != '\\') {
        out.push_back(c);
        continue;
      }
      if (pos_ == text_.size()) break;
      c = text_[pos_++];
      switch (c) {
        case 'n':
          out.push_back('\n');
          break;
        case 't':
          out.push_back('\t');
          break;
        case 'r':
          out.push_back('\r');
          break;
        case 'b':
          out.push_back('\b');
          break;
        case 'f':
          out.push_back('\f');
          break;
        case 'u': {
          unsigned cp = 0;
          if (pos_ + 4 > text_.size() ||
              std::from_chars(text_.data() + pos_, text_.data() + pos_ + 4, cp,
                              16)
                      .ptr != text_.data() + pos_ + 4) {
            return Error("bad \\u escape");
          }
          pos_ += 4;
          // UTF-8 for the basic plane (surrogate pairs are kept as two units).
          if (cp < 0x80) {
            out.push_back(static_cast<char>(cp));
          } else if (cp < 0x800) {
            out.push_back(static_cast<char>(0xc0 | cp >> 6));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
          } else {
            out.push_back(static_cast<char>(0xe0 | cp >> 12));
            out.push_back(static_cast<char>(0x80 | (cp >> 6 & 0x3f)));
            out.push_back(static_cast<char>(0x80 | (cp & 0x3f)));
          }
          break;
        }
        default:
          out.push_back(c);  // \" \\ \/
      }
    }
    if (pos_ == text_.size()) return Error("unterminated string");
    ++pos_;
    return absl::OkStatus();
  }

  absl::Status Value(Json& v, int depth) {
    if (depth > 64) return Error("nested too deeply");
    Space();
    if (pos_ == text_.size()) return Error("unexpected end of the text");
    const char c = text_[pos_];
    if (c == '{') {
      ++pos_;
      v.kind = Json::Kind::kObject;
      if (Eat('}')) return absl::OkStatus();
      do {
        std::pair<std::string, Json> member;
        if (absl::Status s = String(member.first); !s.ok()) return s;
        if (!Eat(':')) return Error("expected ':'");
        if (absl::Status s = Value(member.second, depth + 1); !s.ok()) return s;
        v.object.push_back(std::move(member));
      } while (Eat(','));
      if (!Eat('}')) return Error("expected ',' or '}'");
      return absl::OkStatus();
    }
    if (c == '[') {
      ++pos_;
      v.kind = Json::Kind::kArray;
      if (Eat(']')) return absl::OkStatus();
      do {
        v.array.emplace_back();
        if (absl::Status s = Value(v.array.back(), depth + 1); !s.ok())
          return s;
      } while (Eat(','));
      if (!Eat(']')) return Error("expected ',' or ']'");
      return absl::OkStatus();
    }
    if (c == '"') {
      v.kind = Json::Kind::kString;
      return String(v.string);
    }
    if (Word("true")) {
      v.kind = Json::Kind::kBool;
      v.number = 1;
      return absl::OkStatus();
    }
    if (Word("false")) {
      v.kind = Json::Kind::kBool;
      return absl::OkStatus();
    }
    if (Word("null")) return absl::OkStatus();
    const auto [end, ec] = std::from_chars(
        text_.data() + pos_, text_.data() + text_.size(), v.number);
    if (ec != std::errc()) return Error("expected a JSON value");
    pos_ = end - text_.data();
    v.kind = Json::Kind::kNumber;
    return absl::OkStatus();
  }

  absl::string_view text_;
  size_t pos_ = 0;
};

bool LooksLikeResult(const Json& v) {
  return v.kind == Json::Kind::kObject && v.Find("pr") != nullptr;
}

absl::StatusOr<Results> ResultFromJson(const Json& v, absl::string_view where) {
  Results r;
  const auto number = [&](absl::string_view key, double& out) -> absl::Status {
    const Json* f = v.Find(key);
    if (f == nullptr || f->kind != Json::Kind::kNumber) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": missing the number \"", key, "\""));
    }
    out = f->number;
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
  const Json* pr = v.Find("pr");
  if (pr->kind != Json::Kind::kArray || pr->array.size() != kRecallLevels) {
    return absl::InvalidArgumentError(absl::StrCat(
        where, ": \"pr\" must be an array of ", kRecallLevels, " precisions"));
  }
  for (int l = 0; l < kRecallLevels; ++l) {
    if (pr->array[l].kind != Json::Kind::kNumber) {
      return absl::InvalidArgumentError(
          absl::StrCat(where, ": \"pr\"[", l, "] is not a number"));
    }
    m.pr[l] = pr->array[l].number;
  }
  const auto integer = [&](absl::string_view key, int& out) {
    const Json* f = v.Find(key);
    if (f != nullptr && f->kind == Json::Kind::kNumber)
      out = static_cast<int>(f->number);
  };
  integer("queries", r.queries);
  integer("models", r.models);
  integer("skipped", r.skipped);
  const auto text = [&](absl::string_view key, std::string& out) {
    const Json* f = v.Find(key);
    if (f != nullptr && f->kind == Json::Kind::kString) out = f->string;
  };
  text("label", r.label);
  text("cla", r.cla);
  text("matrix", r.matrix);
  return r;
}

}  // namespace

std::string JsonQuote(absl::string_view s) {
  std::string out = "\"";
  for (const char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      case '\r':
        out += "\\r";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", static_cast<unsigned>(c));
          out += buf;
        } else {
          out.push_back(c);
        }
    }
  }
  out.push_back('"');
  return out;
}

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
  std::string s =
      absl::StrCat("{\"label\": ", JsonQuote(r.label),
                   ", \"NN\": ", Number(m.nn), ", \"FT\": ", Number(m.ft),
                   ", \"ST\": ", Number(m.st), ", \"E\": ", Number(m.e),
                   ", \"DCG\": ", Number(m.dcg), ", \"AP\": ", Number(m.ap),
                   ", \"queries\": ", r.queries, ", \"models\": ", r.models,
                   ", \"skipped\": ", r.skipped, ", \"recall\": [");
  for (int l = 0; l < kRecallLevels; ++l) {
    absl::StrAppend(&s, l ? ", " : "", Number(RecallLevel(l)));
  }
  absl::StrAppend(&s, "], \"pr\": [");
  for (int l = 0; l < kRecallLevels; ++l)
    absl::StrAppend(&s, l ? ", " : "", Number(m.pr[l]));
  absl::StrAppend(&s, "]");
  if (!r.cla.empty()) absl::StrAppend(&s, ", \"cla\": ", JsonQuote(r.cla));
  if (!r.matrix.empty())
    absl::StrAppend(&s, ", \"matrix\": ", JsonQuote(r.matrix));
  absl::StrAppend(&s, "}");
  return s;
}

absl::StatusOr<std::vector<Results>> ParseResultsJson(
    absl::string_view text, absl::string_view source) {
  absl::StatusOr<Json> doc = Reader(text).Document();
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
  if (doc->kind == Json::Kind::kObject) {
    for (const auto& [key, value] : doc->object) {
      if (!LooksLikeResult(value)) continue;
      absl::StatusOr<Results> r =
          ResultFromJson(value, absl::StrCat(source, ": \"", key, "\""));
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
