#include "tests/testing/shared_data.h"

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace radish::testing {

std::optional<std::string> ShapesDevDir() {
  std::filesystem::path dir;
  if (const char* env = std::getenv("RADISH_SHARED_DATA"); env && *env) {
    dir = std::filesystem::path(env) / "shapes-dev";
  } else {
    dir = std::filesystem::path(RADISH_SOURCE_DIR) / ".." / "shared" / "data" /
          "shapes-dev";
  }
  if (!std::filesystem::is_directory(dir / "meshes")) return std::nullopt;
  return std::filesystem::weakly_canonical(dir).string();
}

std::vector<std::string> ShapesDevModels(const std::string& dir) {
  std::ifstream in(dir + "/models.txt");
  std::vector<std::string> ids;
  for (std::string line; std::getline(in, line);)
    if (!line.empty()) ids.push_back(line);
  return ids;
}

std::string ReadFileOrDie(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    ADD_FAILURE() << "cannot open " << path;
    return {};
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

}  // namespace radish::testing
