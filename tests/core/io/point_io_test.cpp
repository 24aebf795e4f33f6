// Tests of core/io/point_io: exact PLY and CSV round trips, foreign PLY files, every kind of
// corrupt input (each one a PointFileError, never a crash), and atomic, checked writes.
#include "core/io/point_io.h"

#include <gtest/gtest.h>
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace surf4 {
namespace {

class PointIoTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "surf4_point_io_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    for (const auto& name : list()) ::unlink((dir_ + "/" + name).c_str());
    ::chmod(dir_.c_str(), 0755);
    ::rmdir(dir_.c_str());
  }
  std::string path(const std::string& name) const { return dir_ + "/" + name; }
  std::vector<std::string> list() const {
    std::vector<std::string> names;
    if (DIR* d = ::opendir(dir_.c_str())) {
      while (dirent* e = ::readdir(d))
        if (std::strcmp(e->d_name, ".") && std::strcmp(e->d_name, "..")) names.push_back(e->d_name);
      ::closedir(d);
    }
    return names;
  }
  static void write_bytes(const std::string& p, const std::string& bytes) {
    std::ofstream f(p, std::ios::binary);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  static std::string read_bytes(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    std::ostringstream s;
    s << f.rdbuf();
    return s.str();
  }
  std::string dir_;
};

PointSet random_points(int dim, int tangent_dim, std::size_t n, uint32_t seed) {
  PointSet ps;
  ps.dim = dim;
  ps.tangent_dim = tangent_dim;
  ps.leaf_diagonal = 0.0625 + 1e-17 * seed;  // a double that %.6g would not keep
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> u(-2.0f, 2.0f);
  ps.data.resize(n * ps.stride());
  for (float& v : ps.data) v = u(rng);
  return ps;
}

// Finite floats of every kind: zeros of both signs, subnormals, extremes, infinities.
void add_special_values(PointSet& ps) {
  const float specials[] = {0.0f, -0.0f, std::numeric_limits<float>::denorm_min(),
                            -std::numeric_limits<float>::denorm_min(), std::numeric_limits<float>::min(),
                            std::numeric_limits<float>::max(), -std::numeric_limits<float>::max(),
                            std::numeric_limits<float>::infinity(), -std::numeric_limits<float>::infinity(),
                            1.0f / 3.0f, 0.1f, 16777217.0f, 1e-30f, std::nextafter(1.0f, 2.0f)};
  for (std::size_t i = 0; i < std::size(specials) && i < ps.data.size(); ++i) ps.data[i] = specials[i];
}

bool same_bits(const PointSet& a, const PointSet& b) {
  return a.dim == b.dim && a.tangent_dim == b.tangent_dim && a.data.size() == b.data.size() &&
         (a.data.empty() || std::memcmp(a.data.data(), b.data.data(), a.data.size() * sizeof(float)) == 0);
}

std::string ply_header_of(const std::string& bytes) {
  return bytes.substr(0, bytes.find("end_header\n") + 11);
}

TEST_F(PointIoTest, PlyRoundTripIsBitExact) {
  PointSet ps = random_points(4, 2, 5000, 1);
  add_special_values(ps);
  // A NaN with a payload must survive too: the binary path copies bits.
  uint32_t nan_bits = 0x7fc01234u;
  std::memcpy(&ps.data[20], &nan_bits, 4);
  write_points(ps, path("p.ply"), "surf4 sample --preset a -o p.ply");
  const PointSet back = read_points(path("p.ply"));
  EXPECT_TRUE(same_bits(ps, back));
  EXPECT_EQ(back.leaf_diagonal, ps.leaf_diagonal);
  EXPECT_EQ(back.size(), 5000u);
  // The file is exactly header + 48 bytes per point, and the header says what it is.
  const std::string bytes = read_bytes(path("p.ply"));
  const std::string header = ply_header_of(bytes);
  EXPECT_EQ(bytes.size(), header.size() + 5000 * 48);
  EXPECT_EQ(header.rfind("ply\nformat binary_little_endian 1.0\ncomment surf4 ", 0), 0u) << header;
  EXPECT_NE(header.find("comment surf4 sample --preset a -o p.ply\n"), std::string::npos);
  EXPECT_NE(header.find("element vertex 5000\n"), std::string::npos);
  EXPECT_NE(header.find("property float x\nproperty float y\nproperty float z\nproperty float w\n"
                        "property float t1x\nproperty float t1y\nproperty float t1z\nproperty float t1w\n"
                        "property float t2x\nproperty float t2y\nproperty float t2z\nproperty float t2w\n"
                        "end_header\n"),
            std::string::npos)
      << header;
  EXPECT_TRUE(list().size() == 1) << "temporary file left behind";
}

TEST_F(PointIoTest, PlyCommentNewlinesCannotBreakTheHeader) {
  const PointSet ps = random_points(4, 2, 3, 2);
  write_points(ps, path("c.ply"), "line one\nelement vertex 99\nend_header");
  const PointSet back = read_points(path("c.ply"));
  EXPECT_TRUE(same_bits(ps, back));
}

TEST_F(PointIoTest, PlyRoundTripOtherDimensions) {
  for (auto [dim, tdim] : {std::pair{3, 1}, {2, 1}, {3, 2}, {6, 2}, {5, 3}, {4, 0}}) {
    const PointSet ps = random_points(dim, tdim, 100, 3);
    write_points(ps, path("d.ply"));
    const PointSet back = read_points(path("d.ply"));
    EXPECT_TRUE(same_bits(ps, back)) << dim << " " << tdim;
  }
  // Names for n > 4 follow x1..xn and t{k}_{i}.
  write_points(random_points(6, 2, 1, 4), path("six.ply"));
  const std::string header = ply_header_of(read_bytes(path("six.ply")));
  EXPECT_NE(header.find("property float x6\nproperty float t1_1\n"), std::string::npos) << header;
  EXPECT_NE(header.find("property float t2_6\nend_header"), std::string::npos) << header;
}

TEST_F(PointIoTest, EmptyPointSetRoundTrips) {
  PointSet ps;
  write_points(ps, path("e.ply"));
  write_points(ps, path("e.csv"));
  for (const char* name : {"e.ply", "e.csv"}) {
    const PointSet back = read_points(path(name));
    EXPECT_EQ(back.dim, 4);
    EXPECT_EQ(back.tangent_dim, 2);
    EXPECT_TRUE(back.empty());
  }
}

TEST_F(PointIoTest, CsvRoundTripIsExactForFloats) {
  PointSet ps = random_points(4, 2, 3000, 5);
  add_special_values(ps);
  write_points(ps, path("p.CSV"));  // the extension is case-insensitive
  const PointSet back = read_points(path("p.CSV"));
  EXPECT_TRUE(same_bits(ps, back));
  EXPECT_EQ(back.leaf_diagonal, 0.0);  // CSV does not carry it
  const std::string text = read_bytes(path("p.CSV"));
  EXPECT_EQ(text.rfind("x,y,z,w,t1x,t1y,t1z,t1w,t2x,t2y,t2z,t2w\n", 0), 0u);
  // 3000 points + header, one line each.
  EXPECT_EQ(std::count(text.begin(), text.end(), '\n'), 3001);
  // No value needs more than 9 significant digits.
  std::istringstream lines(text);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    std::istringstream fields(line);
    std::string f;
    while (std::getline(fields, f, ',')) {
      // Significant digits: those of the mantissa after any leading zeros.
      const std::string mant = f.substr(0, f.find_first_of("eE"));
      int digits = 0;
      bool leading = true;
      for (char c : mant) {
        if (c == '0' && leading) continue;
        if (std::isdigit(static_cast<unsigned char>(c))) leading = false, ++digits;
      }
      ASSERT_LE(digits, 9) << f;
    }
  }
}

