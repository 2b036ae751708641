#include "services/extractor/descriptor/render/cpu_rasterizer.h"

#if defined(__SSE2__)
#include <immintrin.h>
#endif

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <limits>
#include <span>
#include <utility>

#include "services/extractor/descriptor/render/render_inputs.h"

namespace radish {
namespace {

using PixelLoop = CpuRasterizer::PixelLoop;

// llvmpipe's sub-pixel precision (FIXED_ORDER): window coordinates are
// snapped to 1/256 pixel before coverage is decided.
constexpr int kSubpixelBits = 8;
constexpr int32_t kSubpixelOne = 1 << kSubpixelBits;
// Bounds the snapped coordinates (2^15 pixels) so that edge products fit in
// 64 bits with room to spare. Only a vertex far outside the view reaches it.
constexpr float kMaxFixed = static_cast<float>(1 << 23);
constexpr int kMaxWidth = 1 << 14;

int32_t Snap(float window) {
  float v = window * static_cast<float>(kSubpixelOne);
  if (!(v >= -kMaxFixed)) v = -kMaxFixed;  // also NaN
  if (v > kMaxFixed) v = kMaxFixed;
    // Round to nearest even, like llvmpipe; then relative to the pixel centre
    // grid, where centre c is at c * kSubpixelOne.
#if defined(__SSE2__)
  const int32_t fixed = _mm_cvtss_si32(_mm_set_ss(v));  // no libm call
#else
  const int32_t fixed = static_cast<int32_t>(std::lrint(v));
#endif
  return fixed - kSubpixelOne / 2;
}

// Edge a->b of a triangle whose interior has E > 0, evaluated at pixel
// centres (c, r), i.e. at (c, r) * kSubpixelOne in fixed point:
//   E = (bx - ax) (py - ay) - (by - ay) (px - ax) - bias.
// bias is 0 where ties (a centre exactly on the edge) go to this triangle and
// 1 elsewhere, so that inside <=> E >= 0 for every edge. Ties go to the
// triangle on the edge's right in the image (interior at larger x) or, for
// an edge along a row, to the one below it (interior at larger y): the
// top-left rule in image coordinates, which is what llvmpipe does in the EGL
// renderer's framebuffer (GL's window y is our row index there).
struct Edge {
  int64_t value;  // at (c0, r0), the triangle's first pixel centre
  int64_t dx;     // per column: -(by - ay) * kSubpixelOne
  int64_t dy;     // per row: (bx - ax) * kSubpixelOne
};

Edge MakeEdge(int32_t ax, int32_t ay, int32_t bx, int32_t by, int c0, int r0) {
  const int64_t ex = static_cast<int64_t>(bx) - ax;
  const int64_t ey = static_cast<int64_t>(by) - ay;
  const bool inclusive = -ey > 0 || (ey == 0 && ex > 0);
  const int64_t px = static_cast<int64_t>(c0) * kSubpixelOne;
  const int64_t py = static_cast<int64_t>(r0) * kSubpixelOne;
  return Edge{ex * (py - ay) - ey * (px - ax) - (inclusive ? 0 : 1),
              -ey * kSubpixelOne, ex * kSubpixelOne};
}

// What a triangle needs to fill its pixels: the pixel box, the edges and the
// gray and depth planes, gray(c, r) = g + dgdx (c - c0) + dgdy (r - r0).
// A pixel centre may lie up to 1/512 pixel outside the unsnapped triangle, so
// on a sliver the plane can overshoot wildly (GL's does too); gray is clamped
// to the vertices' range.
struct Setup {
  int c0, c1, r0, r1;
  Edge edge[3];
  float g, dgdx, dgdy;
  float z, dzdx, dzdy;
  float g_min, g_max;  // the vertices' range, within [0, 1]
};

// One row's gray and depth at column c0. Float is enough: dgdy * dr is the
// change across the triangle's box, no larger than the values themselves.
struct RowStart {
  float g, z;
};

RowStart RowAt(const Setup& s, int r) {
  const float dr = static_cast<float>(r - s.r0);
  return {s.g + s.dgdy * dr, s.z + s.dzdy * dr};
}

// The reference loop: exact 64-bit edges, one pixel at a time.
void FillScalar(const Setup& s, int width, float* image, float* depth) {
  const float dgdx = s.dgdx;
  const float dzdx = s.dzdx;
  int64_t row0 = s.edge[0].value, row1 = s.edge[1].value,
          row2 = s.edge[2].value;
  for (int r = s.r0; r <= s.r1; ++r) {
    const RowStart start = RowAt(s, r);
    float* image_row = image + static_cast<size_t>(r) * width;
    float* depth_row = depth + static_cast<size_t>(r) * width;
    int64_t e0 = row0, e1 = row1, e2 = row2;
    bool entered = false;
    for (int c = s.c0; c <= s.c1; ++c) {
      if ((e0 | e1 | e2) >= 0) {
        entered = true;
        const float k = static_cast<float>(c - s.c0);
        const float z = start.z + dzdx * k;
        if (z < depth_row[c]) {
          depth_row[c] = z;
          image_row[c] =
              std::min(std::max(start.g + dgdx * k, s.g_min), s.g_max);
        }
      } else if (entered) {
        break;  // a row meets a triangle in one run of pixels
      }
      e0 += s.edge[0].dx;
      e1 += s.edge[1].dx;
      e2 += s.edge[2].dx;
    }
    row0 += s.edge[0].dy;
    row1 += s.edge[1].dy;
    row2 += s.edge[2].dy;
  }
}

#if defined(__SSE2__)
// FillSse2 keeps edge values divided by kSubpixelOne in 32 bits: with
// E = kSubpixelOne * (A c + B r) + C, E >= 0 <=> A c + B r + floor(C /
// kSubpixelOne) >= 0, since A c + B r is an integer. For a mesh spanning n
// pixels, the edge components |A|, |B| <= 256 n (in 1/256 pixel), so over a
// triangle's box (and the 7 columns either side where its groups may start or
// end, FillAvx2's 8-wide ones) the values stay below
// 2 * 256 n^2 + 256 n (n + 8) < 2^31 for n <= kMaxSimdSpan.
constexpr int64_t kMaxSimdSpan = 1280;

// The edges as the SIMD loops keep them: edge i is inside at column
// first + k of the current row where f[i] + a[i] k >= 0; f[i] steps by b[i]
// a row.
struct SimdEdges {
  int32_t a[3], b[3], f[3];
  double inv_a[3];
};

SimdEdges MakeSimdEdges(const Setup& s, int first) {
  SimdEdges e;
  for (int i = 0; i < 3; ++i) {
    e.a[i] = static_cast<int32_t>(s.edge[i].dx >> kSubpixelBits);
    e.b[i] = static_cast<int32_t>(s.edge[i].dy >> kSubpixelBits);
    e.f[i] = static_cast<int32_t>(s.edge[i].value >> kSubpixelBits) +
             e.a[i] * (first - s.c0);
    e.inv_a[i] = e.a[i] != 0 ? 1.0 / e.a[i] : 0;
  }
  return e;
}

// Narrows columns first + [*lo, *hi] to a superset of the current row's run
// (exact tests follow); *lo > *hi where the row has none.
[[gnu::always_inline]] inline void BoundRun(const SimdEdges& e, int* lo,
                                            int* hi) {
  for (int i = 0; i < 3; ++i) {
    if (e.a[i] > 0) {
      // k >= -f / a; truncating rounds down, which only adds columns.
      if (e.f[i] < 0) {
        *lo = std::max(*lo, static_cast<int>(-e.f[i] * e.inv_a[i]));
      }
    } else if (e.a[i] < 0) {
      // k <= f / -a; one more column covers rounding.
      *hi = e.f[i] < 0
                ? -1
                : std::min(*hi, static_cast<int>(e.f[i] * -e.inv_a[i]) + 1);
    } else if (e.f[i] < 0) {
      *hi = -1;
    }
  }
}

__m128 Select(__m128 mask, __m128 a, __m128 b) {
  return _mm_or_ps(_mm_and_ps(mask, a), _mm_andnot_ps(mask, b));
}

// {0, a, 2a, 3a}: SSE2 has no 32-bit multiply.
__m128i Ramp(int32_t a) {
  const __m128i x = _mm_set1_epi32(a);
  return _mm_add_epi32(
      _mm_add_epi32(_mm_slli_si128(x, 4), _mm_slli_si128(x, 8)),
      _mm_slli_si128(x, 12));
}

// What FillSse2 also draws for the opposite view: its setup (planes and box
// from its own vertices) and buffers, in its own, mirrored, columns.
struct BackTarget {
  const Setup* s;
  float* image;
  float* depth;
};

// FillScalar four pixels at a time, in groups aligned to multiples of 4
// columns: a load then never straddles an earlier triangle's store, which
// would stall store forwarding. Requires width % 4 == 0 (a group never
// crosses a row) and a mesh within kMaxSimdSpan.
//
// kWithBack: also draws the triangle into the opposite view `back`, whose
// coverage is this one mirrored (the caller has checked it is). Columns
// [g, g + 3] here are [width - 4 - g, width - 1 - g] there, lanes reversed;
// depth and gray come from the back view's own planes, so its pixels are
// those it gets drawn alone.
template <bool kWithBack>
void FillSse2(const Setup& s, int width, float* image, float* depth,
              const BackTarget& back) {
  const int first = s.c0 & ~3;  // the first group's column, in [c0 - 3, c0]
  // Per edge: the value at column `first` of the current row (scalar, for the
  // row's run, and as 4 lanes), and its steps.
  SimdEdges edges = MakeSimdEdges(s, first);
  const int32_t* a = edges.a;
  const int32_t* b = edges.b;
  int32_t* f = edges.f;
  __m128i ramp[3], col_step[3], row_e[3], row_step[3];
  for (int i = 0; i < 3; ++i) {
    ramp[i] = Ramp(a[i]);
    col_step[i] = _mm_set1_epi32(4 * a[i]);
    row_e[i] = _mm_add_epi32(_mm_set1_epi32(f[i]), ramp[i]);
    row_step[i] = _mm_set1_epi32(b[i]);
  }
  // Long thin triangles have wide boxes but short runs: find each row's run
  // first, rather than test every group of the box.
  const bool find_runs = s.c1 - first >= 12;
  const __m128 lane_k = _mm_setr_ps(0, 1, 2, 3);
  const __m128 four = _mm_set1_ps(4);
  const __m128 dgdx = _mm_set1_ps(s.dgdx);
  const __m128 dzdx = _mm_set1_ps(s.dzdx);
  const __m128 g_min = _mm_set1_ps(s.g_min);
  const __m128 g_max = _mm_set1_ps(s.g_max);
  const Setup& back_setup = kWithBack ? *back.s : s;
  const __m128 back_dgdx = _mm_set1_ps(back_setup.dgdx);
  const __m128 back_dzdx = _mm_set1_ps(back_setup.dzdx);
  const __m128 back_g_min = _mm_set1_ps(back_setup.g_min);
  const __m128 back_g_max = _mm_set1_ps(back_setup.g_max);
  for (int r = s.r0; r <= s.r1; ++r) {
    // Columns first + [lo, hi] hold the row's run (a superset: exact tests
    // follow). Edge i is inside where f + a k >= 0.
    int lo = 0, hi = s.c1 - first;
    if (find_runs) BoundRun(edges, &lo, &hi);
    if (lo <= hi) {
      lo &= ~3;  // keep groups aligned
      const RowStart start = RowAt(s, r);
      const __m128 g_row = _mm_set1_ps(start.g);
      const __m128 z_row = _mm_set1_ps(start.z);
      float* image_row = image + static_cast<size_t>(r) * width + first;
      float* depth_row = depth + static_cast<size_t>(r) * width + first;
      __m128i e0 = row_e[0], e1 = row_e[1], e2 = row_e[2];
      if (lo > 0) {
        e0 = _mm_add_epi32(_mm_set1_epi32(f[0] + a[0] * lo), ramp[0]);
        e1 = _mm_add_epi32(_mm_set1_epi32(f[1] + a[1] * lo), ramp[1]);
        e2 = _mm_add_epi32(_mm_set1_epi32(f[2] + a[2] * lo), ramp[2]);
      }
      // k counts columns from c0, the planes' origin.
      __m128 k = _mm_add_ps(_mm_set1_ps(static_cast<float>(first + lo - s.c0)),
                            lane_k);
      // The back view's row, and its k from its own origin back_setup.c0.
      float* back_image_row = nullptr;
      float* back_depth_row = nullptr;
      __m128 back_g_row = g_row, back_z_row = z_row, back_k = k;
      if constexpr (kWithBack) {
        const RowStart back_start = RowAt(back_setup, r);
        back_g_row = _mm_set1_ps(back_start.g);
        back_z_row = _mm_set1_ps(back_start.z);
        back_image_row = back.image + static_cast<size_t>(r) * width;
        back_depth_row = back.depth + static_cast<size_t>(r) * width;
        back_k = _mm_add_ps(_mm_set1_ps(static_cast<float>(
                                width - 4 - (first + lo) - back_setup.c0)),
                            lane_k);
      }
      for (int c = lo; c <= hi; c += 4) {
        // All ones in a lane where some edge is negative. No branches on it,
        // as in FillAvx2.
        const __m128 outside = _mm_castsi128_ps(
            _mm_srai_epi32(_mm_or_si128(_mm_or_si128(e0, e1), e2), 31));
        const __m128 z = _mm_add_ps(z_row, _mm_mul_ps(dzdx, k));
        const __m128 old_z = _mm_loadu_ps(depth_row + c);
        const __m128 pass = _mm_andnot_ps(outside, _mm_cmplt_ps(z, old_z));
        const __m128 g = _mm_min_ps(
            _mm_max_ps(_mm_add_ps(g_row, _mm_mul_ps(dgdx, k)), g_min), g_max);
        _mm_storeu_ps(depth_row + c, Select(pass, z, old_z));
        _mm_storeu_ps(image_row + c,
                      Select(pass, g, _mm_loadu_ps(image_row + c)));
        if constexpr (kWithBack) {
          const __m128 back_outside =
              _mm_shuffle_ps(outside, outside, _MM_SHUFFLE(0, 1, 2, 3));
          const int at = width - 4 - (first + c);
          const __m128 back_z =
              _mm_add_ps(back_z_row, _mm_mul_ps(back_dzdx, back_k));
          const __m128 old_back_z = _mm_loadu_ps(back_depth_row + at);
          const __m128 back_pass =
              _mm_andnot_ps(back_outside, _mm_cmplt_ps(back_z, old_back_z));
          const __m128 back_g = _mm_min_ps(
              _mm_max_ps(_mm_add_ps(back_g_row, _mm_mul_ps(back_dgdx, back_k)),
                         back_g_min),
              back_g_max);
          _mm_storeu_ps(back_depth_row + at,
                        Select(back_pass, back_z, old_back_z));
          _mm_storeu_ps(
              back_image_row + at,
              Select(back_pass, back_g, _mm_loadu_ps(back_image_row + at)));
        }
        if constexpr (kWithBack) back_k = _mm_sub_ps(back_k, four);
        e0 = _mm_add_epi32(e0, col_step[0]);
        e1 = _mm_add_epi32(e1, col_step[1]);
        e2 = _mm_add_epi32(e2, col_step[2]);
        k = _mm_add_ps(k, four);
      }
    }
    for (int i = 0; i < 3; ++i) {
      f[i] += b[i];
      row_e[i] = _mm_add_epi32(row_e[i], row_step[i]);
    }
  }
}

// FillSse2 eight pixels at a time, in groups aligned to multiples of 8
// columns; the back view's groups are then aligned too. Requires AVX2,
// width % 8 == 0 and a mesh within kMaxSimdSpan. Each pixel gets the same
// float operations in the same order as in FillSse2 (target avx2 alone brings
// no FMA to fuse a product into a sum), so the same value.
template <bool kWithBack>
__attribute__((target("avx2"))) void FillAvx2(const Setup& s, int width,
                                              float* image, float* depth,
                                              const BackTarget& back) {
  const int first = s.c0 & ~7;  // the first group's column, in [c0 - 7, c0]
  SimdEdges edges = MakeSimdEdges(s, first);
  const __m256i lanes = _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7);
  // Per edge: its 8 lanes at column `first` of the current row, and steps.
  __m256i row_e[3], col_step[3], row_step[3];
  for (int i = 0; i < 3; ++i) {
    row_e[i] = _mm256_add_epi32(
        _mm256_set1_epi32(edges.f[i]),
        _mm256_mullo_epi32(_mm256_set1_epi32(edges.a[i]), lanes));
    col_step[i] = _mm256_set1_epi32(8 * edges.a[i]);
    row_step[i] = _mm256_set1_epi32(edges.b[i]);
  }
  const bool find_runs = s.c1 - first >= 16;
  const __m256i reverse = _mm256_setr_epi32(7, 6, 5, 4, 3, 2, 1, 0);
  const __m256 lane_k = _mm256_setr_ps(0, 1, 2, 3, 4, 5, 6, 7);
  // k at column `first`, here and in the back view (exact small integers).
  const __m256 first_k =
      _mm256_add_ps(_mm256_set1_ps(static_cast<float>(first - s.c0)), lane_k);
  const __m256 eight = _mm256_set1_ps(8);
  const __m256 dgdx = _mm256_set1_ps(s.dgdx);
  const __m256 dzdx = _mm256_set1_ps(s.dzdx);
  const __m256 g_min = _mm256_set1_ps(s.g_min);
  const __m256 g_max = _mm256_set1_ps(s.g_max);
  const Setup& back_setup = kWithBack ? *back.s : s;
  const __m256 back_first_k = _mm256_add_ps(
      _mm256_set1_ps(static_cast<float>(width - 8 - first - back_setup.c0)),
      lane_k);
  const __m256 back_dgdx = _mm256_set1_ps(back_setup.dgdx);
  const __m256 back_dzdx = _mm256_set1_ps(back_setup.dzdx);
  const __m256 back_g_min = _mm256_set1_ps(back_setup.g_min);
  const __m256 back_g_max = _mm256_set1_ps(back_setup.g_max);
  for (int r = s.r0; r <= s.r1; ++r) {
    int lo = 0, hi = s.c1 - first;
    if (find_runs) BoundRun(edges, &lo, &hi);
    if (lo <= hi) {
      lo &= ~7;  // keep groups aligned
      const RowStart start = RowAt(s, r);
      const __m256 g_row = _mm256_set1_ps(start.g);
      const __m256 z_row = _mm256_set1_ps(start.z);
      float* image_row = image + static_cast<size_t>(r) * width + first;
      float* depth_row = depth + static_cast<size_t>(r) * width + first;
      __m256i e0 = row_e[0], e1 = row_e[1], e2 = row_e[2];
      __m256 k = first_k, back_k = back_first_k;
      if (lo > 0) {
        e0 = _mm256_add_epi32(e0, _mm256_set1_epi32(edges.a[0] * lo));
        e1 = _mm256_add_epi32(e1, _mm256_set1_epi32(edges.a[1] * lo));
        e2 = _mm256_add_epi32(e2, _mm256_set1_epi32(edges.a[2] * lo));
        const __m256 skipped = _mm256_set1_ps(static_cast<float>(lo));
        k = _mm256_add_ps(k, skipped);
        if constexpr (kWithBack) back_k = _mm256_sub_ps(back_k, skipped);
      }
      float* back_image_row = nullptr;
      float* back_depth_row = nullptr;
      __m256 back_g_row = g_row, back_z_row = z_row;
      if constexpr (kWithBack) {
        const RowStart back_start = RowAt(back_setup, r);
        back_g_row = _mm256_set1_ps(back_start.g);
        back_z_row = _mm256_set1_ps(back_start.z);
        back_image_row = back.image + static_cast<size_t>(r) * width;
        back_depth_row = back.depth + static_cast<size_t>(r) * width;
      }
      for (int c = lo; c <= hi; c += 8) {
        // Without branches: which lanes pass varies from group to group, so
        // a branch on it would be mispredicted often, and rewriting a pixel
        // with its own value changes nothing.
        const __m256 outside = _mm256_castsi256_ps(_mm256_srai_epi32(
            _mm256_or_si256(_mm256_or_si256(e0, e1), e2), 31));
        const __m256 z = _mm256_add_ps(z_row, _mm256_mul_ps(dzdx, k));
        const __m256 old_z = _mm256_loadu_ps(depth_row + c);
        const __m256 pass =
            _mm256_andnot_ps(outside, _mm256_cmp_ps(z, old_z, _CMP_LT_OS));
        const __m256 g = _mm256_min_ps(
            _mm256_max_ps(_mm256_add_ps(g_row, _mm256_mul_ps(dgdx, k)), g_min),
            g_max);
        _mm256_storeu_ps(depth_row + c, _mm256_blendv_ps(old_z, z, pass));
        _mm256_storeu_ps(
            image_row + c,
            _mm256_blendv_ps(_mm256_loadu_ps(image_row + c), g, pass));
        if constexpr (kWithBack) {
          const __m256 back_outside =
              _mm256_permutevar8x32_ps(outside, reverse);
          const int at = width - 8 - (first + c);
          const __m256 back_z =
              _mm256_add_ps(back_z_row, _mm256_mul_ps(back_dzdx, back_k));
          const __m256 old_back_z = _mm256_loadu_ps(back_depth_row + at);
          const __m256 back_pass = _mm256_andnot_ps(
              back_outside, _mm256_cmp_ps(back_z, old_back_z, _CMP_LT_OS));
          const __m256 back_g = _mm256_min_ps(
              _mm256_max_ps(
                  _mm256_add_ps(back_g_row, _mm256_mul_ps(back_dgdx, back_k)),
                  back_g_min),
              back_g_max);
          _mm256_storeu_ps(back_depth_row + at,
                           _mm256_blendv_ps(old_back_z, back_z, back_pass));
          _mm256_storeu_ps(
              back_image_row + at,
              _mm256_blendv_ps(_mm256_loadu_ps(back_image_row + at), back_g,
                               back_pass));
        }
        if constexpr (kWithBack) back_k = _mm256_sub_ps(back_k, eight);
        e0 = _mm256_add_epi32(e0, col_step[0]);
        e1 = _mm256_add_epi32(e1, col_step[1]);
        e2 = _mm256_add_epi32(e2, col_step[2]);
        k = _mm256_add_ps(k, eight);
      }
    }
    for (int i = 0; i < 3; ++i) {
      edges.f[i] += edges.b[i];
      row_e[i] = _mm256_add_epi32(row_e[i], row_step[i]);
    }
  }
}

// Whether the CPU runs FillAvx2.
bool HasAvx2() { return __builtin_cpu_supports("avx2"); }
#endif

using raster_internal::Projected;

// Pixel centre c lies at c * kSubpixelOne: the centres in [lo, hi] are
// ceil(lo / one) .. floor(hi / one).
int FirstCentre(int32_t lo) { return (lo + kSubpixelOne - 1) >> kSubpixelBits; }
int LastCentre(int32_t hi) { return hi >> kSubpixelBits; }

// The snapped positions' extent in one view.
struct SnappedBox {
  int32_t min_x = std::numeric_limits<int32_t>::max();
  int32_t min_y = std::numeric_limits<int32_t>::max();
  int32_t max_x = std::numeric_limits<int32_t>::min();
  int32_t max_y = std::numeric_limits<int32_t>::min();
};

// Projects every vertex into `view` (out[i].gray is kept); returns the box.
SnappedBox Project(std::span<const float> positions, const ViewCamera& view,
                   int width, std::span<Projected> out) {
  // Float arithmetic as the vertex shader does it, so that the snapped
  // positions match the GL ones (in every case measured).
  const float rx = static_cast<float>(view.right.x);
  const float ry = static_cast<float>(view.right.y);
  const float rz = static_cast<float>(view.right.z);
  const float ux = static_cast<float>(view.up.x);
  const float uy = static_cast<float>(view.up.y);
  const float uz = static_cast<float>(view.up.z);
  const float tx = static_cast<float>(view.toward_camera.x);
  const float ty = static_cast<float>(view.toward_camera.y);
  const float tz = static_cast<float>(view.toward_camera.z);
  const float half = 0.5f * static_cast<float>(width);
  SnappedBox box;
  for (size_t i = 0; i < out.size(); ++i) {
    const float px = positions[3 * i + 0];
    const float py = positions[3 * i + 1];
    const float pz = positions[3 * i + 2];
    const float sx = px * rx + py * ry + pz * rz;
    const float sy = px * ux + py * uy + pz * uz;
    Projected& v = out[i];
    // Window y grows downwards: the EGL renderer's projection negates sy.
    v.x = sx * half + half;
    v.y = -sy * half + half;
    // GL's window depth, with its float rounding: clip z = -Dot(p, toward) / 2
    // then z * 0.5 + 0.5 (depth range [0, 1]).
    v.depth = (-0.5f * (px * tx + py * ty + pz * tz)) * 0.5f + 0.5f;
    v.fixed_x = Snap(v.x);
    v.fixed_y = Snap(v.y);
    box.min_x = std::min(box.min_x, v.fixed_x);
    box.max_x = std::max(box.max_x, v.fixed_x);
    box.min_y = std::min(box.min_y, v.fixed_y);
    box.max_y = std::max(box.max_y, v.fixed_y);
  }
  return box;
}

// GL's glClearDepth(1), over only the box: nothing outside it is drawn.
void ClearDepth(const SnappedBox& box, int width, float* depth) {
  const int last = width - 1;
  const int c0 = std::max(FirstCentre(box.min_x), 0);
  const int c1 = std::min(LastCentre(box.max_x), last);
  const int r0 = std::max(FirstCentre(box.min_y), 0);
  const int r1 = std::min(LastCentre(box.max_y), last);
  for (int r = r0; r <= r1; ++r) {
    float* row = depth + static_cast<size_t>(r) * width;
    std::fill(row + c0, row + c1 + 1, 1.0f);
  }
}

// The widest loop, up to `widest`, that can draw every triangle of a view
// with this box.
PixelLoop LoopFor(const SnappedBox& box, int width, PixelLoop widest) {
#if defined(__SSE2__)
  const int64_t span = (std::max<int64_t>(int64_t{box.max_x} - box.min_x,
                                          int64_t{box.max_y} - box.min_y) >>
                        kSubpixelBits) +
                       1;
  if (widest == PixelLoop::kScalar || width % 4 != 0 || span > kMaxSimdSpan) {
    return PixelLoop::kScalar;
  }
  return widest == PixelLoop::kAvx2 && width % 8 == 0 ? PixelLoop::kAvx2
                                                      : PixelLoop::kSse2;
#else
  (void)box;
  (void)width;
  (void)widest;
  return PixelLoop::kScalar;
#endif
}

// Orders the triangle's vertices so that its snapped area is positive and
// finds its pixel box; false when it covers no pixel centre.
bool Orient(const Projected*& v0, const Projected*& v1, const Projected*& v2,
            int last, Setup* s) {
  const int64_t area = (static_cast<int64_t>(v1->fixed_x) - v0->fixed_x) *
                           (static_cast<int64_t>(v2->fixed_y) - v0->fixed_y) -
                       (static_cast<int64_t>(v2->fixed_x) - v0->fixed_x) *
                           (static_cast<int64_t>(v1->fixed_y) - v0->fixed_y);
  if (area == 0) return false;  // GL draws nothing for a zero-area triangle
  if (area < 0) std::swap(v1, v2);
  s->c0 = std::max(
      FirstCentre(std::min({v0->fixed_x, v1->fixed_x, v2->fixed_x})), 0);
  s->c1 = std::min(
      LastCentre(std::max({v0->fixed_x, v1->fixed_x, v2->fixed_x})), last);
  s->r0 = std::max(
      FirstCentre(std::min({v0->fixed_y, v1->fixed_y, v2->fixed_y})), 0);
  s->r1 = std::min(
      LastCentre(std::max({v0->fixed_y, v1->fixed_y, v2->fixed_y})), last);
  return s->c0 <= s->c1 && s->r0 <= s->r1;  // else between pixel centres
}

void SetEdges(const Projected& v0, const Projected& v1, const Projected& v2,
              Setup* s) {
  s->edge[0] =
      MakeEdge(v1.fixed_x, v1.fixed_y, v2.fixed_x, v2.fixed_y, s->c0, s->r0);
  s->edge[1] =
      MakeEdge(v2.fixed_x, v2.fixed_y, v0.fixed_x, v0.fixed_y, s->c0, s->r0);
  s->edge[2] =
      MakeEdge(v0.fixed_x, v0.fixed_y, v1.fixed_x, v1.fixed_y, s->c0, s->r0);
}

// The gray and depth planes, on the unsnapped positions as GL interpolates
// them; in double, so that only the final float rounding remains.
void SetPlanes(const Projected& v0, const Projected& v1, const Projected& v2,
               Setup* s) {
  constexpr double kInvOne = 1.0 / kSubpixelOne;
  const double wx0 = v0.x, wy0 = v0.y;
  double dx1 = v1.x - wx0, dy1 = v1.y - wy0;
  double dx2 = v2.x - wx0, dy2 = v2.y - wy0;
  double det = dx1 * dy2 - dx2 * dy1;
  if (det == 0) {
    // Collinear before snapping but not after: the snapped plane is finite.
    dx1 = (v1.fixed_x - v0.fixed_x) * kInvOne;
    dy1 = (v1.fixed_y - v0.fixed_y) * kInvOne;
    dx2 = (v2.fixed_x - v0.fixed_x) * kInvOne;
    dy2 = (v2.fixed_y - v0.fixed_y) * kInvOne;
    det = dx1 * dy2 - dx2 * dy1;
  }
  const double inv_det = 1.0 / det;
  const double g0 = v0.gray;
  const double dg1 = v1.gray - g0, dg2 = v2.gray - g0;
  const double z0 = v0.depth;
  const double dz1 = v1.depth - z0, dz2 = v2.depth - z0;
  const double dgdx = (dg1 * dy2 - dg2 * dy1) * inv_det;
  const double dgdy = (dg2 * dx1 - dg1 * dx2) * inv_det;
  const double dzdx = (dz1 * dy2 - dz2 * dy1) * inv_det;
  const double dzdy = (dz2 * dx1 - dz1 * dx2) * inv_det;
  // Pixel (c, r) has its centre at window (c + 0.5, r + 0.5).
  const double ox = s->c0 + 0.5 - wx0, oy = s->r0 + 0.5 - wy0;
  s->g = static_cast<float>(g0 + dgdx * ox + dgdy * oy);
  s->z = static_cast<float>(z0 + dzdx * ox + dzdy * oy);
  s->dgdx = static_cast<float>(dgdx);
  s->dgdy = static_cast<float>(dgdy);
  s->dzdx = static_cast<float>(dzdx);
  s->dzdy = static_cast<float>(dzdy);
  s->g_min = std::max(std::min({v0.gray, v1.gray, v2.gray}), 0.0f);
  s->g_max = std::min(std::max({v0.gray, v1.gray, v2.gray}), 1.0f);
}

// Orient, edges and planes: false when the triangle draws nothing.
bool SetUp(const Projected* v0, const Projected* v1, const Projected* v2,
           int last, Setup* s) {
  if (!Orient(v0, v1, v2, last, s)) return false;
  SetEdges(*v0, *v1, *v2, s);
  SetPlanes(*v0, *v1, *v2, s);
  return true;
}

#if defined(__SSE2__)
// FillAvx2 or FillSse2, as `loop` says.
template <bool kWithBack>
void FillSimd(const Setup& s, PixelLoop loop, int width, float* image,
              float* depth, const BackTarget& back) {
  if (loop == PixelLoop::kAvx2) {
    FillAvx2<kWithBack>(s, width, image, depth, back);
  } else {
    FillSse2<kWithBack>(s, width, image, depth, back);
  }
}
#endif

void Fill(const Setup& s, PixelLoop loop, int width, float* image,
          float* depth) {
#if defined(__SSE2__)
  if (loop != PixelLoop::kScalar) {
    return FillSimd<false>(s, loop, width, image, depth, {});
  }
#endif
  (void)loop;
  FillScalar(s, width, image, depth);
}

// Whether the top-left rule could decide a pixel centre differently in the
// mirrored view: it reverses the tie of every edge not along a row, which
// matters only where such an edge passes through a pixel centre, i.e. where
// its exact value at (c0, r0) is a multiple of kSubpixelOne (value is that
// less a bias of 0 or 1).
bool MirrorMayBreakTies(const Setup& s) {
  for (const Edge& e : s.edge) {
    if (e.dx != 0 && ((e.value + 1) & (kSubpixelOne - 1)) <= 1) return true;
  }
  return false;
}

// Whether `back` looks at the mesh from the opposite side of `front`: its
// window x is the negation of front's and its depth axis reversed, in the
// float arithmetic Project uses.
bool IsOpposite(const ViewCamera& front, const ViewCamera& back) {
  auto negated = [](const Vec3& a, const Vec3& b) {
    return static_cast<float>(b.x) == -static_cast<float>(a.x) &&
           static_cast<float>(b.y) == -static_cast<float>(a.y) &&
           static_cast<float>(b.z) == -static_cast<float>(a.z);
  };
  auto same = [](const Vec3& a, const Vec3& b) {
    return static_cast<float>(b.x) == static_cast<float>(a.x) &&
           static_cast<float>(b.y) == static_cast<float>(a.y) &&
           static_cast<float>(b.z) == static_cast<float>(a.z);
  };
  return negated(front.right, back.right) && same(front.up, back.up) &&
         negated(front.toward_camera, back.toward_camera);
}

}  // namespace

