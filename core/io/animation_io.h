// Animation files, chosen by the output name: animated GIF (surf4's own encoder), MP4 (H.264,
// yuv420p) through Debian's ffmpeg on a pipe, or an image sequence named by a %d pattern.
#pragma once

#include <array>
#include <functional>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "core/util/error.h"
#include "core/io/image_io.h"

namespace surf4 {

class SignalCleanup;

// An output the user named wrongly or that cannot be made: unknown extension, a sequence
// without a frame-number pattern, ffmpeg missing, a folder that cannot be written.
// A Usage error; the machine failing to write the file (or ffmpeg failing on the frames) is
// an OutputFileError.
class AnimationFileError : public Error {
 public:
  explicit AnimationFileError(const std::string& what) : Error(ErrorCategory::Usage, what) {}
};

enum class AnimationKind { Gif, Mp4, Sequence };

struct AnimationTarget {
  AnimationKind kind = AnimationKind::Gif;
  std::string path;                            // the file, or the sequence's pattern
  Image::Format format = Image::Format::RGBA8;  // what the frames must be rendered as
};

// .gif, .mp4, or a name with one printf-style integer field (%d, %4d, %04d; %% for a
// literal %) and an image extension write_image knows (.png, .exr, .tif). Throws
// AnimationFileError with a message that says what is accepted.
AnimationTarget animation_target(const std::string& path);
// The name of frame k (from 0) of a sequence pattern.
std::string sequence_frame_path(const std::string& pattern, int frame);

// The message for a missing ffmpeg, naming the Debian package.
std::string ffmpeg_missing_message();

struct AnimationSettings {
  int width = 0, height = 0, frames = 0;
  double fps = 30.0;
  ImageMetadata meta;                      // command line (GIF comment, MP4 tag) and parameters
  // A sequence's frame k gets frame_meta(k) when set (each frame its own scene), else `meta`.
  std::function<ImageMetadata(int k)> frame_meta;
  std::array<float, 4> background{0, 0, 0, 1};  // fills the pixel an odd-sized MP4 is padded by
  // A sequence's frames are numbered first_frame .. first_frame + frames - 1 (a piece of a
  // longer sequence, `animate --frame-range`); k in encode() and append() is that number.
  int first_frame = 0;
};

// Frames go in through two steps so that the costly part runs in parallel: encode() is
// thread-safe and may run in any order; append() takes the results in frame order from one
// thread. Nothing appears at the target path until finish(); abort() (or destruction before
// finish) removes everything this writer made, and leaves what was at the target before
// (an older file, an older sequence's frames) as it was. Every file goes through an
// AtomicFile, whose temporaries a signal removes; with `cleanup`, the folders a sequence
// creates and the ffmpeg child are registered there too.
class AnimationWriter {
 public:
  virtual ~AnimationWriter() = default;
  virtual std::vector<uint8_t> encode(const Image& frame, int k) const = 0;
  virtual void append(std::vector<uint8_t> encoded, int k) = 0;
  virtual void finish() = 0;
  virtual void abort() noexcept = 0;
};

// Throws AnimationFileError when the output cannot be started (ffmpeg missing) and
// OutputFileError when it cannot be written (here or later: folder not writable, disk full).
// A SignalCleanup needs room for the folders above the target, of the target's length.
std::unique_ptr<AnimationWriter> open_animation(const AnimationTarget& target, const AnimationSettings& settings,
                                                SignalCleanup* cleanup);

// Every frame of an animated GIF (or of any multi-image file) as OpenImageIO reads it, each
// composited as a viewer shows it. Throws ImageFileError.
std::vector<Image> read_animation_frames(const std::string& path);

}  // namespace surf4
