// What image files say about themselves (core/io/image_io.h): TIFF keeps the parameters (the
// scene) as PNG and EXR do, and an EXR holds linear light in Rec.709 primaries, as tagged.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "core/io/image_io.h"
#include "core/os/process.h"
#include "tests/support/cli_run.h"

namespace surf4 {
namespace {

std::string folder(const std::string& name) { return test::fresh_folder("image_metadata_test", name); }

ImageMetadata sample_meta() {
  ImageMetadata m;
  m.command_line = "surf4 render --transfer 'atan2(y,x)' -o x";
  m.parameters = {{"scene", "[view]\nangles = [1, 2, 3, 4, 5, 6]\n\n[colour]\ntransfer = \"x\"\n"}, {"note", "two\nlines"}};
  return m;
}

TEST(ImageMetadata, TiffKeepsTheParametersLikePngAndExr) {
  const std::string dir = folder("formats");
  for (const char* name : {"a.tif", "a.tiff", "a.png", "a.exr"}) {
    const std::string path = dir + "/" + name;
    const Image im = Image::make(5, 3, file_format_for(path));
    write_image(im, path, sample_meta());
    ImageMetadata back;
    (void)read_image(path, &back);
    EXPECT_EQ(back.command_line, sample_meta().command_line) << name;
    ASSERT_EQ(back.parameters.size(), 2u) << name;
    for (const auto& p : sample_meta().parameters)
      EXPECT_NE(std::find(back.parameters.begin(), back.parameters.end(), p), back.parameters.end()) << name << " " << p.first;
  }
}

TEST(ImageMetadata, ADescriptionWithoutParametersReadsAsIs) {
  const std::string path = folder("plain") + "/a.tif";
  ImageMetadata m;
  m.command_line = "made by hand\n--- not a parameter";
  write_image(Image::make(2, 2, Image::Format::RGBA8), path, m);
  ImageMetadata back;
  (void)read_image(path, &back);
  EXPECT_EQ(back.command_line, m.command_line);
  EXPECT_TRUE(back.parameters.empty());
}

double srgb_to_linear(double v) { return v <= 0.04045 ? v / 12.92 : std::pow((v + 0.055) / 1.055, 2.4); }

TEST(ImageMetadata, ExrHoldsLinearLightAsTagged) {
  const std::string oiiotool = find_program("oiiotool");
  if (oiiotool.empty()) GTEST_SKIP() << "oiiotool (Debian openimageio-tools) is not installed";
  const std::string path = folder("exr") + "/a.exr";
  Image im = Image::make(2, 1, Image::Format::RGBAF32);
  const float px[8] = {0.5f, 0.2f, 1.0f, 0.75f, 0.02f, 0.9f, 0.0f, 1.0f};
  std::copy(px, px + 8, im.rgbaf.begin());
  write_image(im, path, {});
  // What OpenImageIO's own tool reads from the file: the raw values and the tags.
  auto run = [&](const std::string& args) {
    std::string out;
    if (FILE* p = popen((oiiotool + " " + args + " 2>&1").c_str(), "r")) {
      char buf[4096];
      std::size_t n;
      while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) out.append(buf, n);
      pclose(p);
    }
    return out;
  };
  const std::string info = run("--info -v " + path);
  EXPECT_NE(info.find("chromaticities: 0.64, 0.33, 0.3, 0.6, 0.15, 0.06, 0.3127, 0.329"), std::string::npos) << info;
  EXPECT_NE(info.find("oiio:ColorSpace: \"Linear\""), std::string::npos) << info;
  const std::string dump = run("--dumpdata " + path);
  std::vector<double> values;
  for (std::size_t at = dump.find(':', dump.find("Pixel (")); at != std::string::npos && values.size() < 8;) {
    std::istringstream row(dump.substr(at + 1, dump.find('\n', at) - at - 1));
    double v;
    while (row >> v) values.push_back(v);
    at = dump.find("Pixel (", at);
    if (at != std::string::npos) at = dump.find(':', at);
  }
  ASSERT_EQ(values.size(), 8u) << dump;
  for (int i = 0; i < 8; ++i) {
    const double want = i % 4 == 3 ? px[i] : srgb_to_linear(px[i]);  // alpha as is
    EXPECT_NEAR(values[static_cast<std::size_t>(i)], want, 1e-5) << i << "\n" << dump;
  }
  // Read back by surf4: the display values again.
  const Image back = read_image(path);
  for (int i = 0; i < 8; ++i) EXPECT_NEAR(back.rgbaf[static_cast<std::size_t>(i)], px[i], 1e-6) << i;
}

}  // namespace
}  // namespace surf4
