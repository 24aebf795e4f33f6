// GIF frames: exact palettes for few colours, median cut + k-means otherwise, serpentine
// Floyd–Steinberg against an exact nearest-colour search (candidate lists per RGB cell), and
// the variable-width LZW of GIF89a (no early change, clear code when the table is full).
#include "core/io/gif_encoder.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <numeric>

namespace surf4 {
namespace {

using Rgb = std::array<uint8_t, 3>;

uint32_t pack(const uint8_t* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16; }
Rgb unpack(uint32_t c) { return {uint8_t(c), uint8_t(c >> 8), uint8_t(c >> 16)}; }

// Top-down packed RGB of a bottom-up RGBA8 image.
std::vector<uint32_t> top_down_rgb(const Image& image) {
  std::vector<uint32_t> px(image.pixels());
  for (int y = 0; y < image.height; ++y) {
    const uint8_t* src = image.rgba8.data() + 4 * static_cast<std::size_t>(image.height - 1 - y) * image.width;
    uint32_t* dst = px.data() + static_cast<std::size_t>(y) * image.width;
    for (int x = 0; x < image.width; ++x) dst[x] = pack(src + 4 * x);
  }
  return px;
}

// Open-addressing set of colours that gives up past `limit` distinct ones.
struct ColourSet {
  std::vector<uint32_t> keys;  // colour + 1; 0 = empty
  std::size_t count = 0;
  explicit ColourSet(std::size_t slots) : keys(slots, 0) {}
  static std::size_t hash(uint32_t c) { return (c * 2654435761u) >> 7; }
  // Index of the slot holding c (inserting it); SIZE_MAX when full.
  std::size_t insert(uint32_t c) {
    const std::size_t mask = keys.size() - 1;
    for (std::size_t i = hash(c) & mask;; i = (i + 1) & mask) {
      if (keys[i] == c + 1) return i;
      if (keys[i] == 0) {
        keys[i] = c + 1;
        ++count;
        return i;
      }
    }
  }
};

// The most frequent of a few likely candidates for the background: the corners and the mode of
// a sparse sample. Returns the colour and its exact count.
std::pair<uint32_t, std::size_t> frequent_colour(const std::vector<uint32_t>& px, int w, int h) {
  std::vector<uint32_t> cand = {px.front(), px[static_cast<std::size_t>(w) - 1], px[px.size() - static_cast<std::size_t>(w)], px.back()};
  std::vector<uint32_t> sample;
  for (std::size_t i = 0; i < px.size(); i += 61) sample.push_back(px[i]);
  std::sort(sample.begin(), sample.end());
  uint32_t mode = sample.front();
  std::size_t best = 0;
  for (std::size_t i = 0; i < sample.size();) {
    std::size_t j = i;
    while (j < sample.size() && sample[j] == sample[i]) ++j;
    if (j - i > best) best = j - i, mode = sample[i];
    i = j;
  }
  cand.push_back(mode);
  std::vector<std::size_t> counts(cand.size(), 0);
  for (uint32_t c : px)
    for (std::size_t k = 0; k < cand.size(); ++k) counts[k] += (c == cand[k]);
  std::size_t k = static_cast<std::size_t>(std::max_element(counts.begin(), counts.end()) - counts.begin());
  (void)h;
  return {cand[k], counts[k]};
}

// A histogram cell (6 bits per channel) with exact sums of the colours that fell in it.
struct Cell {
  uint64_t n = 0;
  uint64_t s[3] = {0, 0, 0};
  uint64_t q[3] = {0, 0, 0};  // sums of squares per channel
  float mean[3] = {0, 0, 0};
};

struct CutBox {
  std::size_t begin, end;
  uint64_t n;
  double s[3], q[3];
  double sse() const {
    double e = 0;
    for (int c = 0; c < 3; ++c) e += q[c] - s[c] * s[c] / double(n);
    return e;
  }
};

CutBox make_box(const std::vector<Cell>& cells, std::size_t b, std::size_t e) {
  CutBox box{b, e, 0, {0, 0, 0}, {0, 0, 0}};
  for (std::size_t i = b; i < e; ++i) {
    box.n += cells[i].n;
    for (int c = 0; c < 3; ++c) box.s[c] += double(cells[i].s[c]), box.q[c] += double(cells[i].q[c]);
  }
  return box;
}

// Splits `box` along its widest-variance channel at the cut that minimises the two halves'
// summed squared error. Returns false when it holds a single cell.
bool split_box(std::vector<Cell>& cells, const CutBox& box, CutBox& lo, CutBox& hi) {
  if (box.end - box.begin < 2) return false;
  int axis = 0;
  double best_var = -1;
  for (int c = 0; c < 3; ++c) {
    const double var = box.q[c] - box.s[c] * box.s[c] / double(box.n);
    if (var > best_var) best_var = var, axis = c;
  }
  std::sort(cells.begin() + static_cast<std::ptrdiff_t>(box.begin), cells.begin() + static_cast<std::ptrdiff_t>(box.end),
            [axis](const Cell& a, const Cell& b) {
              if (a.mean[axis] != b.mean[axis]) return a.mean[axis] < b.mean[axis];
              for (int c = 0; c < 3; ++c)
                if (a.mean[c] != b.mean[c]) return a.mean[c] < b.mean[c];
              return false;
            });
  double n = 0, s[3] = {0, 0, 0};
  double best = std::numeric_limits<double>::infinity();
  std::size_t cut = box.begin + 1;
  for (std::size_t i = box.begin; i + 1 < box.end; ++i) {
    n += double(cells[i].n);
    for (int c = 0; c < 3; ++c) s[c] += double(cells[i].s[c]);
    const double m = double(box.n) - n;
    // Σq is fixed, so minimising SSE_lo + SSE_hi maximises |s_lo|²/n_lo + |s_hi|²/n_hi.
    double gain = 0;
    for (int c = 0; c < 3; ++c) gain += s[c] * s[c] / n + (box.s[c] - s[c]) * (box.s[c] - s[c]) / m;
    if (-gain < best) best = -gain, cut = i + 1;
  }
  lo = make_box(cells, box.begin, cut);
  hi = make_box(cells, cut, box.end);
  return true;
}

double dist2(const float* a, const Rgb& b) {
  const double d0 = a[0] - b[0], d1 = a[1] - b[1], d2 = a[2] - b[2];
  return d0 * d0 + d1 * d1 + d2 * d2;
}

// `k` entries from the cells: median cut, then two Lloyd passes over the cell means.
std::vector<Rgb> cut_palette(std::vector<Cell>& cells, int k) {
  std::vector<CutBox> boxes = {make_box(cells, 0, cells.size())};
  std::vector<double> sse = {boxes[0].sse()};
  while (static_cast<int>(boxes.size()) < k) {
    std::size_t pick = boxes.size();
    double worst = 0;
    for (std::size_t i = 0; i < boxes.size(); ++i)
      if (boxes[i].end - boxes[i].begin > 1 && sse[i] > worst) worst = sse[i], pick = i;
    if (pick == boxes.size()) break;
    CutBox lo, hi;
    split_box(cells, boxes[pick], lo, hi);
    boxes[pick] = lo;
    sse[pick] = lo.sse();
    boxes.push_back(hi);
    sse.push_back(hi.sse());
  }
  std::vector<std::array<double, 3>> centre(boxes.size());
  for (std::size_t i = 0; i < boxes.size(); ++i)
    for (int c = 0; c < 3; ++c) centre[i][c] = boxes[i].s[c] / double(boxes[i].n);
  for (int pass = 0; pass < 2; ++pass) {
    std::vector<std::array<double, 4>> acc(centre.size(), {0, 0, 0, 0});
    for (const Cell& cell : cells) {
      std::size_t best = 0;
      double bd = std::numeric_limits<double>::infinity();
      for (std::size_t i = 0; i < centre.size(); ++i) {
        const double d0 = cell.mean[0] - centre[i][0], d1 = cell.mean[1] - centre[i][1], d2 = cell.mean[2] - centre[i][2];
        const double d = d0 * d0 + d1 * d1 + d2 * d2;
        if (d < bd) bd = d, best = i;
      }
      for (int c = 0; c < 3; ++c) acc[best][c] += double(cell.s[c]);
      acc[best][3] += double(cell.n);
    }
    for (std::size_t i = 0; i < centre.size(); ++i)
      if (acc[i][3] > 0)
        for (int c = 0; c < 3; ++c) centre[i][c] = acc[i][c] / acc[i][3];
  }
  std::vector<Rgb> out(centre.size());
  for (std::size_t i = 0; i < centre.size(); ++i)
    for (int c = 0; c < 3; ++c) out[i][c] = static_cast<uint8_t>(std::clamp(std::lround(centre[i][c]), 0L, 255L));
  return out;
}

// Exact nearest palette entry: for each 16³ RGB cell, the entries that can be nearest to some
// colour inside it (those whose least distance to the cell is at most the smallest greatest
// distance of any entry).
class NearestColour {
 public:
  explicit NearestColour(const GifPalette& pal) : pal_(pal) {
    offsets_.reserve(4097);
    for (int cell = 0; cell < 4096; ++cell) {
      offsets_.push_back(static_cast<uint32_t>(list_.size()));
      const int lo[3] = {(cell & 15) * 16, ((cell >> 4) & 15) * 16, (cell >> 8) * 16};
      double near[256], far_min = std::numeric_limits<double>::infinity();
      for (int e = 0; e < pal.size; ++e) {
        double dn = 0, df = 0;
        for (int c = 0; c < 3; ++c) {
          const double v = pal.rgb[e][c], a = lo[c], b = lo[c] + 15;
          const double gap = v < a ? a - v : (v > b ? v - b : 0);
          dn += gap * gap;
          df += std::max((v - a) * (v - a), (v - b) * (v - b));
        }
        near[e] = dn;
        far_min = std::min(far_min, df);
      }
      for (int e = 0; e < pal.size; ++e)
        if (near[e] <= far_min) list_.push_back(static_cast<uint8_t>(e));
    }
    offsets_.push_back(static_cast<uint32_t>(list_.size()));
  }
  // v: a colour with channels in [0, 255].
  uint8_t operator()(const float* v) const {
    const int cell = (int(v[0]) >> 4) | (int(v[1]) >> 4) << 4 | (int(v[2]) >> 4) << 8;
    uint8_t best = list_[offsets_[cell]];
    double bd = std::numeric_limits<double>::infinity();
    for (uint32_t k = offsets_[cell]; k < offsets_[cell + 1]; ++k) {
      const double d = dist2(v, pal_.rgb[list_[k]]);
      if (d < bd) bd = d, best = list_[k];
    }
    return best;
  }

