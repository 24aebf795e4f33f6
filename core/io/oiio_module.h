// The OpenImageIO half of surf4's image files, built as a module (libsurf4_oiio.so, from
// core/io/oiio/) and loaded on first use. Debian's OpenImageIO brings some 260 shared
// libraries (OpenCV, dcmtk, OpenVDB, ffmpeg, libheif, ...) whose loading costs about half a
// second: commands that touch no image file (sample, eval, presets, --help) should not pay it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "core/io/image_io.h"

namespace surf4 {

// What OpenImageIO's compare() says of two images' colour channels.
struct RgbComparison {
  double mean_error = 0, max_error = 0, rms_error = 0, psnr = 0;
  std::size_t over_warn = 0, over_fail = 0;  // pixels with some channel over each threshold
};

// The module's functions. Errors are exceptions (ImageFileError, std::runtime_error) thrown
// across the module boundary: both sides are built by this project with one compiler.
struct OiioModule {
  int abi = 0;  // kOiioModuleAbi of the module's build
  bool (*can_write)(const std::string& path);  // an OpenImageIO writer exists for this name
  // The file's bytes, in the format that `path`'s extension names (nothing is written).
  std::vector<uint8_t> (*encode_image)(const Image& image, const std::string& path, Image::Format file_format,
                                       const ImageMetadata& meta);
  Image (*read_image)(const std::string& path, ImageMetadata* meta);
  Image (*contact_sheet)(const std::vector<const Image*>& images, const std::vector<std::string>& captions, int columns,
                         int tile, const float background[4]);
  std::vector<Image> (*read_subimages)(const std::string& path);  // every subimage, as RGBA8
  RgbComparison (*compare_rgb)(const Image& a, const Image& b, float fail, float warn);
};
inline constexpr int kOiioModuleAbi = 2;

// The module, loaded once (thread-safe). Throws ImageFileError saying where it looked when it
// cannot be loaded. Looked for at $SURF4_OIIO_MODULE, then beside an installed program
// (<program's folder>/../lib/surf4/libsurf4_oiio.so), then where the build put it.
const OiioModule& oiio_module();

// Starts loading the module on a background thread (once; later calls do nothing), so that a
// command can sample and render while it loads; oiio_module() then waits for it. The thread is
// joined at exit. oneTBB's runtime is started first (core/util/thread_count.h): the load holds
// the dynamic loader's lock, which oneTBB's first arena would otherwise wait for.
void preload_oiio_module();

// Where the module's loading time went, for --stats: `ms_loading` the load itself (on
// whichever thread ran it; 0 until it is done), `ms_waited` the time callers of
// oiio_module() spent waiting for it (the part that did not overlap other work).
struct OiioLoadTimes {
  double ms_loading = 0, ms_waited = 0;
  bool background = false;  // loaded by preload_oiio_module()'s thread
};
OiioLoadTimes oiio_load_times();

}  // namespace surf4

// The module's one exported symbol.
extern "C" const surf4::OiioModule* surf4_oiio_module();
