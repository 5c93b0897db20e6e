// Post-process anti-aliasing of the FXAA class on the CPU, over a read-back picture.
#pragma once

#include <vector>

namespace hrisim::render::detail {

/// Writes into `out` (resized to w * h * 4) the RGBA picture `in` (w x h, 4 bytes a pixel, rows in
/// either order) with its edges smoothed: where the luma of a pixel and of its four diagonal
/// neighbours spans more than max(1/24, 1/8 of their largest) of full scale, the picture is sampled
/// along the edge's direction (bilinear, within 8 pixels) and blended; every other pixel is
/// copied. After T. Lottes' FXAA (its compact form); alpha is copied.
void Fxaa(const std::vector<unsigned char>& in, int w, int h, std::vector<unsigned char>& out);

/// The same, smoothing only the pixels (x, y) with x0 <= x < x1 and y0 <= y < y1 (rows in the
/// buffer's order); the rest are copied.
void Fxaa(const std::vector<unsigned char>& in, int w, int h, int x0, int y0, int x1, int y1,
          std::vector<unsigned char>& out);

}  // namespace hrisim::render::detail
