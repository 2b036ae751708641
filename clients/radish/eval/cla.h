// The Princeton Shape Benchmark class file (.cla) and the models list
// (spec §4).
//
// A .cla file is
//
//   PSB 1
//   numClasses numModels
//
//   className parentName count      (one block per class; parent "0" = root)
//   modelId                         (count lines)
//   ...
//
// Blank lines are allowed anywhere; tokens on a line are separated by spaces
// or tabs; a trailing '\r' is ignored. A class may have zero models (a parent
// class in a hierarchy). Parsing checks that the header, the number of classes
// and the sum of the counts agree, that no class name and no model id occurs
// twice, and reports the first problem with its line number.
//
// Plain values, no I/O state: safe to share between threads once built.
#ifndef RADISH_CLIENTS_RADISH_EVAL_CLA_H_
#define RADISH_CLIENTS_RADISH_EVAL_CLA_H_

#include <optional>
#include <string>
#include <vector>

#include "absl/container/flat_hash_map.h"
#include "absl/status/statusor.h"
#include "absl/strings/string_view.h"

namespace radish::eval {

struct ModelClass {
  std::string name;
  std::string parent;               // "0" for a top-level class
  std::vector<std::string> models;  // in file order
};

class Classification {
 public:
  Classification() = default;
  // Builds the id -> class lookup; fails on a duplicate class name or model id.
  static absl::StatusOr<Classification> FromClasses(
      std::vector<ModelClass> classes);

  const std::vector<ModelClass>& classes() const { return classes_; }
  // Every model id in file order (class by class): the default matrix order.
  std::vector<std::string> ModelsInOrder() const;
  size_t model_count() const { return class_of_.size(); }
  // Index into classes() of the model's class, or nullopt for an unknown id.
  std::optional<int> ClassOf(absl::string_view model_id) const;

 private:
  std::vector<ModelClass> classes_;
  absl::flat_hash_map<std::string, int> class_of_;
};

// Parses .cla text; `source` names it in error messages (a file name).
absl::StatusOr<Classification> ParseCla(
    absl::string_view text, absl::string_view source = "class file");
absl::StatusOr<Classification> ReadClaFile(const std::string& path);

// Writes `c` in the .cla format above (the inverse of ParseCla).
std::string FormatCla(const Classification& c);

// A models list: one id a line; blank lines and surrounding spaces ignored.
// Fails on a duplicate id (with both line numbers) or an id containing spaces.
absl::StatusOr<std::vector<std::string>> ParseModelList(
    absl::string_view text, absl::string_view source = "models list");
absl::StatusOr<std::vector<std::string>> ReadModelListFile(
    const std::string& path);

// Reads a whole file, or NotFoundError / a message naming the path.
absl::StatusOr<std::string> ReadWholeFile(const std::string& path);

}  // namespace radish::eval

#endif  // RADISH_CLIENTS_RADISH_EVAL_CLA_H_
