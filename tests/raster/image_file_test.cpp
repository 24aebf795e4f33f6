// Images are what they claim: size, channels, pixels and metadata survive PNG, EXR and TIFF
// files; unsupported names are refused and nothing is left behind on failure.
#include <gtest/gtest.h>

#include <filesystem>
#include <string>

#include "core/io/image_io.h"

namespace surf4 {
namespace {

std::string temp_path(const std::string& name) {
  return (std::filesystem::temp_directory_path() / ("surf4_image_test_" + name)).string();
}

Image gradient(int w, int h, Image::Format f) {
  Image im = Image::make(w, h, f);
  for (int y = 0; y < h; ++y)
    for (int x = 0; x < w; ++x)
      for (int c = 0; c < 4; ++c) {
        const std::size_t i = 4 * (static_cast<std::size_t>(y) * w + x) + c;
        if (f == Image::Format::RGBA8)
          im.rgba8[i] = static_cast<uint8_t>((x * 7 + y * 13 + c * 50) & 255);
        else
          im.rgbaf[i] = 0.001f * (x + 3 * y) + 0.25f * c;
      }
  return im;
}

TEST(ImageFile, PngRoundTripWithMetadata) {
  const std::string path = temp_path("a.png");
  const Image im = gradient(37, 21, Image::Format::RGBA8);
  ImageMetadata meta;
  meta.command_line = "surf4 render --preset a -o a.png";
  meta.parameters = {{"scene", "[view]\nangles = [1, 2, 3, 4, 5, 6]\n"}, {"colormap", "twilight"}};
  write_image(im, path, meta);
  ImageMetadata back;
  const Image r = read_image(path, &back);
  EXPECT_EQ(r.width, 37);
  EXPECT_EQ(r.height, 21);
  EXPECT_EQ(r.format, Image::Format::RGBA8);
  EXPECT_EQ(r.rgba8, im.rgba8);
  EXPECT_EQ(back.command_line, meta.command_line);
  EXPECT_EQ(back.parameters.size(), 2u);
  for (const auto& p : meta.parameters)
    EXPECT_NE(std::find(back.parameters.begin(), back.parameters.end(), p), back.parameters.end()) << p.first;
  // No temporary (".<name>.tmp<pid>-<n>") is left beside it.
  const std::string temp_prefix = "." + std::filesystem::path(path).filename().string() + ".tmp";
  for (const auto& e : std::filesystem::directory_iterator(std::filesystem::path(path).parent_path()))
    EXPECT_NE(e.path().filename().string().rfind(temp_prefix, 0), 0u) << e.path();
  std::filesystem::remove(path);
}

TEST(ImageFile, ExrKeepsFloats) {
  const std::string path = temp_path("b.exr");
  const Image im = gradient(16, 9, Image::Format::RGBAF32);
  ImageMetadata meta;
  meta.command_line = "surf4 render -o b.exr";
  meta.parameters = {{"scene", "x = 1"}};
  write_image(im, path, meta);
  ImageMetadata back;
  const Image r = read_image(path, &back);
  EXPECT_EQ(r.format, Image::Format::RGBAF32);
  // The file holds linear light, decoded from the image's sRGB values and encoded again on
  // reading (core/io/image_io.h): equal but for the float rounding of the two conversions.
  ASSERT_EQ(r.rgbaf.size(), im.rgbaf.size());
  for (std::size_t i = 0; i < im.rgbaf.size(); ++i) EXPECT_NEAR(r.rgbaf[i], im.rgbaf[i], 1e-6f * (1 + im.rgbaf[i])) << i;
  EXPECT_EQ(back.command_line, meta.command_line);
  ASSERT_EQ(back.parameters.size(), 1u);
  EXPECT_EQ(back.parameters[0].second, "x = 1");
  std::filesystem::remove(path);
}

TEST(ImageFile, TiffAndFormatConversion) {
  const std::string path = temp_path("c.tif");
  // A float image written to an 8-bit format is quantised: 0.5 -> 128.
  Image im = Image::make(4, 3, Image::Format::RGBAF32);
  for (float& v : im.rgbaf) v = 0.5f;
  ImageMetadata meta;
  meta.command_line = "surf4 render -o c.tif";
  write_image(im, path, meta);
  ImageMetadata back;
  const Image r = read_image(path, &back);
  EXPECT_EQ(r.format, Image::Format::RGBA8);
  EXPECT_EQ(r.width, 4);
  EXPECT_EQ(r.height, 3);
  for (uint8_t v : r.rgba8) EXPECT_EQ(v, 128);
  EXPECT_EQ(back.command_line, meta.command_line);
  std::filesystem::remove(path);
}

TEST(ImageFile, FormatsByExtension) {
  EXPECT_EQ(file_format_for("x.png"), Image::Format::RGBA8);
  EXPECT_EQ(file_format_for("x.PNG"), Image::Format::RGBA8);
  EXPECT_EQ(file_format_for("x.tiff"), Image::Format::RGBA8);
  EXPECT_EQ(file_format_for("x.exr"), Image::Format::RGBAF32);
  EXPECT_THROW(file_format_for("x.bmpx"), ImageFileError);
  EXPECT_THROW(file_format_for("x"), ImageFileError);
  EXPECT_THROW(file_format_for("x.jpg"), ImageFileError);  // no alpha: not one of ours
}

TEST(ImageFile, FailureLeavesNothing) {
  const std::string dir = temp_path("missing_dir");
  std::filesystem::remove_all(dir);
  const Image im = gradient(4, 4, Image::Format::RGBA8);
  EXPECT_THROW(write_image(im, dir + "/x.png"), OutputFileError);
  EXPECT_FALSE(std::filesystem::exists(dir));
  const std::string bad = temp_path("d.unknown");
  EXPECT_THROW(write_image(im, bad), ImageFileError);
  EXPECT_FALSE(std::filesystem::exists(bad));
  EXPECT_THROW(read_image(temp_path("does_not_exist.png")), ImageFileError);
}

}  // namespace
}  // namespace surf4
