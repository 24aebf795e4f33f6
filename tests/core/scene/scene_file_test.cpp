// Scene files against the reader's promises: a rejection is a SceneFileError that says where,
// text outside strings and comments is ASCII (non-ASCII there is refused before toml++ sees
// it, see scene.cpp), any UTF-8 inside strings and comments reads, and what scene_to_toml
// writes reads back as the same scene.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "core/scene/scene.h"

namespace surf4 {
namespace {

class SceneFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string tmpl = ::testing::TempDir() + "surf4_scene_XXXXXX";
    ASSERT_NE(::mkdtemp(tmpl.data()), nullptr);
    dir_ = tmpl;
  }
  void TearDown() override {
    for (const std::string& p : written_) std::remove(p.c_str());
    ::rmdir(dir_.c_str());
  }
  std::string write(const std::string& bytes) {
    const std::string p = dir_ + "/s" + std::to_string(written_.size()) + ".toml";
    std::ofstream(p, std::ios::binary) << bytes;
    written_.push_back(p);
    return p;
  }
  // The message of the SceneFileError, or "" when the file reads.
  static std::string rejection(const std::string& path) {
    try {
      read_scene(path);
    } catch (const SceneFileError& e) {
      return e.what();
    }
    return "";
  }
  std::string dir_;
  std::vector<std::string> written_;
};

TEST_F(SceneFileTest, AQuoteWhereNoStringMayStartDoesNotHideBytesFromTheCheck) {
  // `-922"é"`: toml++ scans the bytes after the number as code and reached
  // __builtin_unreachable() on é (found by fuzz/scene_fuzz); a string starts only after '=',
  // '[', ',', '{', '.' or at the start of a line.
  const std::string message = rejection(write("[sampling]\nseed = -922\"\xC3\xA9\xCE\xB1\"  # x\n"));
  EXPECT_NE(message.find("non-ASCII"), std::string::npos) << message;
  EXPECT_NE(message.find("line 2, column 13"), std::string::npos) << message;
  // Where a string may start, its bytes are its own: a UTF-8 path reads.
  EXPECT_EQ(rejection(write("[surface]\npoints = \"caf\xC3\xA9.ply\"\nf = 'x'\n")), "");
}

TEST_F(SceneFileTest, ABackslashBeforeNonAsciiInAMultiLineBasicStringIsRefused) {
  // toml++ 3.3 reached __builtin_unreachable() on `\` then U+05C5 inside a """ string (scene_fuzz).
  const std::string message = rejection(write("[surface]\nf = \"\"\"\nx + y,\n\\\xD7\x85\"\"\"\n"));
  EXPECT_NE(message.find("non-ASCII"), std::string::npos) << message;
  EXPECT_NE(message.find("line 4, column 2"), std::string::npos) << message;
}

TEST_F(SceneFileTest, NonAsciiThatTomlScansAsCodeAfterABracketIsAnErrorNotUndefinedBehaviour) {
  // scene_fuzz's input: `-in["éα"` passes the check above (a string may start after '['), and
  // toml++ 3.3 scanned é as code and reached __builtin_unreachable() in its whitespace table.
  // core/scene/detail/toml.h replaces that table's function: now a parse error (the UBSan
  // build of this test is the one that would show the undefined behaviour).
  const std::string fuzz_input =
      "# MDDDDDDDDDDaf\xC3\xB9 \xCE\xB1 \xE3\x80\x81\n[surface]\nf = -in[\"\xC3\xA9\xCE\xB1\"  # \xEF\xBB\xB6\n"
      "points = \"\"\"\xCE\xB1splat = \n\xE3\x80\x81\"\"\" ";
  EXPECT_NE(rejection(write(fuzz_input)), "");
  // Every code point of the two ranges that reached it, in the same place.
  for (const std::string c : {"\xC2\xA1", "\xC3\xA9", "\xD2\x99", "\xE2\xB3\x8E", "\xE3\x80\x81", "\xE3\x83\x87"})
    EXPECT_NE(rejection(write("[sampling]\nseed = -in[\"" + c + "\"\n")), "") << c;
}

TEST_F(SceneFileTest, NonAsciiOutsideStringsIsRefusedWithItsPlace) {
  // é after a value, α and U+3001 there, and one in a bare key: each once undefined behaviour
  // inside toml++ 3.3 or an error anyway.
  for (const std::string bad : {"[image]\nthreads = 1\xC3\xA9\n", "[image]\nthreads = 1\xCE\xB1\n",
                                 "[image]\nthreads = 1\xE3\x80\x81\n", "[view]\n\xC3\xA9 = 1\n"}) {
    const std::string message = rejection(write(bad));
    EXPECT_NE(message.find("non-ASCII"), std::string::npos) << message;
    EXPECT_NE(message.find("line 2"), std::string::npos) << message;
  }
}

TEST_F(SceneFileTest, Utf8InsideStringsAndCommentsReads) {
  const std::string text =
      "\xEF\xBB\xBF# caf\xC3\xA9 \xCE\xB1\n"
      "[surface]\n"
      "points = 'd\xC3\xA9j\xC3\xA0.ply'  # \xE3\x80\x81\n"
      "[colour]\n"
      "transfer = \"atan2(y, x) \\\" \xCE\xB1\"\n"
      "colormap = \"\"\"tw\xC3\xADlight\"\"\"\"\n"
      "[sampling]\n"
      "domain = '''-2,\n2 \xC3\xA9'''\n"
      "projector = \"\"\"\\\n  newton\"\"\"  # \xC3\xA9\n";
  const std::string path = write(text);
  ASSERT_EQ(rejection(path), "");
  const Scene s = read_scene(path);
  EXPECT_EQ(s.points, "d\xC3\xA9j\xC3\xA0.ply");
  EXPECT_EQ(s.transfer, "atan2(y, x) \" \xCE\xB1");
  EXPECT_EQ(s.colormap, "tw\xC3\xADlight\"");  // the extra quote belongs to the string
  EXPECT_EQ(s.domain, "-2,\n2 \xC3\xA9");
  EXPECT_EQ(s.projector, ProjectorKind::Newton);
}

TEST_F(SceneFileTest, WhatIsWrittenReadsBackEqual) {
  Scene s;
  s.f = "y - 2*z*w, x - z^2 + w^2 \xC3\xA9";
  s.angles = {0.05, 30, -0.0, 1e-300, 90, 359.99};
  s.center = std::array<double, 4>{0.1, -0.2, 3e8, 0};
  s.range = std::array<double, 2>{-3.14159, 3.14159};
  s.seed = 0xFFFFFFFFFFFFFFFFull;
  s.threads = 3;
  const Scene back = read_scene(write(scene_to_toml(s)));
  EXPECT_EQ(back.f, s.f);
  EXPECT_EQ(back.angles, s.angles);
  EXPECT_EQ(back.center, s.center);
  EXPECT_EQ(back.range, s.range);
  EXPECT_EQ(back.seed, s.seed);
  EXPECT_EQ(back.threads, s.threads);
}

TEST_F(SceneFileTest, UnreadablePathsAreSceneFileErrors) {
  EXPECT_NE(rejection(dir_ + "/missing.toml").find("cannot be opened"), std::string::npos);
  EXPECT_NE(rejection(dir_).find("cannot be opened"), std::string::npos);
  EXPECT_NE(rejection(write("[view\n")).find("line 1"), std::string::npos);
}

}  // namespace
}  // namespace surf4