TEST_F(PointIoTest, CsvColumnsInAnyOrderWithSpaces) {
  write_bytes(path("o.csv"), " w , z,y,x, extra\r\n1,2,3,4,99\r\n\r\n5,6,7,8.5,0\n");
  const PointSet ps = read_points(path("o.csv"));
  EXPECT_EQ(ps.dim, 4);
  EXPECT_EQ(ps.tangent_dim, 0);
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(std::vector<float>(ps.data.begin(), ps.data.end()), (std::vector<float>{4, 3, 2, 1, 8.5f, 7, 6, 5}));
}

TEST_F(PointIoTest, ForeignAsciiPlyWithDoublesAndOtherElements) {
  write_bytes(path("a.ply"),
              "ply\r\nformat ascii 1.0\r\ncomment made by hand\r\nobj_info nothing\r\n"
              "element vertex 3\r\nproperty double x\r\nproperty double y\r\nproperty double z\r\n"
              "property double w\r\nproperty uchar red\r\n"
              "element face 1\r\nproperty list uchar int vertex_indices\r\nend_header\r\n"
              "0.1 -2 3e-1 +4 255\r\n1 2 3 4 0\r\n-1.5 0 0 0.30000000000000004 7\r\n3 0 1 2\r\n");
  const PointSet ps = read_points(path("a.ply"));
  EXPECT_EQ(ps.dim, 4);
  EXPECT_EQ(ps.tangent_dim, 0);  // no tangents in the file: positions only, none invented
  ASSERT_EQ(ps.size(), 3u);
  EXPECT_EQ(ps.data[0], 0.1f);  // double rounded to the nearest float
  EXPECT_EQ(ps.data[2], 0.3f);
  EXPECT_EQ(ps.data[3], 4.0f);
  EXPECT_EQ(ps.data[11], 0.3f);
}

