// GL's rule for which pixels a point covers, shared by the splatter's per-point loop and the GL
// backend's count of drawn points, so both count the same points as drawn.
#pragma once

namespace surf4::point_rule {

// round(256·w) to nearest, ties to even (the FPU's rounding): adding and removing 1.5·2^23
// leaves an integer for |256·w| <= 2^22, i.e. window coordinates up to 16384.
inline int snap_256(float w) {
  const float v = w * 256.0f;
  const float r = (v + 12582912.0f) - 12582912.0f;
  return static_cast<int>(r);
}

// ceil((X − 128(s + 1))/256): the first pixel whose centre is >= xs − s/2, X = 256·xs.
inline int first_pixel(int snapped, int bias) { return (snapped - bias) >> 8; }
inline int pixel_bias(int point_size) { return 128 * (point_size + 1) - 255; }

}  // namespace surf4::point_rule

namespace surf4 {

// Pixel coverage of GL's point rule for a window coordinate and size s: window coordinates
// snapped to 1/256 pixel, pixel i covered when its centre i + ½ lies in [xs − s/2, xs + s/2).
// Returns the first covered pixel index (the last is first + s − 1).
inline int first_covered_pixel(float window_coordinate, int point_size) {
  return point_rule::first_pixel(point_rule::snap_256(window_coordinate), point_rule::pixel_bias(point_size));
}

}  // namespace surf4
