// The coordinate schemes of the point readers need two axes at least: x with y, or x1 with x2.
// A lone x1 column once read as a point set of dimension 1 (found by fuzz/point_reader_fuzz);
// nothing downstream handles one, and a lone x was already refused.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/io/point_io.h"

namespace surf4 {
namespace {

class PointIoDimensionTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "surf4_point_dim_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    for (const std::string& p : written_) std::remove(p.c_str());
    ::rmdir(dir_.c_str());
  }
  std::string write(const std::string& name, const std::string& bytes) {
    const std::string p = dir_ + "/" + name;
    std::ofstream(p, std::ios::binary) << bytes;
    written_.push_back(p);
    return p;
  }
  // The message of the PointFileError that reading `path` throws, or "" when it reads.
  static std::string rejection(const std::string& path) {
    try {
      read_points(path);
    } catch (const PointFileError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
  std::vector<std::string> written_;
};

TEST_F(PointIoDimensionTest, LoneFirstCoordinateIsRefusedInBothSchemes) {
  for (const std::string& csv : {std::string("x1\n1\n2\n"), std::string("x1,t1_1\n1,0\n"),
                                 std::string("x1,x3,x4\n1,2,3\n"), std::string("x\n1\n")}) {
    const std::string message = rejection(write("lone.csv", csv));
    EXPECT_NE(message, "") << csv;
    EXPECT_NE(message.find("lone.csv"), std::string::npos) << message;
  }
  const std::string ply = "ply\nformat ascii 1.0\nelement vertex 1\nproperty float x1\nend_header\n1\n";
  EXPECT_NE(rejection(write("lone.ply", ply)).find("x2"), std::string::npos);
}

TEST_F(PointIoDimensionTest, TwoNumberedCoordinatesStillRead) {
  const PointSet ps = read_points(write("plane.csv", "x1,x2,t1_1,t1_2\n1,2,0.6,0.8\n3,4,1,0\n"));
  EXPECT_EQ(ps.dim, 2);
  EXPECT_EQ(ps.tangent_dim, 1);
  ASSERT_EQ(ps.data.size(), 8u);
  EXPECT_EQ(ps.point(1)[0], 3.0f);
  EXPECT_EQ(ps.tangent(0, 0)[1], 0.8f);
}

}  // namespace
}  // namespace surf4
