// PLY and CSV reading and writing for PointSet, written through an AtomicFile, and
// bounds-checked parsing that turns every corrupt input into a PointFileError.
#include "core/io/point_io.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <limits>
#include <memory>
#include <optional>
#include <string_view>
#include <vector>

#include "core/os/atomic_file.h"
#include "core/util/memory_budget.h"
#include "core/util/printable.h"

#ifndef SURF4_VERSION
#define SURF4_VERSION "unknown"
#endif

namespace surf4 {

// The binary readers and writers copy floats as they lie in memory.
static_assert(std::endian::native == std::endian::little, "point_io assumes a little-endian host");

namespace {

// `what` often quotes the file's own bytes (a header line, a field): escaped and cut.
[[noreturn]] void fail(const std::string& path, const std::string& what) {
  throw PointFileError(path + ": " + printable(what, 400));
}

[[noreturn]] void fail_errno(const std::string& path, const std::string& action, int err) {
  throw PointFileError(path + ": cannot " + action + ": " + std::strerror(err));
}

enum class Format { Ply, Csv };

Format format_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  const auto dot = path.find_last_of('.');
  if (dot == std::string::npos || (slash != std::string::npos && dot < slash))
    fail(path, "no file extension (use .ply or .csv)");
  std::string ext = path.substr(dot + 1);
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (ext == "ply") return Format::Ply;
  if (ext == "csv") return Format::Csv;
  fail(path, "unknown point file extension '." + path.substr(dot + 1) + "' (use .ply or .csv)");
}

void check_shape(const PointSet& ps, const std::string& path) {
  if (ps.dim < 1 || ps.tangent_dim < 0) fail(path, "cannot write a point set of dimension " + std::to_string(ps.dim));
  if (ps.data.size() % ps.stride() != 0)
    fail(path, "point set data size " + std::to_string(ps.data.size()) + " is not a multiple of " +
                   std::to_string(ps.stride()) + " floats per point");
  if (!ps.radius.empty() && ps.radius.size() != ps.size())
    fail(path, "point set has " + std::to_string(ps.radius.size()) + " radii for " + std::to_string(ps.size()) + " points");
}

std::vector<std::string> column_names(int dim, int tangent_dim) {
  std::vector<std::string> names;
  if (dim > 0 && tangent_dim >= 0) names.reserve(static_cast<std::size_t>(dim) * (1 + static_cast<std::size_t>(tangent_dim)));
  for (int a = 0; a < dim; ++a) names.push_back(coordinate_name(dim, a));
  for (int k = 1; k <= tangent_dim; ++k)
    for (int a = 0; a < dim; ++a) names.push_back(tangent_name(dim, k, a));
  return names;
}

void write_ply(const PointSet& ps, AtomicFile& out, const std::string& comment) {
  std::string header = "ply\nformat binary_little_endian 1.0\ncomment surf4 " SURF4_VERSION "\n";
  if (!comment.empty()) {
    std::string c = comment;
    std::replace(c.begin(), c.end(), '\n', ' ');
    std::replace(c.begin(), c.end(), '\r', ' ');
    header += "comment " + c + "\n";
  }
  char diag[64];
  std::snprintf(diag, sizeof diag, "%.17g", ps.leaf_diagonal);
  header += std::string("comment surf4 leaf_diagonal ") + diag + "\n";
  header += "element vertex " + std::to_string(ps.size()) + "\n";
  for (const std::string& n : column_names(ps.dim, ps.tangent_dim)) header += "property float " + n + "\n";
  if (!ps.radius.empty()) header += "property float radius\n";
  header += "end_header\n";
  out.write(header);
  if (ps.radius.empty()) {
    out.write(ps.data.data(), ps.data.size() * sizeof(float));
    return;
  }
  // With radii: each record is the point's floats, then its radius (interleaved in blocks).
  const std::size_t stride = ps.stride(), n = ps.size(), block = 1 << 14;
  std::vector<float> buf;
  for (std::size_t i0 = 0; i0 < n; i0 += block) {
    const std::size_t i1 = std::min(n, i0 + block);
    buf.clear();
    for (std::size_t i = i0; i < i1; ++i) {
      buf.insert(buf.end(), ps.point(i), ps.point(i) + stride);
      buf.push_back(ps.radius[i]);
    }
    out.write(buf.data(), buf.size() * sizeof(float));
  }
}

void write_csv(const PointSet& ps, AtomicFile& out) {
  std::string line;
  auto names = column_names(ps.dim, ps.tangent_dim);
  const bool radius = !ps.radius.empty();
  if (radius) names.push_back("radius");
  for (std::size_t i = 0; i < names.size(); ++i) line += (i ? "," : "") + names[i];
  line += '\n';
  out.write(line);
  // Shortest round-trip form (std::to_chars without precision) is at most 9 significant
  // digits for a float and reads back exactly; it is also ~10x faster than printf.
  std::vector<char> buf(1 << 20);
  std::size_t used = 0;
  const std::size_t stride = ps.stride();
  for (std::size_t i = 0; i < ps.size(); ++i) {
    if (buf.size() - used < (stride + 1) * 20) {
      out.write(buf.data(), used);
      used = 0;
    }
    const float* p = ps.point(i);
    char* c = buf.data() + used;
    char* const end = buf.data() + buf.size();
    for (std::size_t j = 0; j < stride; ++j) {
      if (j) *c++ = ',';
      c = std::to_chars(c, end, p[j]).ptr;
    }
    if (radius) {
      *c++ = ',';
      c = std::to_chars(c, end, ps.radius[i]).ptr;
    }
    *c++ = '\n';
    used = static_cast<std::size_t>(c - buf.data());
  }
  out.write(buf.data(), used);
}

// ---------------------------------------------------------------------------------------
// Reading.

// A file opened for reading; reads append to caller buffers or land directly in the
// destination, so a large PLY is read into its PointSet without an intermediate copy.
class InputFile {
 public:
  explicit InputFile(const std::string& path) : path_(path), file_(std::fopen(path.c_str(), "rb")) {
    if (!file_) fail_errno(path, "read", errno);
    struct stat st {};
    if (::fstat(::fileno(file_), &st) != 0) fail_errno(path, "read", errno);
    if (S_ISDIR(st.st_mode)) fail(path, "cannot read: is a directory");
    if (S_ISREG(st.st_mode)) size_ = static_cast<uint64_t>(st.st_size);
  }
  InputFile(const InputFile&) = delete;
  InputFile& operator=(const InputFile&) = delete;
  ~InputFile() { std::fclose(file_); }