CpuRasterizer::CpuRasterizer(PixelLoop widest) : widest_(widest) {
#if defined(__SSE2__)
  if (widest_ == PixelLoop::kAvx2 && !HasAvx2()) widest_ = PixelLoop::kSse2;
#else
  widest_ = PixelLoop::kScalar;
#endif
}

absl::Status CpuRasterizer::Render(const Mesh& mesh,
                                   std::span<const float> gray, int width,
                                   std::span<const ViewCamera> views,
                                   std::vector<float>* images) {
  if (absl::Status s = CheckRenderInputs(mesh, gray, width, kMaxWidth);
      !s.ok()) {
    return s;
  }
  const size_t vertex_count = mesh.vertices.size();
  const size_t pixels = static_cast<size_t>(width) * width;
  // Each image is cleared just before it is drawn, so that it is still in
  // cache when drawn.
  images->resize(views.size() * pixels);
  depth_.resize(pixels);
  // Each view is drawn once: with the first later view opposite it, or alone.
  std::vector<int> partner(views.size(), -1);
  bool paired = false;
  for (size_t i = 0; i < views.size(); ++i) {
    for (size_t j = i + 1; j < views.size() && partner[i] < 0; ++j) {
      if (partner[j] < 0 && IsOpposite(views[i], views[j])) {
        partner[i] = static_cast<int>(j);
        partner[j] = static_cast<int>(i);
        paired = true;
      }
    }
  }
  positions_.resize(3 * vertex_count);
  projected_.resize(vertex_count);
  back_projected_.resize(paired ? vertex_count : 0);
  for (size_t i = 0; i < vertex_count; ++i) {
    positions_[3 * i + 0] = static_cast<float>(mesh.vertices[i].x);
    positions_[3 * i + 1] = static_cast<float>(mesh.vertices[i].y);
    positions_[3 * i + 2] = static_cast<float>(mesh.vertices[i].z);
    projected_[i].gray = gray[i];
    if (paired) back_projected_[i].gray = gray[i];
  }
  for (size_t i = 0; i < views.size(); ++i) {
    float* image = images->data() + i * pixels;
    if (partner[i] < 0) {
      std::fill(image, image + pixels, 0.0f);
      RenderView(mesh, width, views[i], image);
    } else if (static_cast<size_t>(partner[i]) > i) {
      float* back_image = images->data() + partner[i] * pixels;
      std::fill(image, image + pixels, 0.0f);
      std::fill(back_image, back_image + pixels, 0.0f);
      RenderPair(mesh, width, views[i], views[partner[i]], image, back_image);
    }
  }
  return absl::OkStatus();
}