 private:
  const GifPalette& pal_;
  std::vector<uint32_t> offsets_;
  std::vector<uint8_t> list_;
};

void put16(std::vector<uint8_t>& out, int v) {
  out.push_back(static_cast<uint8_t>(v & 0xFF));
  out.push_back(static_cast<uint8_t>((v >> 8) & 0xFF));
}

// Data in sub-blocks of at most 255 bytes, then the block terminator.
void put_blocks(std::vector<uint8_t>& out, const uint8_t* data, std::size_t n) {
  for (std::size_t i = 0; i < n; i += 255) {
    const std::size_t k = std::min<std::size_t>(255, n - i);
    out.push_back(static_cast<uint8_t>(k));
    out.insert(out.end(), data + i, data + i + k);
  }
  out.push_back(0);
}

// GIF's LZW with 8-bit symbols: codes start 9 bits wide and grow to 12; a clear code is sent
// when all 4096 codes are taken.
std::vector<uint8_t> lzw(const std::vector<uint8_t>& symbols) {
  constexpr int kClear = 256, kEnd = 257, kFirst = 258, kMax = 4096;
  constexpr std::size_t kSlots = 8192;
  std::vector<uint32_t> keys(kSlots);  // (prefix << 8 | symbol) + 1; 0 = empty
  std::vector<uint16_t> codes(kSlots);
  std::vector<uint8_t> out;
  out.reserve(symbols.size() / 2 + 16);
  uint32_t acc = 0;
  int acc_bits = 0, bits = 9, next = kFirst;
  auto emit = [&](int code) {
    acc |= static_cast<uint32_t>(code) << acc_bits;
    acc_bits += bits;
    while (acc_bits >= 8) {
      out.push_back(static_cast<uint8_t>(acc & 0xFF));
      acc >>= 8;
      acc_bits -= 8;
    }
    // The decoder's table lags one entry behind ours: it widens after reading the code
    // emitted once our next free code has reached 2^bits.
    if (next >= (1 << bits) && bits < 12) ++bits;
  };
  auto reset = [&] {
    std::fill(keys.begin(), keys.end(), 0u);
    next = kFirst;
    bits = 9;
  };
  emit(kClear);
  if (symbols.empty()) {
    emit(kEnd);
  } else {
    int prefix = symbols[0];
    for (std::size_t i = 1; i < symbols.size(); ++i) {
      const uint32_t key = (static_cast<uint32_t>(prefix) << 8 | symbols[i]) + 1;
      std::size_t slot = (key * 2654435761u) >> 19;
      while (keys[slot] != 0 && keys[slot] != key) slot = (slot + 1) & (kSlots - 1);
      if (keys[slot] == key) {
        prefix = codes[slot];
        continue;
      }
      emit(prefix);
      if (next < kMax) {
        keys[slot] = key;
        codes[slot] = static_cast<uint16_t>(next++);
      } else {
        emit(kClear);
        reset();
      }
      prefix = symbols[i];
    }
    emit(prefix);
    emit(kEnd);
  }
  if (acc_bits > 0) out.push_back(static_cast<uint8_t>(acc & 0xFF));
  return out;
}

}  // namespace

GifFrame quantize_frame(const Image& image) {
  if (image.format != Image::Format::RGBA8 || image.width < 1 || image.height < 1)
    throw std::invalid_argument("quantize_frame: needs a non-empty RGBA8 image");
  const int w = image.width, h = image.height;
  const std::vector<uint32_t> px = top_down_rgb(image);
  GifFrame f;
  f.width = w;
  f.height = h;
  f.indices.resize(px.size());

  // Few colours: keep them all, exactly, and index them directly.
  {
    ColourSet set(1024);
    bool few = true;
    for (uint32_t c : px) {
      set.insert(c);
      if (set.count > 256) {
        few = false;
        break;
      }
    }
    if (few) {
      std::vector<uint32_t> colours;
      for (uint32_t k : set.keys)
        if (k) colours.push_back(k - 1);
      std::sort(colours.begin(), colours.end());
      f.palette.size = static_cast<int>(colours.size());
      for (std::size_t i = 0; i < colours.size(); ++i) f.palette.rgb[i] = unpack(colours[i]);
      for (std::size_t i = 0; i < px.size(); ++i)
        f.indices[i] = static_cast<uint8_t>(std::lower_bound(colours.begin(), colours.end(), px[i]) - colours.begin());
      return f;
    }
  }

  const auto [bg, bg_count] = frequent_colour(px, w, h);
  const bool reserve = bg_count * 100 >= px.size();

  std::vector<Cell> grid(1 << 18);
  for (uint32_t c : px) {
    if (reserve && c == bg) continue;
    const uint32_t r = c & 0xFF, g = (c >> 8) & 0xFF, b = (c >> 16) & 0xFF;
    Cell& cell = grid[(r >> 2) | (g >> 2) << 6 | (b >> 2) << 12];
    ++cell.n;
    const uint32_t v[3] = {r, g, b};
    for (int k = 0; k < 3; ++k) cell.s[k] += v[k], cell.q[k] += uint64_t(v[k]) * v[k];
  }
  std::vector<Cell> cells;
  for (Cell& cell : grid)
    if (cell.n) {
      for (int k = 0; k < 3; ++k) cell.mean[k] = static_cast<float>(double(cell.s[k]) / double(cell.n));
      cells.push_back(cell);
    }
  grid = {};
  std::vector<Rgb> cut = cut_palette(cells, reserve ? 255 : 256);
  int n = 0;
  if (reserve) f.palette.rgb[n++] = unpack(bg);
  for (const Rgb& c : cut) f.palette.rgb[n++] = c;
  f.palette.size = n;

  // Serpentine Floyd–Steinberg. Background pixels are fixed: they take the exact entry and
  // neither give nor take error.
  const NearestColour nearest(f.palette);
  std::vector<float> cur(3 * (static_cast<std::size_t>(w) + 2), 0.0f), nxt(cur.size(), 0.0f);
  for (int y = 0; y < h; ++y) {
    const bool ltr = (y % 2) == 0;
    for (int i = 0; i < w; ++i) {
      const int x = ltr ? i : w - 1 - i;
      const std::size_t p = static_cast<std::size_t>(y) * w + x;
      if (reserve && px[p] == bg) {
        f.indices[p] = 0;
        continue;
      }
      const Rgb c = unpack(px[p]);
      float* e = &cur[3 * (x + 1)];
      float v[3];
      for (int k = 0; k < 3; ++k) v[k] = std::clamp(c[k] + e[k], 0.0f, 255.0f);
      const uint8_t idx = nearest(v);
      f.indices[p] = idx;
      const int d = ltr ? 1 : -1;
      for (int k = 0; k < 3; ++k) {
        const float err = v[k] - f.palette.rgb[idx][k];
        cur[3 * (x + 1 + d) + k] += err * (7.0f / 16);
        nxt[3 * (x + 1 - d) + k] += err * (3.0f / 16);
        nxt[3 * (x + 1) + k] += err * (5.0f / 16);
        nxt[3 * (x + 1 + d) + k] += err * (1.0f / 16);
      }
    }
    std::swap(cur, nxt);
    std::fill(nxt.begin(), nxt.end(), 0.0f);
  }
  return f;
}

std::vector<uint8_t> encode_gif_frame(const GifFrame& frame, int delay_centiseconds) {
  std::vector<uint8_t> out;
  // Graphic control extension: disposal "leave in place", no transparency.
  out.insert(out.end(), {0x21, 0xF9, 0x04, 0x04});
  put16(out, std::clamp(delay_centiseconds, 0, 65535));
  out.insert(out.end(), {0x00, 0x00});
  // Image descriptor with a 256-entry local colour table.
  out.push_back(0x2C);
  put16(out, 0);
  put16(out, 0);
  put16(out, frame.width);
  put16(out, frame.height);
  out.push_back(0x87);
  for (int i = 0; i < 256; ++i)
    for (int c = 0; c < 3; ++c) out.push_back(i < frame.palette.size ? frame.palette.rgb[i][c] : 0);
  out.push_back(8);  // LZW minimum code size
  const std::vector<uint8_t> data = lzw(frame.indices);
  put_blocks(out, data.data(), data.size());
  return out;
}

std::vector<uint8_t> gif_header(int width, int height, const std::string& comment) {
  std::vector<uint8_t> out = {'G', 'I', 'F', '8', '9', 'a'};
  put16(out, width);
  put16(out, height);
  out.insert(out.end(), {0x70, 0x00, 0x00});  // no global colour table, 8-bit colour resolution
  // Loop forever (the NETSCAPE2.0 application extension every viewer honours).
  out.insert(out.end(), {0x21, 0xFF, 0x0B, 'N', 'E', 'T', 'S', 'C', 'A', 'P', 'E', '2', '.', '0', 0x03, 0x01, 0x00, 0x00, 0x00});
  if (!comment.empty()) {
    out.insert(out.end(), {0x21, 0xFE});
    put_blocks(out, reinterpret_cast<const uint8_t*>(comment.data()), comment.size());
  }
  return out;
}

int gif_delay(int frame, double fps) {
  const auto at = [fps](int k) { return std::llround(100.0 * k / fps); };
  return static_cast<int>(std::max<long long>(1, at(frame + 1) - at(frame)));
}

}  // namespace surf4