  // The size of a regular file, nullopt for pipes and devices.
  std::optional<uint64_t> size() const { return size_; }

  // Appends up to n bytes to buf; returns how many were read (0 at the end).
  std::size_t append(std::vector<char>& buf, std::size_t n) {
    const std::size_t old = buf.size();
    buf.resize(old + n);
    const std::size_t got = std::fread(buf.data() + old, 1, n, file_);
    buf.resize(old + got);
    if (got < n && std::ferror(file_)) fail_errno(path_, "read", errno);
    return got;
  }
  // Reads to the end. A file larger than the memory surf4 may use is refused before (or, for
  // a pipe or device, while) it is read; with `lines`, so is a line over kMaxLine bytes, so
  // that /dev/zero or a binary file named .csv fails at once instead of filling memory.
  static constexpr std::size_t kMaxLine = 1 << 20;
  void append_rest(std::vector<char>& buf, bool lines = false) {
    const MemoryBudget budget = memory_budget();
    auto too_big = [&](double bytes) {
      fail(path_, "too large to read: " + std::to_string(static_cast<uint64_t>(bytes / 1e6)) + " MB or more, and " +
                      budget.source + " allows " + std::to_string(static_cast<uint64_t>(budget.bytes / 1e6)) + " MB");
    };
    if (size_ && static_cast<double>(*size_) > budget.bytes) too_big(static_cast<double>(*size_));
    if (size_ && *size_ > buf.size()) buf.reserve(static_cast<std::size_t>(*size_));
    std::size_t line_start = 0;  // where the line that is still open began
    for (;;) {
      const std::size_t old = buf.size();
      // A chunk is zero-filled before it is read into: a regular file asks for what is left
      // of it (plus a byte, to see the end), not a whole MiB for a 1 KB file.
      std::size_t chunk = std::size_t{1} << 20;
      if (size_ && *size_ >= buf.size()) chunk = std::min<std::size_t>(chunk, static_cast<std::size_t>(*size_) - buf.size() + 1);
      if (append(buf, chunk) == 0) break;
      if (static_cast<double>(buf.size()) > budget.bytes) too_big(static_cast<double>(buf.size()));
      if (!lines) continue;
      const void* nl = ::memrchr(buf.data() + old, '\n', buf.size() - old);
      if (nl) line_start = static_cast<std::size_t>(static_cast<const char*>(nl) - buf.data()) + 1;
      if (buf.size() - line_start > kMaxLine)
        fail(path_, "a line longer than 1 MiB at byte " + std::to_string(line_start) +
                        ": not a text point file (binary data, or a device such as /dev/zero?)");
    }
  }
  // Exactly n bytes into dst (the caller checked the size beforehand).
  void read_exact(void* dst, std::size_t n) {
    if (std::fread(dst, 1, n, file_) != n) {
      if (std::ferror(file_)) fail_errno(path_, "read", errno);
      fail(path_, "truncated: the file ended while reading (did it change?)");
    }
  }

