// Screenshots of local HTML pages with headless Chromium, for tests that check
// what a page the CLI writes looks like (its images really render). Debian's
// `chromium` package (deploy/setup.sh); tests skip where it is missing:
// RADISH_REQUIRE_CHROMIUM(var).
//
// Each screenshot runs one browser with a profile, HOME and caches of its
// own in a fresh temporary folder (removed afterwards), as root too
// (--no-sandbox), with no GPU and a device scale of 1, so a CSS pixel is a
// screenshot pixel. Thread-compatible: browsers share nothing.
#ifndef RADISH_TESTS_TESTING_HEADLESS_CHROMIUM_H_
#define RADISH_TESTS_TESTING_HEADLESS_CHROMIUM_H_

#include <chrono>
#include <optional>
#include <string>

#include "absl/status/statusor.h"
#include "gtest/gtest.h"

namespace radish::testing {

// The browser: $RADISH_CHROMIUM when set, else the first of chromium,
// chromium-browser, google-chrome on $PATH; nullopt when none is there.
std::optional<std::string> FindChromium();

struct ScreenshotOptions {
  int width = 1280;  // the window, CSS pixels; the screenshot's size
  int height = 1024;
  std::chrono::seconds timeout{90};  // the browser is killed after this
};

// A PNG of `html_path` (a local file) as headless Chromium draws it in a
// window of options' size: the top of the page, not the whole of a longer
// one. Errors: NotFoundError for a missing page or browser, DeadlineExceeded
// when the browser outlives the timeout, InternalError with the browser's
// log when it writes no screenshot.
absl::StatusOr<std::string> ScreenshotPage(
    const std::string& chromium, const std::string& html_path,
    const ScreenshotOptions& options = {});

}  // namespace radish::testing

#define RADISH_REQUIRE_CHROMIUM(var)                                    \
  auto var##_opt = ::radish::testing::FindChromium();                   \
  if (!var##_opt) {                                                     \
    GTEST_SKIP() << "headless Chromium not found (chromium on PATH or " \
                    "RADISH_CHROMIUM; deploy/setup.sh installs it); "   \
                    "skipping";                                         \
  }                                                                     \
  const std::string var = *var##_opt

#endif  // RADISH_TESTS_TESTING_HEADLESS_CHROMIUM_H_