std::string le_double(double d) {
  std::string s(8, '\0');
  std::memcpy(s.data(), &d, 8);
  return s;
}
std::string le_float(float f) {
  std::string s(4, '\0');
  std::memcpy(s.data(), &f, 4);
  return s;
}

TEST_F(PointIoTest, ForeignBinaryPlyWithListsAndPartialTangents) {
  // A face element *before* the vertices, with lists, and vertex properties in a foreign
  // order: the reader must walk the lists and map the names.
  std::string bytes =
      "ply\nformat binary_little_endian 1.0\nelement face 2\nproperty list uchar int vertex_indices\n"
      "element vertex 2\nproperty float w\nproperty double x\nproperty float y\nproperty float z\n"
      "property short s\n"
      "property float t1x\nproperty float t1y\nproperty float t1z\nproperty float t1w\nend_header\n";
  bytes += std::string("\x02", 1) + std::string(8, '\x01');
  bytes += std::string("\x00", 1);
  for (int v = 0; v < 2; ++v) {
    bytes += le_float(4.0f + v) + le_double(1.0 + v) + le_float(2.0f + v) + le_float(3.0f + v) + std::string(2, '\x7f');
    for (int a = 0; a < 4; ++a) bytes += le_float(0.5f * a + v);
  }
  write_bytes(path("b.ply"), bytes);
  const PointSet ps = read_points(path("b.ply"));
  EXPECT_EQ(ps.dim, 4);
  EXPECT_EQ(ps.tangent_dim, 1);
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(std::vector<float>(ps.data.begin(), ps.data.begin() + 8), (std::vector<float>{1, 2, 3, 4, 0, 0.5f, 1, 1.5f}));
  EXPECT_EQ(std::vector<float>(ps.data.begin() + 8, ps.data.end()), (std::vector<float>{2, 3, 4, 5, 1, 1.5f, 2, 2.5f}));
  // An ordinary 3-D cloud reads as dim 3.
  write_bytes(path("xyz.ply"), "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\n"
                               "property float z\nend_header\n1 2 3\n");
  EXPECT_EQ(read_points(path("xyz.ply")).dim, 3);
}

// Every corrupt file must give a PointFileError whose message names the file and contains
// `what`.
void expect_error(const std::string& p, const std::string& what) {
  try {
    (void)read_points(p);
    ADD_FAILURE() << "no error for " << p << " (expected '" << what << "')";
  } catch (const PointFileError& e) {
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << "expected '" << what << "' in: " << msg;
  }
}