 private:
  std::string path_;
  std::FILE* file_;
  std::optional<uint64_t> size_;
};

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t' || s.front() == '\r')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t' || s.back() == '\r')) s.remove_suffix(1);
  return s;
}

std::vector<std::string_view> split_words(std::string_view s) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t' || s[i] == '\r')) ++i;
    const std::size_t start = i;
    while (i < s.size() && s[i] != ' ' && s[i] != '\t' && s[i] != '\r') ++i;
    if (i > start) words.push_back(s.substr(start, i - start));
  }
  return words;
}

// Parses a whole token as a number of type T (float, double, or an integer).
template <typename T>
bool parse_number(std::string_view s, T& value) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  const auto r = std::from_chars(s.data(), s.data() + s.size(), value);
  return r.ec == std::errc() && r.ptr == s.data() + s.size();
}

// Names in one of the two schemes: letters (x y z w, t1x ...) or numbers (x1 .., t1_1 ..).
// Built with append, not operator+: GCC 12 warns falsely (-Wrestrict) on
// "literal" + std::string&& at -O3.
std::string coord_name(bool numbered, int axis) {
  static const char* letters[] = {"x", "y", "z", "w"};
  if (!numbered) return letters[axis];
  std::string s = "x";
  s.append(std::to_string(axis + 1));
  return s;
}

std::string tan_name(bool numbered, int k, int axis) {
  std::string s = "t";
  s.append(std::to_string(k));
  if (!numbered) {
    s.append(coord_name(false, axis));
  } else {
    s.append("_");
    s.append(std::to_string(axis + 1));
  }
  return s;
}

// Maps vertex property / CSV column names to PointSet slots; decides dim and tangent_dim.
struct Layout {
  int dim = 0, tangent_dim = 0;
  bool radius = false;    // a `radius` property: read into the slot after the point's floats
  std::vector<int> slot;  // per property: index within a point's stride, or -1 (ignored)
  // Floats read per point: the point's, plus its radius when there is one.
  std::size_t read_stride() const { return static_cast<std::size_t>(dim) * (1 + tangent_dim) + (radius ? 1 : 0); }
};

Layout map_names(const std::vector<std::string>& names, const std::string& path, const char* what) {
  auto find = [&](const std::string& n) {
    return std::find(names.begin(), names.end(), n) != names.end();
  };
  for (std::size_t i = 0; i < names.size(); ++i)
    for (std::size_t j = i + 1; j < names.size(); ++j)
      if (names[i] == names[j] && !names[i].empty()) fail(path, std::string("duplicate ") + what + " '" + names[i] + "'");
  Layout L;
  const bool numbered = !find("x") && find("x1");
  if (numbered) {
    while (L.dim < 64 && find(coord_name(true, L.dim))) ++L.dim;
    // As x needs y in the letter scheme: a lone x1 is not a point set of dimension 1.
    if (L.dim < 2) fail(path, std::string("no ") + what + " named x2 beside x1 (coordinates x1..xn need n >= 2)");
  } else {
    if (!find("x") || !find("y")) {
      std::string found;
      for (const auto& n : names) found += (found.empty() ? "" : " ") + n;
      fail(path, std::string("no ") + what + " named x and y (the coordinates); found: " +
                     (found.empty() ? "none" : found));
    }
    L.dim = 2;
    if (find("z")) {
      L.dim = 3;
      if (find("w")) L.dim = 4;
    }
  }
  for (int k = 1;; ++k) {
    int present = 0;
    std::string missing;
    for (int a = 0; a < L.dim; ++a) {
      if (find(tan_name(numbered, k, a))) ++present;
      else if (missing.empty()) missing = tan_name(numbered, k, a);
    }
    if (present == 0) break;
    if (present < L.dim)
      fail(path, "incomplete tangent vector " + std::to_string(k) + ": " + what + " '" + missing + "' is missing");
    L.tangent_dim = k;
  }
  L.slot.assign(names.size(), -1);
  for (std::size_t i = 0; i < names.size(); ++i) {
    for (int a = 0; a < L.dim; ++a) {
      if (names[i] == coord_name(numbered, a)) L.slot[i] = a;
      for (int k = 1; k <= L.tangent_dim; ++k)
        if (names[i] == tan_name(numbered, k, a)) L.slot[i] = L.dim * k + a;
    }
    if (names[i] == "radius") {
      L.radius = true;
      L.slot[i] = L.dim * (1 + L.tangent_dim);
    }
  }
  return L;
}

