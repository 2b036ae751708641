#include "services/extractor/descriptor/render/thumbnail.h"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <numbers>
#include <span>
#include <utility>

#include "absl/status/status.h"
#include "absl/strings/str_cat.h"
#include "services/extractor/descriptor/geometry/min_enclosing_ball.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/render/cpu_rasterizer.h"
#include "services/extractor/descriptor/render/png_encode.h"

namespace radish {
namespace {

// Light, as weights of the surface colour. The rasteriser's background is
// 0, so every drawn surface stays at kAmbient or above to be told from it.
constexpr double kAmbient = 0.35;
constexpr double kKey = 0.50;        // from the upper left, in front
constexpr double kHeadlight = 0.20;  // from the camera: no face is black

// The key light in camera coordinates (right, up, toward the camera).
constexpr double kKeyRight = -0.45, kKeyUp = 0.75, kKeyToward = 0.5;

double Radians(double degrees) { return degrees * std::numbers::pi / 180.0; }

// Normalises in place as Describe() does: the minimum enclosing ball of the
// referenced vertices to the unit ball (here scaled by kThumbnailBallOnScreen).
absl::Status NormaliseForThumbnail(Mesh& mesh) {
  if (absl::Status s = ValidateMesh(mesh, MeshLimits{}); !s.ok()) return s;
  std::vector<Vec3> points;
  const std::vector<uint32_t> used = ReferencedVertices(mesh);
  points.reserve(used.size());
  for (uint32_t i : used) points.push_back(mesh.vertices[i]);
  const Ball ball = MinEnclosingBall(points);
  // ValidateMesh refused a zero radius, so the scale is finite.
  TranslateAndScale(ball.center, kThumbnailBallOnScreen / ball.radius, mesh);
  return absl::OkStatus();
}

// One vertex triple per triangle, each carrying its face's light: the
// rasteriser interpolates per vertex, and flat shading needs the vertices
// unshared.
void ShadeFlat(const Mesh& mesh, const ViewCamera& camera, Mesh* soup,
               std::vector<float>* light) {
  const Vec3 key = Normalized(kKeyRight * camera.right + kKeyUp * camera.up +
                              kKeyToward * camera.toward_camera);
  soup->vertices.clear();
  soup->triangles.clear();
  light->clear();
  soup->vertices.reserve(3 * mesh.triangles.size());
  soup->triangles.reserve(mesh.triangles.size());
  light->reserve(3 * mesh.triangles.size());
  for (const Triangle& t : mesh.triangles) {
    const Vec3& a = mesh.vertices[t[0]];
    const Vec3& b = mesh.vertices[t[1]];
    const Vec3& c = mesh.vertices[t[2]];
    Vec3 n = Cross(b - a, c - a);
    const double length = Norm(n);
    if (!(length > 0)) continue;  // no area: nothing to draw
    n = (1.0 / length) * n;
    // Two-sided: whichever way the file winds a face, its visible side is lit.
    const double toward = Dot(n, camera.toward_camera);
    if (toward < 0) n = -1.0 * n;
    const double i = kAmbient + kKey * std::max(0.0, Dot(n, key)) +
                     kHeadlight * std::abs(toward);
    const uint32_t first = static_cast<uint32_t>(soup->vertices.size());
    soup->vertices.insert(soup->vertices.end(), {a, b, c});
    soup->triangles.push_back({first, first + 1, first + 2});
    light->insert(light->end(), 3, static_cast<float>(std::min(i, 1.0)));
  }
}

uint8_t ToByte(double v) {
  return static_cast<uint8_t>(std::lround(std::clamp(v, 0.0, 1.0) * 255.0));
}

// Box-filters the supersampled light image into RGB: each sample is the
// surface colour times its light, or the background where nothing was drawn.
std::vector<uint8_t> Resolve(std::span<const float> samples, int size, int ss) {
  const int wide = size * ss;
  std::vector<uint8_t> rgb(static_cast<size_t>(size) * size * 3);
  const double per_pixel = 1.0 / (ss * ss);
  for (int r = 0; r < size; ++r) {
    for (int c = 0; c < size; ++c) {
      double sum[3] = {0, 0, 0};
      for (int dr = 0; dr < ss; ++dr) {
        const float* row =
            samples.data() + static_cast<size_t>(r * ss + dr) * wide + c * ss;
        for (int dc = 0; dc < ss; ++dc) {
          const float light = row[dc];
          for (int k = 0; k < 3; ++k) {
            sum[k] += light > 0 ? light * kThumbnailSurface[k]
                                : kThumbnailBackground[k];
          }
        }
      }
      uint8_t* out = rgb.data() + (static_cast<size_t>(r) * size + c) * 3;
      for (int k = 0; k < 3; ++k) out[k] = ToByte(sum[k] * per_pixel);
    }
  }
  return rgb;
}

}  // namespace

ViewCamera ThumbnailCamera(const ThumbnailOptions& options) {
  const double az = Radians(options.azimuth_deg);
  const double el = Radians(options.elevation_deg);
  ViewCamera camera;
  camera.direction = {std::cos(el) * std::sin(az), std::sin(el),
                      std::cos(el) * std::cos(az)};
  camera.toward_camera = Normalized(camera.direction);
  // At the poles the up hint is parallel to the view: use -z as views.h does.
  const Vec3 hint = std::abs(camera.toward_camera.y) > 0.999999
                        ? Vec3{0, 0, camera.toward_camera.y > 0 ? -1.0 : 1.0}
                        : Vec3{0, 1, 0};
  camera.right = Normalized(Cross(hint, camera.toward_camera));
  camera.up = Cross(camera.toward_camera, camera.right);
  return camera;
}

absl::StatusOr<ThumbnailImage> RenderThumbnail(
    Mesh mesh, const ThumbnailOptions& options) {
  if (options.size < kMinThumbnailSize || options.size > kMaxThumbnailSize) {
    return absl::InvalidArgumentError(
        absl::StrCat("thumbnail size must be in [", kMinThumbnailSize, ", ",
                     kMaxThumbnailSize, "], got ", options.size));
  }
  if (options.supersample < 1 || options.supersample > 4) {
    return absl::InvalidArgumentError(
        absl::StrCat("thumbnail supersampling must be in [1, 4], got ",
                     options.supersample));
  }
  if (absl::Status s = NormaliseForThumbnail(mesh); !s.ok()) return s;
  const ViewCamera camera = ThumbnailCamera(options);
  Mesh soup;
  std::vector<float> light;
  ShadeFlat(mesh, camera, &soup, &light);
  mesh = Mesh();  // only the soup is needed from here

  const int wide = options.size * options.supersample;
  CpuRasterizer rasterizer;
  std::vector<float> samples;
  if (absl::Status s = rasterizer.Render(
          soup, light, wide, std::span<const ViewCamera>(&camera, 1), &samples);
      !s.ok()) {
    return s;
  }
  ThumbnailImage image;
  image.size = options.size;
  image.rgb = Resolve(samples, options.size, options.supersample);
  return image;
}

absl::StatusOr<std::string> RenderThumbnailPng(
    Mesh mesh, const ThumbnailOptions& options) {
  absl::StatusOr<ThumbnailImage> image =
      RenderThumbnail(std::move(mesh), options);
  if (!image.ok()) return image.status();
  return EncodeRgbPng(image->rgb, image->size);
}

}  // namespace radish
