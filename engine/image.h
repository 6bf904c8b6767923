// Image operations on 8-bit gray images, exact integer arithmetic.
//
//   engine::gray_from_rgb(rgb, w * h, gray);                       // BT.601 luma
//   engine::resize_area(gray, 300, {0, 0, 300, 300}, ego, 84, 84); // frame -> ego
//   engine::resize_area(gray, 300, {x0, y0, w, h}, patch, 32, 32); // box -> patch
//
// Area resampling: each output pixel is the average of the source area it covers, with
// fractional coverage at the borders weighted exactly (all weights are integers, so the
// result does not depend on float rounding). It handles upscaling too (then it is a box
// filter that blends at most two source pixels per axis).
#pragma once

#include <cstdint>

namespace engine {

// Largest source or destination side the image ops accept: keeps sums in uint32
// (1024 * 1024 * 255 < 2^32). Larger sizes throw arena::CapacityError.
inline constexpr int kMaxImageSide = 1024;

struct Rect {
  int x, y, w, h;  // top-left corner and size, in pixels
};

// rgb: n interleaved RGB8 pixels -> gray: n bytes (luma_bt601 of each pixel).
void gray_from_rgb(const std::uint8_t* rgb, int n, std::uint8_t* gray);

// Resamples rectangle `src_rect` of `src` (row stride `stride` bytes) into dst (dw x dh).
// The rectangle must lie inside the source image.
void resize_area(const std::uint8_t* src, int stride, Rect src_rect, std::uint8_t* dst, int dw,
                 int dh);

}  // namespace engine