// Points read with a radius slot after each point's floats: the radii moved into
// PointSet::radius (each finite and >= 0, or the file is refused), the data compacted.
PointSet split_radius(PointSet ps, const Layout& L, const std::string& path) {
  if (!L.radius) return ps;
  const std::size_t wide = L.read_stride(), stride = wide - 1, n = ps.data.size() / wide;
  ps.radius.resize(n);
  float* d = ps.data.data();
  for (std::size_t i = 0; i < n; ++i) {
    const float r = d[i * wide + stride];
    if (!(r >= 0.0f) || !std::isfinite(r)) {
      char text[32];
      std::snprintf(text, sizeof text, "%g", static_cast<double>(r));
      fail(path, "point " + std::to_string(i) + ": radius " + text + " is not a finite number >= 0");
    }
    ps.radius[i] = r;
    std::memmove(d + i * stride, d + i * wide, stride * sizeof(float));
  }
  ps.data.resize(n * stride);
  return ps;
}

enum class PlyType { Int8, UInt8, Int16, UInt16, Int32, UInt32, Float32, Float64 };

std::optional<PlyType> ply_type(std::string_view s) {
  if (s == "char" || s == "int8") return PlyType::Int8;
  if (s == "uchar" || s == "uint8") return PlyType::UInt8;
  if (s == "short" || s == "int16") return PlyType::Int16;
  if (s == "ushort" || s == "uint16") return PlyType::UInt16;
  if (s == "int" || s == "int32") return PlyType::Int32;
  if (s == "uint" || s == "uint32") return PlyType::UInt32;
  if (s == "float" || s == "float32") return PlyType::Float32;
  if (s == "double" || s == "float64") return PlyType::Float64;
  return std::nullopt;
}

std::size_t type_size(PlyType t) {
  switch (t) {
    case PlyType::Int8: case PlyType::UInt8: return 1;
    case PlyType::Int16: case PlyType::UInt16: return 2;
    case PlyType::Int32: case PlyType::UInt32: case PlyType::Float32: return 4;
    case PlyType::Float64: return 8;
  }
  return 0;
}

template <typename T>
T load(const char* p) {
  T v;
  std::memcpy(&v, p, sizeof v);
  return v;
}

// Binary value at p as float (doubles rounded to nearest; integers converted).
float binary_value(PlyType t, const char* p) {
  switch (t) {
    case PlyType::Int8: return static_cast<float>(load<int8_t>(p));
    case PlyType::UInt8: return static_cast<float>(load<uint8_t>(p));
    case PlyType::Int16: return static_cast<float>(load<int16_t>(p));
    case PlyType::UInt16: return static_cast<float>(load<uint16_t>(p));
    case PlyType::Int32: return static_cast<float>(load<int32_t>(p));
    case PlyType::UInt32: return static_cast<float>(load<uint32_t>(p));
    case PlyType::Float32: return load<float>(p);
    case PlyType::Float64: return static_cast<float>(load<double>(p));
  }
  return 0;
}

