// Finds radish's thumbnails (render/thumbnail.h) in a screenshot of a page
// that shows them, for tests that check a page really draws its pictures:
// each thumbnail is one solid region of its light background and its bluish
// lit surface, and a drawn one has surface in it.
#ifndef RADISH_TESTS_TESTING_THUMBNAIL_CELLS_H_
#define RADISH_TESTS_TESTING_THUMBNAIL_CELLS_H_

#include <cstdint>
#include <vector>

#include "tests/testing/png_decode.h"

namespace radish::testing {

// The background of a thumbnail, within a few levels (browsers resample
// scaled images), and its lit surface.
bool IsThumbnailBackground(const uint8_t* rgb);
bool IsThumbnailSurface(const uint8_t* rgb);

struct ThumbnailCell {
  int top = 0, left = 0, rows = 0, columns = 0;  // the region's box
  int pixels = 0;                                // in the region
  int surface = 0;                               // of which lit surface
  // Mostly solid, with surface in it: a drawn thumbnail, not a stray
  // outline or a run of text.
  bool filled() const {
    return pixels > 0.9 * rows * columns && surface > 0.05 * rows * columns;
  }
};

// The connected regions (4-neighbours) of thumbnail pixels whose box is at
// least `min_side` pixels each way, in scan order of their first pixel.
std::vector<ThumbnailCell> FindThumbnailCells(const RgbImage& image,
                                              int min_side);

}  // namespace radish::testing

#endif  // RADISH_TESTS_TESTING_THUMBNAIL_CELLS_H_
