#include "tests/testing/thumbnail_cells.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdlib>
#include <utility>

#include "services/extractor/descriptor/render/thumbnail.h"

namespace radish::testing {
namespace {

int Level(float v) { return static_cast<int>(std::lround(v * 255)); }

}  // namespace

bool IsThumbnailBackground(const uint8_t* p) {
  for (int k = 0; k < 3; ++k) {
    if (std::abs(p[k] - Level(kThumbnailBackground[k])) > 3) return false;
  }
  return true;
}

bool IsThumbnailSurface(const uint8_t* p) {
  // The surface colour times a light of at least 0.3 keeps blue 12 levels
  // or more above red (the colour is (0.72, 0.80, 0.92)).
  return p[2] >= p[0] + 12 && p[2] >= p[1] && !IsThumbnailBackground(p);
}

std::vector<ThumbnailCell> FindThumbnailCells(const RgbImage& image,
                                              int min_side) {
  const int w = image.width, h = image.height;
  std::vector<uint8_t> seen(static_cast<size_t>(w) * h, 0);
  auto inside = [&](int r, int c) {
    const uint8_t* p = image.At(r, c);
    return IsThumbnailBackground(p) || IsThumbnailSurface(p);
  };
  std::vector<ThumbnailCell> cells;
  std::vector<std::pair<int, int>> stack;
  for (int r0 = 0; r0 < h; ++r0) {
    for (int c0 = 0; c0 < w; ++c0) {
      if (seen[static_cast<size_t>(r0) * w + c0] || !inside(r0, c0)) continue;
      int top = r0, bottom = r0, left = c0, right = c0;
      ThumbnailCell cell;
      stack = {{r0, c0}};
      seen[static_cast<size_t>(r0) * w + c0] = 1;
      while (!stack.empty()) {
        const auto [r, c] = stack.back();
        stack.pop_back();
        ++cell.pixels;
        if (IsThumbnailSurface(image.At(r, c))) ++cell.surface;
        top = std::min(top, r), bottom = std::max(bottom, r);
        left = std::min(left, c), right = std::max(right, c);
        const std::array<std::pair<int, int>, 4> next = {
            {{r - 1, c}, {r + 1, c}, {r, c - 1}, {r, c + 1}}};
        for (const auto& [nr, nc] : next) {
          if (nr < 0 || nr >= h || nc < 0 || nc >= w) continue;
          const size_t i = static_cast<size_t>(nr) * w + nc;
          if (seen[i] || !inside(nr, nc)) continue;
          seen[i] = 1;
          stack.push_back({nr, nc});
        }
      }
      cell.top = top;
      cell.left = left;
      cell.rows = bottom - top + 1;
      cell.columns = right - left + 1;
      if (cell.rows >= min_side && cell.columns >= min_side) {
        cells.push_back(cell);
      }
    }
  }
  return cells;
}

}  // namespace radish::testing