// A list's element count, which must be a non-negative integer.
bool binary_count(PlyType t, const char* p, uint64_t& n) {
  int64_t v;
  switch (t) {
    case PlyType::Int8: v = load<int8_t>(p); break;  // NOLINT(bugprone-signed-char-misuse): PLY int8 is signed; sign extension is meant
    case PlyType::UInt8: v = load<uint8_t>(p); break;
    case PlyType::Int16: v = load<int16_t>(p); break;
    case PlyType::UInt16: v = load<uint16_t>(p); break;
    case PlyType::Int32: v = load<int32_t>(p); break;
    case PlyType::UInt32: v = load<uint32_t>(p); break;
    default: return false;  // float counts are not allowed
  }
  if (v < 0) return false;
  n = static_cast<uint64_t>(v);
  return true;
}

// ASCII token as float: parsed in the property's own type, so float text reads back to
// the same float (no double rounding through double).
bool ascii_value(PlyType t, std::string_view s, float& out) {
  switch (t) {
    case PlyType::Float32: return parse_number(s, out);
    case PlyType::Float64: {
      double d;
      if (!parse_number(s, d)) return false;
      out = static_cast<float>(d);
      return true;
    }
    default: {
      long long v;
      if (!parse_number(s, v)) return false;
      out = static_cast<float>(v);
      return true;
    }
  }
}

struct PlyProperty {
  std::string name;
  PlyType type;
  bool is_list = false;
  PlyType count_type = PlyType::UInt8;
};

struct PlyElement {
  std::string name;
  uint64_t count = 0;
  std::vector<PlyProperty> props;
};

struct PlyHeader {
  bool ascii = false;
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;
  double leaf_diagonal = 0.0;
};

// Parses the header at the start of `file`; nullopt when the buffer ends before the
// end_header line (the caller reads more and tries again, or reports it).
std::optional<PlyHeader> parse_ply_header(const std::vector<char>& file, const std::string& path) {
  PlyHeader h;
  std::size_t pos = 0;
  int line_no = 0;
  bool have_format = false;
  auto next_line = [&](std::string_view& line) {
    const auto* begin = file.data() + pos;
    const auto* nl = static_cast<const char*>(std::memchr(begin, '\n', file.size() - pos));
    if (!nl) return false;
    line = std::string_view(begin, static_cast<std::size_t>(nl - begin));
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    pos = static_cast<std::size_t>(nl - file.data()) + 1;
    ++line_no;
    return true;
  };
  std::string_view line;
  if (file.size() < 3 || std::memcmp(file.data(), "ply", 3) != 0) fail(path, "not a PLY file (the first line is not 'ply')");
  if (!next_line(line)) return std::nullopt;
  if (trim(line) != "ply") fail(path, "not a PLY file (the first line is not 'ply')");
  auto bad = [&](const std::string& what) {
    fail(path, "bad PLY header, line " + std::to_string(line_no) + ": " + what + ": '" + std::string(line) + "'");
  };
  for (;;) {
    if (!next_line(line)) return std::nullopt;
    const auto words = split_words(line);
    if (words.empty()) continue;
    const std::string_view key = words[0];
    if (key == "comment") {
      if (words.size() == 4 && words[1] == "surf4" && words[2] == "leaf_diagonal" &&
          !parse_number(words[3], h.leaf_diagonal))
        bad("malformed leaf_diagonal");
      continue;
    }
    if (key == "obj_info") continue;
    if (key == "format") {
      if (words.size() != 3 || words[2] != "1.0") bad("expected 'format <type> 1.0'");
      if (words[1] == "ascii") h.ascii = true;
      else if (words[1] == "binary_little_endian") h.ascii = false;
      else if (words[1] == "binary_big_endian") bad("binary_big_endian PLY is not supported");
      else bad("unknown format");
      have_format = true;
      continue;
    }
    if (!have_format && key != "end_header") bad("expected the 'format' line first");
    if (key == "element") {
      PlyElement e;
      if (words.size() != 3 || !parse_number(words[2], e.count)) bad("expected 'element <name> <count>'");
      e.name = std::string(words[1]);
      h.elements.push_back(std::move(e));
    } else if (key == "property") {
      if (h.elements.empty()) bad("property before any element");
      PlyProperty p;
      if (words.size() == 5 && words[1] == "list") {
        const auto ct = ply_type(words[2]), it = ply_type(words[3]);
        if (!ct || !it) bad("unknown property type");
        if (*ct == PlyType::Float32 || *ct == PlyType::Float64) bad("list count must be an integer type");
        p.is_list = true;
        p.count_type = *ct;
        p.type = *it;
        p.name = std::string(words[4]);
      } else if (words.size() == 3) {
        const auto t = ply_type(words[1]);
        if (!t) bad("unknown property type");
        p.type = *t;
        p.name = std::string(words[2]);
      } else {
        bad("expected 'property <type> <name>' or 'property list <type> <type> <name>'");
      }
      h.elements.back().props.push_back(std::move(p));
    } else if (key == "end_header") {
      if (!have_format) bad("no 'format' line");
      break;
    } else {
      bad("unknown header keyword");
    }
  }
  h.data_offset = pos;
  return h;
}