TEST_F(PointIoTest, CorruptPlyHeaders) {
  const std::string good_props =
      "element vertex 1\nproperty float x\nproperty float y\nproperty float z\nproperty float w\nend_header\n";
  const std::string body = le_float(1) + le_float(2) + le_float(3) + le_float(4);
  struct Case {
    std::string bytes, what;
  } cases[] = {
      {"", "not a PLY file"},
      {"PNG\x89\nstuff", "not a PLY file"},
      {"plyx\nformat ascii 1.0\n", "not a PLY file"},
      {"ply\nformat binary_big_endian 1.0\n" + good_props + body, "binary_big_endian"},
      {"ply\nformat binary_little_endian 2.0\n" + good_props + body, "format"},
      {"ply\nformat nonsense 1.0\n" + good_props + body, "unknown format"},
      {"ply\n" + good_props + body, "format"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\n", "no 'end_header'"},
      {"ply\nformat ascii 1.0\nelement vertex -1\nend_header\n", "element"},
      {"ply\nformat ascii 1.0\nelement vertex 1x\nend_header\n", "element"},
      {"ply\nformat ascii 1.0\nproperty float x\nend_header\n", "property before any element"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty half x\nend_header\n", "unknown property type"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty list float float x\nend_header\n", "integer"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nbogus\nend_header\n", "unknown header keyword"},
      {"ply\nformat ascii 1.0\nelement face 0\nend_header\n", "no 'vertex' element"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float z\nproperty float w\nend_header\n1 2\n", "x and y"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float x\nproperty float y\nend_header\n",
       "duplicate"},
      {"ply\nformat ascii 1.0\nelement vertex 1\nproperty float x\nproperty float y\nproperty float t1x\n"
       "end_header\n1 2 3\n",
       "'t1y' is missing"},
      {"ply\nformat ascii 1.0\ncomment surf4 leaf_diagonal abc\n" + good_props, "leaf_diagonal"},
  };
  int i = 0;
  for (const Case& c : cases) {
    const std::string p = path("h" + std::to_string(i++) + ".ply");
    write_bytes(p, c.bytes);
    expect_error(p, c.what);
  }
}

TEST_F(PointIoTest, CorruptPlyData) {
  const std::string header =
      "ply\nformat binary_little_endian 1.0\nelement vertex 2\nproperty float x\nproperty float y\n"
      "property float z\nproperty float w\nend_header\n";
  const std::string one = le_float(1) + le_float(2) + le_float(3) + le_float(4);
  write_bytes(path("short.ply"), header + one);
  expect_error(path("short.ply"), "truncated");
  write_bytes(path("long.ply"), header + one + one + one);
  expect_error(path("long.ply"), "bytes after the data");
  // A huge declared count must not allocate (or overflow) before it is checked.
  write_bytes(path("huge.ply"), "ply\nformat binary_little_endian 1.0\nelement vertex 18446744073709551615\n"
                                "property double x\nproperty double y\nend_header\n" + one);
  expect_error(path("huge.ply"), "truncated");
  write_bytes(path("hugea.ply"), "ply\nformat ascii 1.0\nelement vertex 4611686018427387904\n"
                                 "property double x\nproperty double y\nend_header\n1 2\n");
  expect_error(path("hugea.ply"), "truncated");
  // Lists whose lengths run past the end.
  write_bytes(path("list.ply"), "ply\nformat binary_little_endian 1.0\nelement vertex 1\nproperty float x\n"
                                "property float y\nproperty list uchar int idx\nend_header\n" +
                                    le_float(1) + le_float(2) + "\xff" + std::string(8, '\0'));
  expect_error(path("list.ply"), "truncated");
  // ASCII: too few records, a bad number, too many values, extra records.
  const std::string ah = "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\nproperty float y\nend_header\n";
  write_bytes(path("a1.ply"), ah + "1 2\n");
  expect_error(path("a1.ply"), "truncated");
  write_bytes(path("a2.ply"), ah + "1 2\n1 two\n");
  expect_error(path("a2.ply"), "malformed number 'two'");
  write_bytes(path("a3.ply"), ah + "1 2\n1 2 3\n");
  expect_error(path("a3.ply"), "more values");
  write_bytes(path("a4.ply"), ah + "1 2\n1           \n");
  expect_error(path("a4.ply"), "expected 2 values");
  write_bytes(path("a5.ply"), ah + "1 2\n3 4\n5 6\n");
  expect_error(path("a5.ply"), "data after the records");
}

TEST_F(PointIoTest, EveryTruncationOfAGoodFileIsAnError) {
  write_points(random_points(4, 2, 3, 6), path("g.ply"));
  write_points(random_points(4, 2, 3, 6), path("g.csv"));
  const std::string ply = read_bytes(path("g.ply"));
  for (std::size_t n = 0; n < ply.size(); ++n) {
    write_bytes(path("t.ply"), ply.substr(0, n));
    EXPECT_THROW((void)read_points(path("t.ply")), PointFileError) << "prefix of " << n << " bytes";
  }
  // CSV has no counts: a cut inside a line is an error (wrong field count or a cut number
  // that no longer matches is at least never a crash); a cut at a line end is a shorter set.
  const std::string csv = read_bytes(path("g.csv"));
  for (std::size_t n = 0; n < csv.size(); ++n) {
    write_bytes(path("t.csv"), csv.substr(0, n));
    try {
      const PointSet ps = read_points(path("t.csv"));
      EXPECT_LE(ps.size(), 3u);
    } catch (const PointFileError&) {
    }
  }
}

TEST_F(PointIoTest, RandomByteDamageNeverCrashes) {
  write_points(random_points(4, 2, 4, 7), path("g.ply"));
  const std::string good = read_bytes(path("g.ply"));
  const std::size_t header = ply_header_of(good).size();
  std::mt19937 rng(42);
  int errors = 0;
  for (int trial = 0; trial < 400; ++trial) {
    std::string bad = good;
    const int flips = 1 + static_cast<int>(rng() % 4);
    for (int f = 0; f < flips; ++f) bad[rng() % header] = static_cast<char>(rng());
    write_bytes(path("r.ply"), bad);
    try {
      (void)read_points(path("r.ply"));
    } catch (const PointFileError&) {
      ++errors;
    }
  }
  EXPECT_GT(errors, 100);  // most header damage is detected, none crashes
}

TEST_F(PointIoTest, CorruptCsv) {
  write_bytes(path("empty.csv"), "\n\n");
  expect_error(path("empty.csv"), "empty CSV");
  write_bytes(path("nohdr.csv"), "1,2,3,4\n");
  expect_error(path("nohdr.csv"), "x and y");
  write_bytes(path("fields.csv"), "x,y,z,w\n1,2,3,4\n1,2,3\n");
  expect_error(path("fields.csv"), "line 3: 3 fields");
  write_bytes(path("num.csv"), "x,y,z,w\n1,2,3,4e\n");
  expect_error(path("num.csv"), "malformed number '4e'");
  write_bytes(path("part.csv"), "x,y,z,w,t1x,t1y,t1z\n1,2,3,4,5,6,7\n");
  expect_error(path("part.csv"), "'t1w' is missing");
}

TEST_F(PointIoTest, UnreadableAndUnknownPaths) {
  expect_error(path("missing.ply"), "No such file or directory");
  expect_error(dir_ + "/", "extension");
  write_bytes(path("p.txt"), "x,y\n1,2\n");
  expect_error(path("p.txt"), "unknown point file extension '.txt'");
  ::mkdir(path("d.ply").c_str(), 0755);
  expect_error(path("d.ply"), "directory");
  ::rmdir(path("d.ply").c_str());
}

void expect_write_error(const PointSet& ps, const std::string& p, const std::string& what) {
  try {
    write_points(ps, p);
    ADD_FAILURE() << "no error writing " << p;
  } catch (const std::runtime_error& e) {  // PointFileError for names, OutputFileError for I/O
    const std::string msg = e.what();
    EXPECT_NE(msg.find(p), std::string::npos) << msg;
    EXPECT_NE(msg.find(what), std::string::npos) << "expected '" << what << "' in: " << msg;
  }
}

TEST_F(PointIoTest, UnwritablePathsLeaveNothingBehind) {
  const PointSet ps = random_points(4, 2, 10, 8);
  expect_write_error(ps, path("no/such/dir/p.ply"), "No such file or directory");
  write_bytes(path("file"), "x");
  expect_write_error(ps, path("file/p.ply"), "Not a directory");
  expect_write_error(ps, path("p.xyz"), "unknown point file extension");
  // The target is a directory: the data is written, but rename fails; the temporary goes.
  ::mkdir(path("isdir.ply").c_str(), 0755);
  expect_write_error(ps, path("isdir.ply"), "directory");
  ::rmdir(path("isdir.ply").c_str());
  EXPECT_EQ(list(), std::vector<std::string>{"file"});
  if (::geteuid() != 0) {  // root ignores permissions
    ::mkdir(path("ro").c_str(), 0555);
    expect_write_error(ps, path("ro/p.csv"), "Permission denied");
    ::rmdir(path("ro").c_str());
  }
  // A malformed point set is refused before anything is created.
  PointSet bad = ps;
  bad.data.pop_back();
  expect_write_error(bad, path("bad.ply"), "not a multiple");
  EXPECT_EQ(list(), std::vector<std::string>{"file"});
}

TEST_F(PointIoTest, RewritingReplacesTheOldFileWhole) {
  write_points(random_points(4, 2, 1000, 9), path("p.ply"));
  const PointSet small = random_points(4, 2, 2, 10);
  write_points(small, path("p.ply"));
  EXPECT_TRUE(same_bits(read_points(path("p.ply")), small));
  EXPECT_EQ(list(), std::vector<std::string>{"p.ply"});
  // Files get the usual mode (umask applied), not mkstemp's 0600.
  const mode_t mask = ::umask(022);
  ::umask(mask);
  struct stat st {};
  ASSERT_EQ(::stat(path("p.ply").c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0666u & ~mask);
}

}  // namespace
}  // namespace surf4