void CpuRasterizer::RenderView(const Mesh& mesh, int width,
                               const ViewCamera& view, float* image) {
  const SnappedBox box = Project(positions_, view, width, projected_);
  if (projected_.empty() || mesh.triangles.empty()) return;
  ClearDepth(box, width, depth_.data());
  // The SIMD loops' 32-bit edges hold for every triangle when the whole mesh
  // spans at most kMaxSimdSpan pixels.
  const PixelLoop loop = LoopFor(box, width, widest_);
  const int last = width - 1;
  Setup s;
  for (const Triangle& t : mesh.triangles) {
    if (SetUp(&projected_[t[0]], &projected_[t[1]], &projected_[t[2]], last,
              &s)) {
      Fill(s, loop, width, image, depth_.data());
    }
  }
}

void CpuRasterizer::RenderPair(const Mesh& mesh, int width,
                               const ViewCamera& front, const ViewCamera& back,
                               float* front_image, float* back_image) {
  const SnappedBox front_box = Project(positions_, front, width, projected_);
  const SnappedBox back_box = Project(positions_, back, width, back_projected_);
  const PixelLoop loop = std::min(LoopFor(front_box, width, widest_),
                                  LoopFor(back_box, width, widest_));
  if (loop == PixelLoop::kScalar) {
    RenderView(mesh, width, front, front_image);
    RenderView(mesh, width, back, back_image);
    return;
  }
  if (projected_.empty() || mesh.triangles.empty()) return;
  back_depth_.resize(depth_.size());
  ClearDepth(front_box, width, depth_.data());
  ClearDepth(back_box, width, back_depth_.data());
#if defined(__SSE2__)
  // Pixel centre c here is width - 1 - c there.
  const int32_t mirror = (width - 1) * kSubpixelOne;
  const int last = width - 1;
  Setup s, b;
  const BackTarget target{&b, back_image, back_depth_.data()};
  for (const Triangle& t : mesh.triangles) {
    const Projected* f0 = &projected_[t[0]];
    const Projected* f1 = &projected_[t[1]];
    const Projected* f2 = &projected_[t[2]];
    const Projected* b0 = &back_projected_[t[0]];
    const Projected* b1 = &back_projected_[t[1]];
    const Projected* b2 = &back_projected_[t[2]];
    // Float rounding rarely leaves a snapped x one step off the mirror.
    const bool mirrored = f0->fixed_x + b0->fixed_x == mirror &&
                          f1->fixed_x + b1->fixed_x == mirror &&
                          f2->fixed_x + b2->fixed_x == mirror;
    const bool front_drawn = Orient(f0, f1, f2, last, &s);
    if (front_drawn) {
      SetEdges(*f0, *f1, *f2, &s);
      SetPlanes(*f0, *f1, *f2, &s);
    }
    if (front_drawn && mirrored && !MirrorMayBreakTies(s)) {
      // What Orient would find there: the mirror reverses the winding (the
      // back's order is the front's with its last two vertices exchanged)
      // and the box's columns.
      b.c0 = last - s.c1;
      b.c1 = last - s.c0;
      b.r0 = s.r0;
      b.r1 = s.r1;
      SetPlanes(*b0, back_projected_[f2 - projected_.data()],
                back_projected_[f1 - projected_.data()], &b);
      FillSimd<true>(s, loop, width, front_image, depth_.data(), target);
      continue;
    }
    if (front_drawn) {
      FillSimd<false>(s, loop, width, front_image, depth_.data(), {});
    }
    if (SetUp(b0, b1, b2, last, &b)) {
      FillSimd<false>(b, loop, width, back_image, back_depth_.data(), {});
    }
  }
#endif
}

}  // namespace radish
