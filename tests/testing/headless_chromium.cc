#include "tests/testing/headless_chromium.h"

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <system_error>
#include <vector>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_split.h"
#include "tests/testing/subprocess.h"

namespace radish::testing {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A fresh folder under the system's temporary one, removed on scope exit.
class TempFolder {
 public:
  TempFolder() {
    std::string pattern =
        (fs::temp_directory_path() / "radish_chromium_XXXXXX").string();
    if (mkdtemp(pattern.data()) != nullptr) path_ = pattern;
  }
  ~TempFolder() {
    std::error_code ec;
    if (!path_.empty()) fs::remove_all(path_, ec);
  }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

}  // namespace

std::optional<std::string> FindChromium() {
  if (const char* env = std::getenv("RADISH_CHROMIUM");
      env != nullptr && *env != '\0') {
    if (access(env, X_OK) == 0) return std::string(env);
    return std::nullopt;
  }
  const char* path = std::getenv("PATH");
  const std::string dirs = path != nullptr ? path : "/usr/bin:/bin";
  for (const char* name : {"chromium", "chromium-browser", "google-chrome"}) {
    for (absl::string_view dir : absl::StrSplit(dirs, ':', absl::SkipEmpty())) {
      const fs::path candidate = fs::path(std::string(dir)) / name;
      if (access(candidate.c_str(), X_OK) == 0) return candidate.string();
    }
  }
  return std::nullopt;
}

absl::StatusOr<std::string> ScreenshotPage(const std::string& chromium,
                                           const std::string& html_path,
                                           const ScreenshotOptions& options) {
  std::error_code ec;
  const fs::path page = fs::absolute(html_path, ec);
  if (ec || !fs::is_regular_file(page, ec)) {
    return absl::NotFoundError(absl::StrCat(html_path, ": no such page"));
  }
  if (access(chromium.c_str(), X_OK) != 0) {
    return absl::NotFoundError(absl::StrCat(chromium, ": no such browser"));
  }
  TempFolder temp;
  if (temp.path().empty()) {
    return absl::InternalError("cannot make a temporary folder");
  }
  const fs::path shot = temp.path() / "screenshot.png";
  const fs::path log = temp.path() / "chromium.log";
  // HOME and the XDG folders too: the browser writes there whatever the
  // profile folder says, and a CI user's may be read-only or missing.
  const std::string home = (temp.path() / "home").string();
  std::vector<std::string> argv = {
      "/usr/bin/env",
      "HOME=" + home,
      "XDG_CONFIG_HOME=" + home + "/.config",
      "XDG_CACHE_HOME=" + home + "/.cache",
      chromium,
      "--headless=new",
      "--no-sandbox",  // root (CI containers) has no sandbox
      "--disable-gpu",
      "--disable-dev-shm-usage",  // containers' /dev/shm is small
      "--no-first-run",
      "--disable-extensions",
      "--hide-scrollbars",
      "--force-device-scale-factor=1",
      absl::StrCat("--user-data-dir=", (temp.path() / "profile").string()),
      absl::StrCat("--window-size=", options.width, ",", options.height),
      absl::StrCat("--screenshot=", shot.string()),
      absl::StrCat("file://", page.string())};
  Subprocess browser(argv, log.string());
  const std::optional<int> code = browser.Wait(options.timeout);
  if (!code) {
    return absl::DeadlineExceededError(
        absl::StrCat("chromium took over ", options.timeout.count(),
                     " s to screenshot ", html_path));
  }
  if (!fs::is_regular_file(shot, ec) || fs::file_size(shot, ec) == 0) {
    return absl::InternalError(
        absl::StrCat("chromium (exit ", *code, ") wrote no screenshot of ",
                     html_path, "; its log:\n", ReadAll(log)));
  }
  return ReadAll(shot);
}

}  // namespace radish::testing
