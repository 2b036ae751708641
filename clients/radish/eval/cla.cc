#include "clients/radish/eval/cla.h"

#include <charconv>
#include <fstream>
#include <sstream>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/ascii.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"

namespace radish::eval {
namespace {

// The non-blank lines of a text with their 1-based line numbers, each split
// into whitespace-separated tokens.
struct Line {
  int number;
  std::vector<absl::string_view> tokens;
};

std::vector<Line> Tokenise(absl::string_view text) {
  std::vector<Line> lines;
  int number = 0;
  for (absl::string_view raw : absl::StrSplit(text, '\n')) {
    ++number;
    std::vector<absl::string_view> tokens =
        absl::StrSplit(raw, absl::ByAnyChar(" \t\r\f\v"), absl::SkipEmpty());
    if (!tokens.empty()) lines.push_back({number, std::move(tokens)});
  }
  return lines;
}

std::optional<long> ParseCount(absl::string_view s) {
  long v = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), v);
  if (ec != std::errc() || end != s.data() + s.size() || v < 0)
    return std::nullopt;
  return v;
}

absl::Status LineError(absl::string_view source, int line,
                       absl::string_view message) {
  return absl::InvalidArgumentError(
      absl::StrCat(source, " line ", line, ": ", message));
}

}  // namespace

absl::StatusOr<Classification> Classification::FromClasses(
    std::vector<ModelClass> classes) {
  Classification c;
  absl::flat_hash_map<std::string, int> class_index;
  for (int i = 0; i < static_cast<int>(classes.size()); ++i) {
    const ModelClass& k = classes[i];
    if (!class_index.emplace(k.name, i).second) {
      return absl::InvalidArgumentError(
          absl::StrCat("class '", k.name, "' is declared twice"));
    }
    for (const std::string& m : k.models) {
      auto [it, inserted] = c.class_of_.emplace(m, i);
      if (!inserted) {
        return absl::InvalidArgumentError(absl::StrCat(
            "model '", m, "' is listed in class '", classes[it->second].name,
            "' and again in class '", k.name, "'"));
      }
    }
  }
  c.classes_ = std::move(classes);
  return c;
}

std::vector<std::string> Classification::ModelsInOrder() const {
  std::vector<std::string> ids;
  ids.reserve(class_of_.size());
  for (const ModelClass& k : classes_)
    ids.insert(ids.end(), k.models.begin(), k.models.end());
  return ids;
}

std::optional<int> Classification::ClassOf(absl::string_view model_id) const {
  auto it = class_of_.find(model_id);
  if (it == class_of_.end()) return std::nullopt;
  return it->second;
}

