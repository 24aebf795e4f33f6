// `render --export-3d`: the drawn points after the view's rotation as a coloured PLY cloud
// (pipeline/view_export.h). Its vertex count is the render's drawn count, and with `over` and
// 1-pixel points each pixel's colour is that of the last vertex on it; meshio reads it with
// its colours when it is installed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/image_io.h"
#include "core/view/view.h"
#include "tests/support/cli_run.h"

namespace {

using surf4::test::run_cli;

std::string folder(const std::string& name) { return surf4::test::fresh_folder("export_3d_test", name); }

struct Vertex {
  float x, y, z, hidden, t;
  uint8_t rgb[3];
};

std::vector<Vertex> read_cloud(const std::string& path, std::string* header_out = nullptr) {
  std::ifstream in(path, std::ios::binary);
  std::string all((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t end = all.find("end_header\n");
  EXPECT_NE(end, std::string::npos);
  const std::string header = all.substr(0, end);
  if (header_out) *header_out = header;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(header, m, std::regex("element vertex ([0-9]+)")));
  const std::size_t n = std::stoul(m[1]);
  const std::size_t at = end + 11;
  EXPECT_EQ(all.size(), at + n * 23) << "23 bytes a vertex";
  std::vector<Vertex> v(n);
  for (std::size_t i = 0; i < n && at + (i + 1) * 23 <= all.size(); ++i) {
    std::memcpy(&v[i], all.data() + at + i * 23, 20);
    std::memcpy(v[i].rgb, all.data() + at + i * 23 + 20, 3);
  }
  return v;
}

double json_number(const std::string& json, const std::string& key) {
  std::smatch m;
  EXPECT_TRUE(std::regex_search(json, m, std::regex("\"" + key + "\": ([-0-9.eE+]+)"))) << key << " in " << json;
  return m.empty() ? -1 : std::stod(m[1]);
}

const std::string kScene = "render --preset a --depth 16 --refine 1 --size 160x160 --splat point --composite over --stats";

TEST(Export3d, VerticesAreTheDrawnPointsWithThePixelsColours) {
  const std::string dir = folder("over");
  const auto r = run_cli(kScene + " -o " + dir + "/a.png --export-3d " + dir + "/a.ply");
  ASSERT_EQ(r.status, 0) << r.err;
  std::string header;
  const std::vector<Vertex> cloud = read_cloud(dir + "/a.ply", &header);
  EXPECT_NE(header.find("format binary_little_endian 1.0"), std::string::npos);
  EXPECT_NE(header.find("property uchar red\nproperty uchar green\nproperty uchar blue"), std::string::npos);
  EXPECT_EQ(static_cast<double>(cloud.size()), json_number(r.out, "drawn"));
  EXPECT_EQ(static_cast<double>(cloud.size()), json_number(r.out, "exported"));
  ASSERT_GT(cloud.size(), 1000u);
  // The pixel of each vertex (a square image: the screen square ±2.2 fills it); the last
  // vertex on a pixel wins it under `over`.
  const surf4::Image im = surf4::read_image(dir + "/a.png");
  const double half = 80, k = half / surf4::kScreenHalfExtent;
  std::map<std::pair<int, int>, const Vertex*> last;
  for (const Vertex& v : cloud)
    last[{static_cast<int>(std::floor(v.x * k + half)), static_cast<int>(std::floor(v.y * k + half))}] = &v;
  std::size_t same = 0, lit = 0;
  for (const auto& [xy, v] : last) {
    ASSERT_GE(xy.first, 0);
    ASSERT_LT(xy.first, 160);
    ASSERT_GE(xy.second, 0);
    ASSERT_LT(xy.second, 160);
    bool eq = true;
    for (int c = 0; c < 3; ++c) eq = eq && im.rgba8[4 * (static_cast<std::size_t>(xy.second) * 160 + xy.first) + c] == v->rgb[c];
    same += eq;
  }
  for (int y = 0; y < 160; ++y)
    for (int x = 0; x < 160; ++x)
      lit += im.rgba8[4 * (static_cast<std::size_t>(y) * 160 + x)] + im.rgba8[4 * (static_cast<std::size_t>(y) * 160 + x) + 1] +
                 im.rgba8[4 * (static_cast<std::size_t>(y) * 160 + x) + 2] >
             0;
  // Pixels are found from the float screen position; a vertex within rounding of a pixel edge
  // may be put in its neighbour.
  EXPECT_GE(static_cast<double>(same), 0.995 * static_cast<double>(last.size())) << same << " of " << last.size();
  EXPECT_LE(last.size(), lit + lit / 100);
}

TEST(Export3d, DepthPicksTheHiddenAxis) {
  const std::string dir = folder("depth");
  auto r = run_cli(kScene + " -o " + dir + "/z.png --export-3d " + dir + "/z.ply");
  ASSERT_EQ(r.status, 0) << r.err;
  r = run_cli(kScene + " -o " + dir + "/w.png --export-3d " + dir + "/w.ply --export-3d-depth w");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<Vertex> z = read_cloud(dir + "/z.ply"), w = read_cloud(dir + "/w.ply");
  ASSERT_EQ(z.size(), w.size());
  bool differ = false;
  for (std::size_t i = 0; i < z.size(); ++i) {
    EXPECT_EQ(z[i].x, w[i].x);
    EXPECT_EQ(z[i].z, w[i].hidden);
    EXPECT_EQ(z[i].hidden, w[i].z);
    differ = differ || z[i].z != w[i].z;
  }
  EXPECT_TRUE(differ);
}

TEST(Export3d, BadRequestsAreRefusedBeforeAnyWork) {
  const std::string dir = folder("bad");
  auto r = run_cli(kScene + " -o " + dir + "/a.png --export-3d " + dir + "/a.obj");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find(".ply"), std::string::npos) << r.err;
  r = run_cli(kScene + " -o " + dir + "/a.png --export-3d " + dir + "/a.ply --export-3d-depth y");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("expected z or w"), std::string::npos) << r.err;
  r = run_cli(kScene + " -o " + dir + "/a.png --export-3d " + dir + "/a.png");
  EXPECT_EQ(r.status, 2);
  EXPECT_FALSE(std::ifstream(dir + "/a.png").good());
}

