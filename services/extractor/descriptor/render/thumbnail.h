// A shaded thumbnail of a mesh, for people rather than descriptors: the mesh
// normalised into the unit ball (as Describe() does: its minimum enclosing
// ball), seen orthographically from a fixed 3/4 direction, flat Lambert
// shading with a key light, a headlight fill and ambient, both sides of every
// face lit alike (the normal is turned toward the camera), depth-tested,
// anti-aliased by supersampling, on a light background; RGB, square.
//
// Drawn with the CPU rasteriser whatever the worker's renderer, so the same
// mesh gives the same bytes on every machine. Stateless and thread-safe: each
// call has its own rasteriser and buffers. Memory: flat shading unshares the
// vertices, about 250 bytes a triangle while it draws (1.2 GB at the 5M-face
// limit), plus 4 * (size * supersample)^2 bytes of samples.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_THUMBNAIL_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_THUMBNAIL_H_

#include <cstdint>
#include <string>
#include <vector>

#include "absl/status/statusor.h"
#include "services/extractor/descriptor/mesh/mesh.h"
#include "services/extractor/descriptor/record/views.h"

namespace radish {

inline constexpr int kDefaultThumbnailSize = 256;
inline constexpr int kMinThumbnailSize = 16;
inline constexpr int kMaxThumbnailSize = 1024;

struct ThumbnailOptions {
  int size = kDefaultThumbnailSize;  // pixels per side
  // The camera: azimuth about +y from +z toward +x, elevation above the
  // x-z plane (y is up, as in most model files).
  double azimuth_deg = 35;
  double elevation_deg = 25;
  int supersample = 2;  // samples per pixel along each axis, 1..4
};

// The unit ball's image: a disc of this radius (times size / 2) centred in
// the picture, so the mesh never touches the border.
inline constexpr double kThumbnailBallOnScreen = 0.92;

// The thumbnail's colours, in [0, 1]: a surface of intensity i (ambient to 1)
// is i * kThumbnailSurface; nothing drawn is kThumbnailBackground.
inline constexpr float kThumbnailSurface[3] = {0.72f, 0.80f, 0.92f};
inline constexpr float kThumbnailBackground[3] = {0.965f, 0.965f, 0.97f};

struct ThumbnailImage {
  int size = 0;              // width = height
  std::vector<uint8_t> rgb;  // size * size * 3, row-major, row 0 at the top
};

// The camera of `options`, with views.h's conventions (lookAt toward the
// origin, up hint +y).
ViewCamera ThumbnailCamera(const ThumbnailOptions& options);

// Errors: InvalidArgumentError for a size outside [kMinThumbnailSize,
// kMaxThumbnailSize], a supersample outside 1..4, and for every mesh
// ValidateMesh refuses (no triangles, a missing vertex, NaN, all points the
// same, no area), with its message.
absl::StatusOr<ThumbnailImage> RenderThumbnail(Mesh mesh,
                                               const ThumbnailOptions& options);

// RenderThumbnail encoded as an RGB PNG.
absl::StatusOr<std::string> RenderThumbnailPng(Mesh mesh,
                                               const ThumbnailOptions& options);

}  // namespace radish

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_RENDER_THUMBNAIL_H_