absl::StatusOr<Classification> ParseCla(absl::string_view text,
                                        absl::string_view source) {
  const std::vector<Line> lines = Tokenise(text);
  if (lines.empty()) {
    return absl::InvalidArgumentError(
        absl::StrCat(source, ": empty; expected a 'PSB 1' header"));
  }
  size_t next = 0;
  const Line& header = lines[next++];
  if (header.tokens.size() != 2 || header.tokens[0] != "PSB") {
    return LineError(source, header.number, "expected the header 'PSB 1'");
  }
  if (header.tokens[1] != "1") {
    return LineError(
        source, header.number,
        absl::StrCat("unsupported PSB format version '", header.tokens[1],
                     "' (only 'PSB 1' is known)"));
  }
  if (next == lines.size()) {
    return absl::InvalidArgumentError(absl::StrCat(
        source, ": ends after the header; expected 'numClasses numModels'"));
  }
  const Line& counts = lines[next++];
  std::optional<long> num_classes, num_models;
  if (counts.tokens.size() == 2) {
    num_classes = ParseCount(counts.tokens[0]);
    num_models = ParseCount(counts.tokens[1]);
  }
  if (!num_classes || !num_models) {
    return LineError(
        source, counts.number,
        "expected 'numClasses numModels' (two non-negative integers)");
  }

  std::vector<ModelClass> classes;
  absl::flat_hash_map<std::string, int> class_line;
  absl::flat_hash_map<std::string, std::pair<int, std::string>>
      model_line;  // id -> line, class
  long models_seen = 0;
  while (next < lines.size()) {
    const Line& head = lines[next++];
    if (head.tokens.size() != 3) {
      std::string found = absl::StrCat(head.tokens.size(), " fields");
      if (head.tokens.size() == 1) {
        found = absl::StrCat("'", head.tokens[0],
                             "' (a model beyond the previous class's count?)");
      }
      return LineError(
          source, head.number,
          absl::StrCat("expected a class header 'name parent count', found ",
                       found));
    }
    if (static_cast<long>(classes.size()) == *num_classes) {
      return LineError(
          source, head.number,
          absl::StrCat("class '", head.tokens[0], "' is beyond the ",
                       *num_classes, " classes the header declares"));
    }
    std::optional<long> count = ParseCount(head.tokens[2]);
    if (!count) {
      return LineError(
          source, head.number,
          absl::StrCat("class '", head.tokens[0], "': model count '",
                       head.tokens[2], "' is not a non-negative integer"));
    }
    ModelClass k{std::string(head.tokens[0]), std::string(head.tokens[1]), {}};
    if (auto [it, inserted] = class_line.emplace(k.name, head.number);
        !inserted) {
      return LineError(
          source, head.number,
          absl::StrCat("class '", k.name, "' was already declared on line ",
                       it->second));
    }
    for (long i = 0; i < *count; ++i) {
      if (next == lines.size()) {
        return absl::InvalidArgumentError(absl::StrCat(
            source, ": class '", k.name, "' (line ", head.number, ") declares ",
            *count, " models but the file ends after ", i));
      }
      const Line& m = lines[next++];
      if (m.tokens.size() != 1) {
        return LineError(
            source, m.number,
            absl::StrCat("class '", k.name, "' (line ", head.number,
                         ") declares ", *count, " models but only ", i,
                         " precede this line, which is not a single model id"));
      }
      std::string id(m.tokens[0]);
      if (auto [it, inserted] =
              model_line.emplace(id, std::make_pair(m.number, k.name));
          !inserted) {
        return LineError(
            source, m.number,
            absl::StrCat("model '", id, "' is listed twice (first on line ",
                         it->second.first, " in class '", it->second.second,
                         "')"));
      }
      k.models.push_back(std::move(id));
    }
    models_seen += *count;
    classes.push_back(std::move(k));
  }
  if (static_cast<long>(classes.size()) != *num_classes) {
    return absl::InvalidArgumentError(absl::StrCat(
        source, ": the header (line ", counts.number, ") declares ",
        *num_classes, " classes but the file has ", classes.size()));
  }
  if (models_seen != *num_models) {
    return absl::InvalidArgumentError(absl::StrCat(
        source, ": the header (line ", counts.number, ") declares ",
        *num_models, " models but the classes' counts add up to ",
        models_seen));
  }
  absl::StatusOr<Classification> c =
      Classification::FromClasses(std::move(classes));
  if (!c.ok())
    return absl::InvalidArgumentError(
        absl::StrCat(source, ": ", c.status().message()));
  return c;
}

absl::StatusOr<Classification> ReadClaFile(const std::string& path) {
  absl::StatusOr<std::string> text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  return ParseCla(*text, path);
}

std::string FormatCla(const Classification& c) {
  std::string s =
      absl::StrCat("PSB 1\n", c.classes().size(), " ", c.model_count(), "\n");
  for (const ModelClass& k : c.classes()) {
    absl::StrAppend(&s, "\n", k.name, " ", k.parent, " ", k.models.size(),
                    "\n");
    for (const std::string& m : k.models) absl::StrAppend(&s, m, "\n");
  }
  return s;
}

absl::StatusOr<std::vector<std::string>> ParseModelList(
    absl::string_view text, absl::string_view source) {
  std::vector<std::string> ids;
  absl::flat_hash_map<std::string, int> seen;
  for (const Line& line : Tokenise(text)) {
    if (line.tokens.size() != 1) {
      return LineError(source, line.number,
                       "expected one model id (no spaces) a line");
    }
    std::string id(line.tokens[0]);
    if (auto [it, inserted] = seen.emplace(id, line.number); !inserted) {
      return LineError(
          source, line.number,
          absl::StrCat("model '", id, "' is listed twice (first on line ",
                       it->second, ")"));
    }
    ids.push_back(std::move(id));
  }
  if (ids.empty())
    return absl::InvalidArgumentError(absl::StrCat(source, ": no model ids"));
  return ids;
}

absl::StatusOr<std::vector<std::string>> ReadModelListFile(
    const std::string& path) {
  absl::StatusOr<std::string> text = ReadWholeFile(path);
  if (!text.ok()) return text.status();
  return ParseModelList(*text, path);
}

absl::StatusOr<std::string> ReadWholeFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return absl::NotFoundError(absl::StrCat("cannot open ", path));
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) return absl::DataLossError(absl::StrCat("cannot read ", path));
  return ss.str();
}

}  // namespace radish::eval
