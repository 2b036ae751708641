// The terminal tables of `radish eval`: one line of metrics per result, the
// interpolated precision at the 20 recall levels, and the per-class table
// (class, size, NN, FT, ST, DCG) with every other result beside the first.
// Columns are aligned for any label and class name: names longer than
// kMaxNameWidth are cut and end in "...".
//
// Pure functions; the text ends with a newline.
#ifndef RADISH_CLIENTS_RADISH_EVAL_RESULTS_TABLE_H_
#define RADISH_CLIENTS_RADISH_EVAL_RESULTS_TABLE_H_

#include <string>
#include <vector>

#include "clients/radish/eval/results_json.h"

namespace radish::eval {

inline constexpr int kMaxNameWidth = 32;

// label NN FT ST E DCG AP queries models, a row per result, and a note for
// each result that skipped queries.
std::string FormatMetricsTable(const std::vector<Results>& results);

// "recall" and a row of precisions per result (one result: "precision"), in
// two halves of ten levels.
std::string FormatPrTable(const std::vector<Results>& results);

// The per-class table of results[0].per_class, classes in its order. With
// several results, each class has a row per result (labelled), so that the
// others stand beside the first; a class a result lacks shows "-".
std::string FormatPerClassTable(const std::vector<Results>& results);

}  // namespace radish::eval

#endif  // RADISH_CLIENTS_RADISH_EVAL_RESULTS_TABLE_H_
