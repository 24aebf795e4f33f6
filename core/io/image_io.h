// The renderer's image type and its files: PNG, EXR and TIFF through OpenImageIO, chosen by
// extension, with metadata (command line and parameters), written through an AtomicFile.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "core/util/error.h"
#include "core/os/atomic_file.h"

namespace surf4 {

// RGBA pixels, row 0 at the bottom (GL's window origin): files are flipped once, on writing
// and on reading, so an Image always has GL's orientation.
struct Image {
  enum class Format { RGBA8, RGBAF32 };
  int width = 0, height = 0;
  Format format = Format::RGBA8;
  std::vector<uint8_t> rgba8;  // 4·width·height bytes when format is RGBA8, else empty
  std::vector<float> rgbaf;    // 4·width·height floats when format is RGBAF32, else empty

  static Image make(int width, int height, Format format);
  std::size_t pixels() const { return static_cast<std::size_t>(width) * static_cast<std::size_t>(height); }
  // Channel c of pixel (x, y) (y from the bottom) in [0, 1], whatever the format.
  float channel(int x, int y, int c) const;
};

// What an image file says about how it was made.
struct ImageMetadata {
  std::string command_line;                                    // stored as ImageDescription
  std::vector<std::pair<std::string, std::string>> parameters;  // stored as "surf4:<name>"
};

// A file that cannot be written or read: unknown extension, I/O failure, corrupt data.
// A Usage error: the name is the user's to change, and a missing encoder (no OpenImageIO
// module) is the installation's to fix, not a failure of the machine mid-run. The machine
// failing to write the bytes is an OutputFileError.
class ImageFileError : public Error {
 public:
  explicit ImageFileError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};

// The pixel format a file of this name stores: RGBAF32 for .exr, RGBA8 for .png and
// .tif/.tiff. Throws ImageFileError for any other extension or one OpenImageIO cannot write,
// so a command can refuse before it does any work.
Image::Format file_format_for(const std::string& path);

// For a command that will write an image after long work: the pixel format from the extension
// alone (ImageFileError for any other than .png, .exr, .tif, .tiff), and OpenImageIO starts
// loading in the background (about half a second), so that it is ready when the image is.
Image::Format prepare_image_output(const std::string& path);

// Writes `image` (converted to the file's pixel format) with `meta`: ImageDescription,
// Software "surf4 <version>", and one "surf4:<name>" attribute per parameter (PNG text
// chunks and EXR string attributes keep them; TIFF, which has no named text fields, gets
// them in ImageDescription after the command line, each after a line "--- surf4:<name> ---",
// and read_image splits them off again). An EXR holds linear light: the image's sRGB-encoded
// colours decoded (alpha as is), tagged lin_srgb with Rec.709/D65 chromaticities, so that a
// viewer's display transform shows the PNG's picture; read_image encodes them back.
// Encoded in memory, then written through an AtomicFile: on any failure the file at `path`
// (if any) is as it was. Throws ImageFileError for a name or an image it cannot encode,
// OutputFileError when the file cannot be written (disk full, missing folder, ...).
void write_image(const Image& image, const std::string& path, const ImageMetadata& meta = {});
// The same into an open AtomicFile (its path() names the format), which the caller commits:
// for a group of files that should appear together.
void write_image(const Image& image, AtomicFile& out, const ImageMetadata& meta = {});

// Reads any 1-4 channel image OpenImageIO can read into an RGBA Image (RGBA8 for 8-bit files,
// RGBAF32 otherwise; missing alpha = 1, gray replicated; an EXR's linear values sRGB-encoded).
// Fills `meta` when given.
Image read_image(const std::string& path, ImageMetadata* meta = nullptr);

// A contact sheet: the images scaled to tile×tile pixels (aspect kept, centred) in a grid of
// `columns`, each with its caption beneath in DejaVu Sans (fonts-dejavu-core); `background`
// fills the rest. Captions are skipped, with a warning on stderr, when no font can be found.
Image contact_sheet(const std::vector<const Image*>& images, const std::vector<std::string>& captions,
                    int columns, int tile, const float background[4]);

}  // namespace surf4
