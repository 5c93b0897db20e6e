// FXAA on the CPU (fxaa.h): a vectorisable luma and edge pass over whole rows, then the blend at
// the few pixels on an edge.
#include "fxaa.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <cstring>

namespace hrisim::render::detail {
namespace {

constexpr float kReduceMin = 1.0f / 128.0f;
constexpr float kReduceMul = 1.0f / 8.0f;
constexpr float kSpanMax = 8.0f;  // pixels

// The picture sampled bilinearly at (x, y) (pixel centres at integer + 0.5), clamped to its edge.
std::array<float, 3> Sample(const unsigned char* in, int w, int h, float x, float y) {
  x = std::clamp(x - 0.5f, 0.0f, static_cast<float>(w - 1));
  y = std::clamp(y - 0.5f, 0.0f, static_cast<float>(h - 1));
  const int x0 = static_cast<int>(x), y0 = static_cast<int>(y);
  const int x1 = std::min(x0 + 1, w - 1), y1 = std::min(y0 + 1, h - 1);
  const float fx = x - static_cast<float>(x0), fy = y - static_cast<float>(y0);
  const unsigned char* p00 = in + (static_cast<size_t>(y0) * w + x0) * 4;
  const unsigned char* p10 = in + (static_cast<size_t>(y0) * w + x1) * 4;
  const unsigned char* p01 = in + (static_cast<size_t>(y1) * w + x0) * 4;
  const unsigned char* p11 = in + (static_cast<size_t>(y1) * w + x1) * 4;
  std::array<float, 3> c;
  for (int k = 0; k < 3; ++k) {
    const float top = p00[k] + fx * (p10[k] - p00[k]);
    const float bottom = p01[k] + fx * (p11[k] - p01[k]);
    c[static_cast<size_t>(k)] = (top + fy * (bottom - top)) * (1.0f / 255.0f);  // 0..1
  }
  return c;
}

float Luma(const std::array<float, 3>& c) { return 0.299f * c[0] + 0.587f * c[1] + 0.114f * c[2]; }

}  // namespace

void Fxaa(const std::vector<unsigned char>& in, int w, int h, std::vector<unsigned char>& out) {
  Fxaa(in, w, h, 0, 0, w, h, out);
}

void Fxaa(const std::vector<unsigned char>& in, int w, int h, int x0, int y0, int x1, int y1,
          std::vector<unsigned char>& out) {
  const size_t n = static_cast<size_t>(w) * static_cast<size_t>(h);
  out.resize(n * 4);
  std::memcpy(out.data(), in.data(), n * 4);
  x0 = std::max(x0, 1);
  y0 = std::max(y0, 1);
  x1 = std::min(x1, w - 1);
  y1 = std::min(y1, h - 1);
  if (x0 >= x1 || y0 >= y1) return;
  // Luma, 0..255 (weights 77, 150, 29 / 256), of the rows and columns the edge test reads.
  std::vector<std::uint8_t> luma(n);
  const unsigned char* src = in.data();
  for (int y = y0 - 1; y <= y1; ++y) {
    const size_t row = static_cast<size_t>(y) * static_cast<size_t>(w);
    for (size_t i = row + static_cast<size_t>(x0 - 1); i <= row + static_cast<size_t>(x1); ++i) {
      luma[i] = static_cast<std::uint8_t>(
          (77u * src[4 * i] + 150u * src[4 * i + 1] + 29u * src[4 * i + 2]) >> 8);
    }
  }
  std::vector<std::uint8_t> edge(static_cast<size_t>(w));
  for (int y = y0; y < y1; ++y) {
    const std::uint8_t* up = luma.data() + static_cast<size_t>(y - 1) * w;
    const std::uint8_t* mid = up + w;
    const std::uint8_t* down = mid + w;
    // Edge test over the row (no branches: the compiler vectorises it).
    for (int x = x0; x < x1; ++x) {
      const int lo = std::min(
          std::min(std::min(mid[x], up[x - 1]), std::min(up[x + 1], down[x - 1])), down[x + 1]);
      const int hi = std::max(
          std::max(std::max(mid[x], up[x - 1]), std::max(up[x + 1], down[x - 1])), down[x + 1]);
      // range >= max(1/24, hi / 8) of full scale, in 1/255: 24 * range >= 255 and 8 * range >= hi.
      edge[static_cast<size_t>(x)] =
          static_cast<std::uint8_t>((24 * (hi - lo) >= 255) & (8 * (hi - lo) >= hi));
    }
    for (int x = x0; x < x1; ++x) {
      if (!edge[static_cast<size_t>(x)]) continue;
      const float l_nw = up[x - 1] / 255.0f, l_ne = up[x + 1] / 255.0f;
      const float l_sw = down[x - 1] / 255.0f, l_se = down[x + 1] / 255.0f;
      const float l_m = mid[x] / 255.0f;
      const float l_min = std::min({l_m, l_nw, l_ne, l_sw, l_se});
      const float l_max = std::max({l_m, l_nw, l_ne, l_sw, l_se});
      float dx = -((l_nw + l_ne) - (l_sw + l_se));
      float dy = (l_nw + l_sw) - (l_ne + l_se);
      const float reduce = std::max((l_nw + l_ne + l_sw + l_se) * (0.25f * kReduceMul), kReduceMin);
      const float scale = 1.0f / (std::min(std::abs(dx), std::abs(dy)) + reduce);
      dx = std::clamp(dx * scale, -kSpanMax, kSpanMax);
      dy = std::clamp(dy * scale, -kSpanMax, kSpanMax);
      // Rows here run from y - 1 ("up") to y + 1, so the direction is in row order already.
      const float cx = static_cast<float>(x) + 0.5f, cy = static_cast<float>(y) + 0.5f;
      const auto s1 =
          Sample(src, w, h, cx + dx * (1.0f / 3.0f - 0.5f), cy + dy * (1.0f / 3.0f - 0.5f));
      const auto s2 =
          Sample(src, w, h, cx + dx * (2.0f / 3.0f - 0.5f), cy + dy * (2.0f / 3.0f - 0.5f));
      const auto s3 = Sample(src, w, h, cx - 0.5f * dx, cy - 0.5f * dy);
      const auto s4 = Sample(src, w, h, cx + 0.5f * dx, cy + 0.5f * dy);
      std::array<float, 3> a, b;
      for (size_t k = 0; k < 3; ++k) {
        a[k] = 0.5f * (s1[k] + s2[k]);
        b[k] = 0.5f * a[k] + 0.25f * (s3[k] + s4[k]);
      }
      const float l_b = Luma(b);
      const std::array<float, 3>& c = (l_b < l_min || l_b > l_max) ? a : b;
      unsigned char* o = out.data() + (static_cast<size_t>(y) * w + x) * 4;
      for (size_t k = 0; k < 3; ++k) {
        o[k] = static_cast<unsigned char>(std::clamp(c[k], 0.0f, 1.0f) * 255.0f + 0.5f);
      }
    }
  }
}

}  // namespace hrisim::render::detail
