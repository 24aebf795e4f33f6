// Animated GIF (GIF89a) written by surf4 itself: a palette per frame fitted to the frame's
// colours (variance-minimising median cut, refined by k-means), Floyd–Steinberg dithering, LZW.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/image_io.h"

namespace surf4 {

// Why not OpenImageIO's GIF writer: in OpenImageIO 2.4 it builds each palette by splitting the
// pixels by count, so the background of a render (often half the pixels) takes about half the
// 256 entries, and it forces min/max "dither" entries; smooth cyclic colormaps then show
// contour bands and bright speckles (measured on presets a and c: errors up to 153/255).
// OpenImageIO still reads these files (the tests check it).

struct GifPalette {
  int size = 0;                                  // 1..256 entries used
  std::array<std::array<uint8_t, 3>, 256> rgb{};
};

// One frame, quantised: indices into `palette`, top-down rows.
struct GifFrame {
  int width = 0, height = 0;
  GifPalette palette;
  std::vector<uint8_t> indices;
};

// Quantises an RGBA8 image (GL orientation, row 0 at the bottom; alpha ignored). An image of at
// most 256 distinct colours keeps them exactly. Otherwise the most frequent colour, when it
// covers at least 1 % of the pixels (the background, as a rule), keeps an exact entry of its
// own and is neither dithered nor receives diffused error (silhouettes stay crisp); the other
// 255 entries come from a median cut that splits the box of largest squared error at its
// best point, then two k-means passes. Deterministic.
GifFrame quantize_frame(const Image& image);

// The bytes of one frame as it sits in the file: graphic control extension (delay in
// hundredths of a second), image descriptor, local colour table, LZW-coded indices.
std::vector<uint8_t> encode_gif_frame(const GifFrame& frame, int delay_centiseconds);

// The file's head (signature, screen descriptor, loop forever, a comment) and its trailer.
std::vector<uint8_t> gif_header(int width, int height, const std::string& comment);
inline constexpr uint8_t kGifTrailer = 0x3B;

// Frame k's delay for a rate of `fps`, in hundredths of a second, so that the delays of frames
// 0..k add up to round(100·(k + 1)/fps): 30 fps gives 3, 3, 4, 3, 3, 4, ... (at least 1).
int gif_delay(int frame, double fps);

}  // namespace surf4