// Multiplies with overflow detection.
bool mul_ok(uint64_t a, uint64_t b, uint64_t& r) { return !__builtin_mul_overflow(a, b, &r); }

PointSet read_ply(const std::string& path) {
  InputFile in(path);
  std::vector<char> file;
  std::optional<PlyHeader> header;
  constexpr std::size_t kMaxHeader = 1 << 20;
  for (;;) {
    const bool more = file.size() < kMaxHeader && in.append(file, 1 << 16) > 0;
    if ((header = parse_ply_header(file, path))) break;
    if (!more)
      fail(path, file.size() >= kMaxHeader ? "bad PLY header: no 'end_header' line in the first 1 MiB"
                                           : "bad PLY header: no 'end_header' line (truncated file?)");
  }
  const PlyHeader& h = *header;
  const PlyElement* vertex = nullptr;
  for (const PlyElement& e : h.elements)
    if (e.name == "vertex") {
      if (vertex) fail(path, "more than one 'vertex' element");
      vertex = &e;
    }
  if (!vertex) fail(path, "no 'vertex' element in the PLY header");
  std::vector<std::string> names;
  for (const PlyProperty& p : vertex->props) names.push_back(p.is_list ? "" : p.name);
  const Layout L = map_names(names, path, "vertex property");

  PointSet ps;
  ps.dim = L.dim;
  ps.tangent_dim = L.tangent_dim;
  ps.leaf_diagonal = h.leaf_diagonal;
  const std::size_t stride = L.read_stride();

  // surf4's own files: one element of float properties in PointSet order. Its bytes are
  // the PointSet, read bit for bit straight into place.
  const bool own_layout = !h.ascii && h.elements.size() == 1 && in.size() && [&] {
    for (std::size_t i = 0; i < vertex->props.size(); ++i)
      if (vertex->props[i].is_list || vertex->props[i].type != PlyType::Float32 || L.slot[i] != static_cast<int>(i))
        return false;
    return vertex->props.size() == stride;
  }();
  if (own_layout) {
    const uint64_t have = *in.size() - h.data_offset;
    uint64_t bytes = 0;
    if (!mul_ok(vertex->count, stride * sizeof(float), bytes) || bytes > have)
      fail(path, "truncated: the header declares " + std::to_string(vertex->count) + " 'vertex' records (" +
                     std::to_string(stride * sizeof(float)) + " bytes each) but only " + std::to_string(have) +
                     " bytes of data remain");
    if (bytes < have) fail(path, std::to_string(have - bytes) + " bytes after the data the header declares (wrong counts?)");
    ps.data.resize(static_cast<std::size_t>(vertex->count) * stride);
    const std::size_t buffered = std::min<std::size_t>(file.size() - h.data_offset, static_cast<std::size_t>(bytes));
    char* dst = reinterpret_cast<char*>(ps.data.data());
    if (buffered) std::memcpy(dst, file.data() + h.data_offset, buffered);
    in.read_exact(dst + buffered, static_cast<std::size_t>(bytes) - buffered);
    return split_radius(std::move(ps), L, path);
  }

  in.append_rest(file, h.ascii);
  const char* const end = file.data() + file.size();
  const char* p = file.data() + h.data_offset;
  const std::size_t remaining = static_cast<std::size_t>(end - p);

  if (!h.ascii) {
    for (const PlyElement& e : h.elements) {
      const bool scalar = std::none_of(e.props.begin(), e.props.end(), [](const PlyProperty& q) { return q.is_list; });
      if (scalar) {
        uint64_t record = 0, bytes = 0;
        for (const PlyProperty& q : e.props) record += type_size(q.type);
        if (!mul_ok(record, e.count, bytes) || bytes > static_cast<uint64_t>(end - p))
          fail(path, "truncated: the header declares " + std::to_string(e.count) + " '" + e.name +
                         "' records (" + std::to_string(record) + " bytes each) but only " +
                         std::to_string(end - p) + " bytes of data remain");
        if (&e == vertex) {
          ps.data.resize(static_cast<std::size_t>(e.count) * stride);
          const bool exact = record == stride * sizeof(float) && [&] {
            for (std::size_t i = 0; i < e.props.size(); ++i)
              if (e.props[i].type != PlyType::Float32 || L.slot[i] != static_cast<int>(i)) return false;
            return true;
          }();
          if (exact) {
            // surf4's own layout: the bytes are the PointSet, copied bit for bit.
            if (bytes) std::memcpy(ps.data.data(), p, static_cast<std::size_t>(bytes));
          } else {
            std::vector<std::size_t> offset(e.props.size());
            std::size_t o = 0;
            for (std::size_t i = 0; i < e.props.size(); ++i) offset[i] = o, o += type_size(e.props[i].type);
            for (uint64_t v = 0; v < e.count; ++v) {
              const char* r = p + v * record;
              float* dst = ps.data.data() + v * stride;
              for (std::size_t i = 0; i < e.props.size(); ++i)
                if (L.slot[i] >= 0) dst[L.slot[i]] = binary_value(e.props[i].type, r + offset[i]);
            }
          }
        }
        p += bytes;
      } else {
        // Records of varying size: walk them one property at a time.
        if (&e == vertex) {
          if (e.count > remaining) fail(path, "truncated: the header declares " + std::to_string(e.count) +
                                                  " vertices but only " + std::to_string(remaining) + " bytes of data remain");
          ps.data.resize(static_cast<std::size_t>(e.count) * stride);
        }
        for (uint64_t v = 0; v < e.count; ++v) {
          for (std::size_t i = 0; i < e.props.size(); ++i) {
            const PlyProperty& q = e.props[i];
            auto truncated = [&] {
              fail(path, "truncated: '" + e.name + "' record " + std::to_string(v) + " of " +
                             std::to_string(e.count) + " ends past the end of the file");
            };
            if (q.is_list) {
              uint64_t n = 0, bytes = 0;
              if (static_cast<std::size_t>(end - p) < type_size(q.count_type)) truncated();
              if (!binary_count(q.count_type, p, n))
                fail(path, "negative list length in '" + e.name + "' record " + std::to_string(v));
              p += type_size(q.count_type);
              if (!mul_ok(n, type_size(q.type), bytes) || bytes > static_cast<uint64_t>(end - p)) truncated();
              p += bytes;
            } else {
              if (static_cast<std::size_t>(end - p) < type_size(q.type)) truncated();
              if (&e == vertex && L.slot[i] >= 0) ps.data[v * stride + L.slot[i]] = binary_value(q.type, p);
              p += type_size(q.type);
            }
          }
        }
      }
    }
    if (p != end)
      fail(path, std::to_string(end - p) + " bytes after the data the header declares (wrong counts?)");
    return split_radius(std::move(ps), L, path);
  }

  // ASCII: one record per line.
  int64_t line_no = 0;
  for (const char* q = file.data(); q < file.data() + h.data_offset; ++q) line_no += *q == '\n';
  auto next_line = [&](std::string_view& line) {
    while (p < end) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      const char* stop = nl ? nl : end;
      line = std::string_view(p, static_cast<std::size_t>(stop - p));
      p = nl ? nl + 1 : end;
      ++line_no;
      if (!trim(line).empty()) return true;
    }
    return false;
  };
  for (const PlyElement& e : h.elements) {
    if (&e == vertex) {
      // Every record needs at least two bytes per property ("0 "): reject absurd counts
      // before allocating.
      uint64_t min_bytes = 0;
      if (!mul_ok(e.count, 2 * std::max<std::size_t>(1, e.props.size()), min_bytes) || min_bytes > remaining + 1)
        fail(path, "truncated: the header declares " + std::to_string(e.count) + " vertices but the file is too short");
      ps.data.resize(static_cast<std::size_t>(e.count) * stride);
    }
    for (uint64_t v = 0; v < e.count; ++v) {
      std::string_view line;
      if (!next_line(line))
        fail(path, "truncated: the header declares " + std::to_string(e.count) + " '" + e.name +
                       "' records, the file ends after " + std::to_string(v));
      const auto words = split_words(line);
      std::size_t w = 0;
      auto bad_line = [&](const std::string& what) {
        fail(path, "line " + std::to_string(line_no) + ": " + what);
      };
      for (std::size_t i = 0; i < e.props.size(); ++i) {
        const PlyProperty& q = e.props[i];
        if (q.is_list) {
          uint64_t n = 0;
          if (w >= words.size() || !parse_number(words[w], n)) bad_line("missing or malformed list length");
          ++w;
          if (n > words.size() - w) bad_line("list shorter than its length");
          w += static_cast<std::size_t>(n);
        } else {
          float value;
          if (w >= words.size()) bad_line("expected " + std::to_string(e.props.size()) + " values, found " + std::to_string(words.size()));
          if (!ascii_value(q.type, words[w], value)) bad_line("malformed number '" + std::string(words[w]) + "' for '" + q.name + "'");
          if (&e == vertex && L.slot[i] >= 0) ps.data[v * stride + L.slot[i]] = value;
          ++w;
        }
      }
      if (w != words.size()) bad_line("more values than the header declares");
    }
  }
  std::string_view extra;
  if (next_line(extra)) fail(path, "line " + std::to_string(line_no) + ": data after the records the header declares (wrong counts?)");
  return split_radius(std::move(ps), L, path);
}