TEST(Export3d, MeshioReadsTheColouredCloud) {
  if (std::system("/usr/bin/python3 -c 'import meshio' >/dev/null 2>&1") != 0) GTEST_SKIP() << "python3-meshio is not installed";
  const std::string dir = folder("meshio");
  const auto r = run_cli(kScene + " -o " + dir + "/a.png --export-3d " + dir + "/a.ply");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::vector<Vertex> cloud = read_cloud(dir + "/a.ply");
  const std::string script = dir + "/read.py";
  std::ofstream(script) << "import sys, meshio\n"
                           "m = meshio.read(sys.argv[1])\n"
                           "d = m.point_data\n"
                           // meshio 5.0's binary PLY reader takes uchar for int8 (its ply/_ply.py): the
                           // bytes are right, their type is not.
                           "c = {k: d[k].astype('uint8') for k in ('red', 'green', 'blue')}\n"
                           "print(len(m.points), int(c['red'].sum()), int(c['green'].sum()), int(c['blue'].sum()), "
                           "d['red'].dtype.itemsize, sorted(d.keys()))\n";
  std::string out;
  if (FILE* p = popen(("/usr/bin/python3 " + script + " " + dir + "/a.ply 2>&1").c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
    pclose(p);
  }
  long long sums[3] = {0, 0, 0};
  for (const Vertex& v : cloud)
    for (int c = 0; c < 3; ++c) sums[c] += v.rgb[c];
  std::ostringstream want;
  want << cloud.size() << " " << sums[0] << " " << sums[1] << " " << sums[2] << " 1 ['blue', 'green', 'hidden', 'red', 't']";
  EXPECT_EQ(out, want.str() + "\n");
}

}  // namespace
