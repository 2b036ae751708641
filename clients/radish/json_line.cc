#include "clients/radish/json_line.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <string>

namespace radish::cli {
namespace {

// A scalar (or a key, as a string) as nlohmann-json writes it.
std::string Scalar(const Json& value) {
  return value.dump(-1, ' ', /*ensure_ascii=*/false,
                    Json::error_handler_t::replace);
}

void Append(const Json& value, std::string* out) {
  if (value.is_object()) {
    out->push_back('{');
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (it != value.begin()) out->append(", ");
      out->append(Scalar(Json(it.key())));
      out->append(": ");
      Append(it.value(), out);
    }
    out->push_back('}');
  } else if (value.is_array()) {
    out->push_back('[');
    for (auto it = value.begin(); it != value.end(); ++it) {
      if (it != value.begin()) out->append(", ");
      Append(*it, out);
    }
    out->push_back(']');
  } else {
    out->append(Scalar(value));
  }
}

}  // namespace

std::string JsonLine(const Json& value) {
  std::string out;
  Append(value, &out);
  return out;
}

double ShortestDouble(float v) {
  if (!std::isfinite(v)) return v;
  char buf[32];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf - 1, v);
  if (ec != std::errc()) return v;
  *end = '\0';
  return std::strtod(buf, nullptr);
}

}  // namespace radish::cli