PointSet read_csv(const std::string& path) {
  InputFile in(path);
  std::vector<char> file;
  in.append_rest(file, true);
  const char* p = file.data();
  const char* const end = p + file.size();
  int64_t line_no = 0;
  auto next_line = [&](std::string_view& line) {
    while (p < end) {
      const char* nl = static_cast<const char*>(std::memchr(p, '\n', static_cast<std::size_t>(end - p)));
      const char* stop = nl ? nl : end;
      line = trim(std::string_view(p, static_cast<std::size_t>(stop - p)));
      p = nl ? nl + 1 : end;
      ++line_no;
      if (!line.empty()) return true;
    }
    return false;
  };
  auto split = [](std::string_view line, std::vector<std::string_view>& fields) {
    fields.clear();
    std::size_t start = 0;
    for (;;) {
      const std::size_t comma = line.find(',', start);
      fields.push_back(trim(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
      if (comma == std::string_view::npos) break;
      start = comma + 1;
    }
  };
  std::string_view line;
  if (!next_line(line)) fail(path, "empty CSV file (expected a header line such as x,y,z,w,...)");
  std::vector<std::string_view> fields;
  split(line, fields);
  std::vector<std::string> names(fields.begin(), fields.end());
  const Layout L = map_names(names, path, "column");
  PointSet ps;
  ps.dim = L.dim;
  ps.tangent_dim = L.tangent_dim;
  const std::size_t stride = L.read_stride();
  // A reservation from the size (a field takes 4 bytes or more in practice) avoids most
  // regrowth; it never exceeds the file's own size in bytes.
  ps.data.reserve(file.size() / (4 * names.size() + 1) * stride);
  std::vector<float> row(stride);
  while (next_line(line)) {
    split(line, fields);
    if (fields.size() != names.size())
      fail(path, "line " + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                     " fields, the header has " + std::to_string(names.size()));
    for (std::size_t i = 0; i < fields.size(); ++i) {
      if (L.slot[i] < 0) continue;
      float v;
      if (!parse_number(fields[i], v))
        fail(path, "line " + std::to_string(line_no) + ": malformed number '" + std::string(fields[i]) +
                       "' in column '" + names[i] + "'");
      row[L.slot[i]] = v;
    }
    ps.data.insert(ps.data.end(), row.begin(), row.end());
  }
  return split_radius(std::move(ps), L, path);
}

}  // namespace

std::string coordinate_name(int dim, int axis) { return coord_name(dim > 4, axis); }
std::string tangent_name(int dim, int k, int axis) { return tan_name(dim > 4, k, axis); }

void write_points(const PointSet& points, const std::string& path, const std::string& comment) {
  const Format f = format_of(path);
  check_shape(points, path);
  AtomicFile out(path);
  if (f == Format::Ply) write_ply(points, out, comment);
  else write_csv(points, out);
  out.commit();
}

PointSet read_points(const std::string& path) {
  return format_of(path) == Format::Ply ? read_ply(path) : read_csv(path);
}

}  // namespace surf4
