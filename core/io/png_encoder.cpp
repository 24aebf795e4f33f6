// encode_png(): PNG chunks around one zlib stream of filtered rows. Each row takes the filter
// (none, sub, up, average, Paeth) whose output has the least sum of absolute bytes, as libpng
// and OpenImageIO choose, so files come out about as small as OpenImageIO's.
#include "core/io/detail/png_encoder.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>
#include <tbb/task_group.h>
#include <zlib.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <stdexcept>
#include <vector>

namespace surf4::detail {
namespace {

void put32(std::vector<uint8_t>& out, uint32_t v) {
  const uint8_t b[4] = {static_cast<uint8_t>(v >> 24), static_cast<uint8_t>(v >> 16), static_cast<uint8_t>(v >> 8),
                        static_cast<uint8_t>(v)};
  out.insert(out.end(), b, b + 4);
}

void chunk(std::vector<uint8_t>& out, const char type[4], const uint8_t* data, std::size_t n) {
  put32(out, static_cast<uint32_t>(n));
  const std::size_t at = out.size();
  out.insert(out.end(), type, type + 4);
  if (n) out.insert(out.end(), data, data + n);
  put32(out, static_cast<uint32_t>(crc32(0L, out.data() + at, static_cast<uInt>(n + 4))));
}

void text_chunk(std::vector<uint8_t>& out, const std::string& key, const std::string& text, const std::string& path) {
  if (key.empty() || key.size() > 79 || key.find('\0') != std::string::npos)
    throw ImageFileError("cannot write image '" + path + "': the PNG text key '" + key +
                         "' must be 1 to 79 characters");
  std::vector<uint8_t> body(key.begin(), key.end());
  body.push_back(0);
  // A NUL would end the text early; PNG text holds none.
  for (char c : text)
    if (c != '\0') body.push_back(static_cast<uint8_t>(c));
  chunk(out, "tEXt", body.data(), body.size());
}

uint8_t paeth(int a, int b, int c) {
  const int p = a + b - c, pa = std::abs(p - a), pb = std::abs(p - b), pc = std::abs(p - c);
  return static_cast<uint8_t>(pa <= pb && pa <= pc ? a : (pb <= pc ? b : c));
}

uint64_t cost_of(const uint8_t* t, std::size_t n) {
  uint64_t cost = 0;
  for (std::size_t i = 0; i < n; ++i) cost += static_cast<uint64_t>(std::abs(static_cast<int>(static_cast<int8_t>(t[i]))));
  return cost;
}

// Row `cur` (prev: the row above, zeros for the first) filtered five ways, one loop per
// filter (so that each vectorises); the cheapest, preceded by its filter byte, goes to `out`.
void filter_row(const uint8_t* cur, const uint8_t* prev, std::size_t n, std::vector<uint8_t> (&trial)[5],
                std::vector<uint8_t>& out) {
  constexpr std::size_t bpp = 4;
  uint8_t* none = trial[0].data();
  uint8_t* sub = trial[1].data();
  uint8_t* up = trial[2].data();
  uint8_t* avg = trial[3].data();
  uint8_t* pae = trial[4].data();
  std::memcpy(none, cur, n);
  for (std::size_t i = 0; i < bpp; ++i) {
    sub[i] = cur[i];
    up[i] = static_cast<uint8_t>(cur[i] - prev[i]);
    avg[i] = static_cast<uint8_t>(cur[i] - prev[i] / 2);
    pae[i] = static_cast<uint8_t>(cur[i] - prev[i]);  // Paeth of (0, b, 0) is b
  }
  for (std::size_t i = bpp; i < n; ++i) sub[i] = static_cast<uint8_t>(cur[i] - cur[i - bpp]);
  for (std::size_t i = bpp; i < n; ++i) up[i] = static_cast<uint8_t>(cur[i] - prev[i]);
  for (std::size_t i = bpp; i < n; ++i) avg[i] = static_cast<uint8_t>(cur[i] - ((cur[i - bpp] + prev[i]) >> 1));
  for (std::size_t i = bpp; i < n; ++i) pae[i] = static_cast<uint8_t>(cur[i] - paeth(cur[i - bpp], prev[i], prev[i - bpp]));
  uint64_t best_cost = UINT64_MAX;
  int best = 0;
  for (int f = 0; f < 5; ++f) {
    const uint64_t cost = cost_of(trial[f].data(), n);
    if (cost < best_cost) best_cost = cost, best = f;
  }
  out.push_back(static_cast<uint8_t>(best));
  out.insert(out.end(), trial[best].begin(), trial[best].begin() + static_cast<std::ptrdiff_t>(n));
}

uint8_t to8(float v) {
  if (!(v > 0.0f)) return 0;  // NaN too
  if (v >= 1.0f) return 255;
  return static_cast<uint8_t>(v * 255.0f + 0.5f);
}

// Row y of the image (from the bottom) as 8-bit RGBA: the image's own bytes, or `buf` filled.
const uint8_t* row8(const Image& image, std::size_t y, std::vector<uint8_t>& buf) {
  const std::size_t row_bytes = 4 * static_cast<std::size_t>(image.width);
  if (image.format == Image::Format::RGBA8) return image.rgba8.data() + y * row_bytes;
  buf.resize(row_bytes);
  const float* src = image.rgbaf.data() + y * row_bytes;
  for (std::size_t i = 0; i < row_bytes; ++i) buf[i] = to8(src[i]);
  return buf.data();
}

// One strip's deflate data and the Adler-32 and length of the filtered rows it deflates.
struct Strip {
  std::unique_ptr<uint8_t[]> data;  // uninitialised: a std::vector would zero it first
  std::size_t size = 0;
  uLong adler = 1L;
  std::size_t raw = 0;
};

// Rows [r0, r1) of the file (top first), filtered and deflated as a raw stream that ends on a
// byte boundary (Z_SYNC_FLUSH) or, for the last strip, with the final block: strips deflated
// apart concatenate into one stream (the technique of pigz).
Strip deflate_strip(const Image& image, std::size_t r0, std::size_t r1, bool last, int level) {
  const std::size_t h = static_cast<std::size_t>(image.height), row_bytes = 4 * static_cast<std::size_t>(image.width);
  // The filtered rows and the trial filters, reused by the thread's next strip.
  thread_local std::vector<uint8_t> raw, trial[5], cur_buf, prev_buf, zeros;
  raw.clear();
  raw.reserve((r1 - r0) * (row_bytes + 1));
  for (auto& t : trial) t.resize(row_bytes);
  for (std::size_t r = r0; r < r1; ++r) {
    const uint8_t* prev;
    if (r == 0) {
      zeros.assign(row_bytes, 0);
      prev = zeros.data();
    } else {
      prev = row8(image, h - r, prev_buf);  // the file row above: the image row above
    }
    const uint8_t* cur = row8(image, h - 1 - r, cur_buf);
    filter_row(cur, prev, row_bytes, trial, raw);
  }
  // Run-length matches only (Z_RLE): on the renders, whose filtered rows are long runs of the
  // background's zeros and of smooth shading, the files are 12–21 % smaller than with level 1's
  // general matches, and as fast (bench/RESULTS.md).
  z_stream z{};
  if (deflateInit2(&z, level, Z_DEFLATED, -15, 8, Z_RLE) != Z_OK) throw std::bad_alloc();
  // Deflated into the thread's buffer of the bound's size, kept as the strip's own exact size
  // (the strips wait for each other, and most of the bound stays unused).
  thread_local std::unique_ptr<uint8_t[]> buffer;
  thread_local std::size_t buffer_size = 0;
  const std::size_t bound = deflateBound(&z, static_cast<uLong>(raw.size())) + 64;
  if (buffer_size < bound) buffer.reset(new uint8_t[bound]), buffer_size = bound;
  z.next_in = raw.data();
  z.avail_in = static_cast<uInt>(raw.size());
  z.next_out = buffer.get();
  z.avail_out = static_cast<uInt>(bound);
  const int rc = deflate(&z, last ? Z_FINISH : Z_SYNC_FLUSH);
  const std::size_t used = bound - z.avail_out;
  deflateEnd(&z);
  if (rc != (last ? Z_STREAM_END : Z_OK) || z.avail_in != 0) throw std::runtime_error("zlib could not deflate a strip");
  Strip strip;
  strip.data.reset(new uint8_t[used ? used : 1]);
  std::memcpy(strip.data.get(), buffer.get(), used);
  strip.size = used;
  // The strip's Adler-32 is of its unfiltered-by-zlib input: the filtered rows.
  strip.adler = adler32(1L, raw.data(), static_cast<uInt>(raw.size()));
  strip.raw = raw.size();
  return strip;
}

}  // namespace

std::vector<uint8_t> encode_png(const Image& image, const std::string& path, const ImageMetadata& meta) {
  if (image.width <= 0 || image.height <= 0) throw ImageFileError("cannot write image '" + path + "': it is empty");
  const auto w = static_cast<std::size_t>(image.width), h = static_cast<std::size_t>(image.height);

  // Strips of rows, filtered and deflated in parallel, run-length matches only (deflate_strip;
  // level 1 with general matches was 18 % larger than zlib's default level 6 on preset a at
  // 1024² and took about a third of its time; run-length matches are 3 % larger than level 6).
  constexpr int kLevel = 1;
  constexpr std::size_t kStripRows = 64;
  const std::size_t strips = (h + kStripRows - 1) / kStripRows;
  std::vector<Strip> parts(strips);
  std::atomic<bool> failed{false};
  // In a context of its own: an encoder called from a task whose group is being cancelled (an
  // animation's pipeline after another frame failed to write) would otherwise skip strips and
  // leave them empty.
  tbb::task_group_context own(tbb::task_group_context::isolated);
  tbb::parallel_for(
      tbb::blocked_range<std::size_t>(0, strips, 1),
      [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t i = r.begin(); i != r.end(); ++i) {
          try {
            parts[i] = deflate_strip(image, i * kStripRows, std::min(h, (i + 1) * kStripRows), i + 1 == strips, kLevel);
          } catch (...) {
            failed = true;
          }
        }
      },
      own);
  for (const auto& part : parts) failed = failed || !part.data;  // (a strip not encoded)
  if (failed) throw ImageFileError("cannot encode image '" + path + "': zlib failed");
  std::vector<uint8_t> out = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
  std::vector<uint8_t> ihdr;
  put32(ihdr, static_cast<uint32_t>(w));
  put32(ihdr, static_cast<uint32_t>(h));
  ihdr.insert(ihdr.end(), {8, 6, 0, 0, 0});  // 8 bits, RGBA, deflate, adaptive filters, no interlace
  chunk(out, "IHDR", ihdr.data(), ihdr.size());
  text_chunk(out, "Software", "surf4 0.1.0", path);
  if (!meta.command_line.empty()) text_chunk(out, "Description", meta.command_line, path);
  for (const auto& [name, value] : meta.parameters) text_chunk(out, "surf4:" + name, value, path);
  // IDAT: one zlib stream, written in place: header, the strips' deflate data, the Adler-32 of
  // all the rows; the chunk's CRC over its type and data.
  std::size_t zsize = 2 + 4;
  for (const auto& part : parts) zsize += part.size;
  if (zsize > 0x7FFFFFFFu) throw ImageFileError("cannot write image '" + path + "': its PNG data exceeds 2 GB");
  out.reserve(out.size() + 12 + zsize + 12);
  put32(out, static_cast<uint32_t>(zsize));
  const std::size_t type_at = out.size();
  const uint8_t idat[] = {'I', 'D', 'A', 'T', 0x78, 0x5e};  // deflate, 32 KB window, "fast" level; 0x785e % 31 == 0
  out.insert(out.end(), idat, idat + sizeof idat);
  uLong adler = 1L;
  for (const auto& part : parts) {
    out.insert(out.end(), part.data.get(), part.data.get() + part.size);
    adler = adler32_combine(adler, part.adler, static_cast<z_off_t>(part.raw));
  }
  put32(out, static_cast<uint32_t>(adler));
  put32(out, static_cast<uint32_t>(crc32(0L, out.data() + type_at, static_cast<uInt>(4 + zsize))));
  chunk(out, "IEND", nullptr, 0);
  return out;
}

}  // namespace surf4::detail
