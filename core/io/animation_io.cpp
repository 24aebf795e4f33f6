// The three animation writers (GIF, MP4 via an ffmpeg child on a pipe, image sequences) and the
// name rules that pick one; every file goes through an AtomicFile, renamed into place only by
// finish().
#include "core/io/animation_io.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>

#include "core/io/gif_encoder.h"
#include "core/io/oiio_module.h"
#include "core/os/atomic_file.h"
#include "core/os/process.h"
#include "core/os/signal_cleanup.h"

namespace surf4 {
namespace {

namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

// Position and length of the one integer field of a sequence pattern; {npos, 0} when there is
// none. Throws for a second field or any other conversion.
std::pair<std::size_t, std::size_t> pattern_field(const std::string& p) {
  std::pair<std::size_t, std::size_t> field{std::string::npos, 0};
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (p[i] != '%') continue;
    if (i + 1 < p.size() && p[i + 1] == '%') {
      ++i;
      continue;
    }
    std::size_t j = i + 1;
    while (j < p.size() && std::isdigit(static_cast<unsigned char>(p[j]))) ++j;
    if (j >= p.size() || p[j] != 'd' || j - i - 1 > 2)
      throw AnimationFileError("'" + p + "': a frame pattern takes one integer field like %04d (%% for a literal %)");
    if (field.first != std::string::npos) throw AnimationFileError("'" + p + "': the frame pattern has two number fields");
    field = {i, j + 1 - i};
    i = j;
  }
  return field;
}

std::string errno_text() { return std::strerror(errno); }

// Creates the missing folders above `path`; returns the ones it created, outermost first.
std::vector<std::string> make_parent_folders(const std::string& path) {
  std::vector<std::string> made;
  fs::path parent = fs::path(path).parent_path();
  std::vector<fs::path> chain;
  for (fs::path p = parent; !p.empty() && !fs::exists(p); p = p.parent_path()) {
    chain.push_back(p);
    if (p == p.parent_path()) break;
  }
  for (auto it = chain.rbegin(); it != chain.rend(); ++it) {
    std::error_code ec;
    if (!fs::create_directory(*it, ec) && ec)
      throw AnimationFileError("cannot create folder '" + it->string() + "': " + ec.message());
    made.push_back(it->string());
  }
  return made;
}

// --- GIF ------------------------------------------------------------------------------------

class GifAnimationWriter final : public AnimationWriter {
 public:
  GifAnimationWriter(const AnimationTarget& t, const AnimationSettings& s) : file_(t.path), settings_(s) {
    file_.write(as_view(gif_header(s.width, s.height, s.meta.command_line)));
  }
  std::vector<uint8_t> encode(const Image& frame, int k) const override {
    return encode_gif_frame(quantize_frame(frame), gif_delay(k, settings_.fps));
  }
  void append(std::vector<uint8_t> encoded, int) override { file_.write(as_view(encoded)); }
  void finish() override {
    const char trailer = static_cast<char>(kGifTrailer);
    file_.write(&trailer, 1);
    file_.commit();
  }
  void abort() noexcept override { file_.discard(); }

 private:
  static std::string_view as_view(const std::vector<uint8_t>& b) {
    return {reinterpret_cast<const char*>(b.data()), b.size()};
  }
  AtomicFile file_;
  AnimationSettings settings_;
};

// --- MP4 through ffmpeg ---------------------------------------------------------------------

// Whether the MP4 at `path` is whole: its top-level boxes tile the file exactly and include
// the index (moov) and the data (mdat). ffmpeg reports a failed write (a full disk) on stderr
// but may still exit 0, leaving a truncated file; this is what tells.
bool mp4_is_complete(const std::string& path) {
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  struct stat st {};
  bool ok = ::fstat(fd, &st) == 0, moov = false, mdat = false;
  const uint64_t size = ok ? static_cast<uint64_t>(st.st_size) : 0;
  uint64_t off = 0;
  while (ok && off < size) {
    unsigned char h[16];
    if (size - off < 8 || ::pread(fd, h, 8, static_cast<off_t>(off)) != 8) {
      ok = false;
      break;
    }
    uint64_t box = (uint64_t{h[0]} << 24) | (uint64_t{h[1]} << 16) | (uint64_t{h[2]} << 8) | h[3];
    const std::string type(reinterpret_cast<const char*>(h + 4), 4);
    if (box == 1) {  // a 64-bit size follows
      if (size - off < 16 || ::pread(fd, h + 8, 8, static_cast<off_t>(off + 8)) != 8) {
        ok = false;
        break;
      }
      box = 0;
      for (int i = 8; i < 16; ++i) box = (box << 8) | h[i];
    } else if (box == 0) {  // to the end of the file
      box = size - off;
    }
    if (box < 8 || box > size - off) {
      ok = false;
      break;
    }
    moov = moov || type == "moov";
    mdat = mdat || type == "mdat";
    off += box;
  }
  ::close(fd);
  return ok && off == size && moov && mdat;
}

// ffmpeg writes the AtomicFile's temporary by name (MP4's index goes at the front, which
// needs a seekable file, not a pipe); its exit status says whether every write succeeded,
// and the AtomicFile fsyncs and renames it.
class Mp4AnimationWriter final : public AnimationWriter {
 public:
  Mp4AnimationWriter(const AnimationTarget& t, const AnimationSettings& s, SignalCleanup* cleanup)
      : file_(t.path), settings_(s), cleanup_(cleanup) {
    const std::string ffmpeg = find_program("ffmpeg");
    if (ffmpeg.empty()) throw AnimationFileError(ffmpeg_missing_message());
    // yuv420p halves chroma both ways, so H.264 needs even sizes: pad by a background pixel.
    width_ = s.width + (s.width % 2);
    height_ = s.height + (s.height % 2);
    char fps[32];
    std::snprintf(fps, sizeof fps, "%.6g", s.fps);
    const std::string size = std::to_string(width_) + "x" + std::to_string(height_);
    std::vector<std::string> args = {
        ffmpeg, "-hide_banner", "-loglevel", "error", "-nostdin", "-f", "rawvideo", "-pix_fmt", "rgba", "-s", size,
        "-framerate", fps, "-i", "pipe:0", "-an", "-c:v", "libx264", "-preset", "medium", "-crf", "18",
        // sRGB in, BT.709 limited range out, and tagged as such so that players convert back.
        "-vf", "scale=out_color_matrix=bt709:out_range=tv,format=yuv420p", "-colorspace", "bt709",
        "-color_primaries", "bt709", "-color_trc", "iec61966-2-1", "-movflags", "+faststart",
        "-metadata", "comment=" + s.meta.command_line, "-f", "mp4", "-y", file_.temp_path()};
    // Its own process group: a Ctrl-C at the terminal reaches only us, and we decide what
    // happens to the half-made file (SignalCleanup kills ffmpeg and removes it).
    SpawnOptions options;
    options.own_process_group = true;
    const ChildProcess child = spawn_process(args, "ffmpeg", options);
    pid_ = child.pid;
    pipe_ = child.stdin_fd;
    if (cleanup_) cleanup_->set_child(pid_);
  }
  ~Mp4AnimationWriter() override {
    if (!done_) abort();
  }
  std::vector<uint8_t> encode(const Image& frame, int) const override {
    // Top-down RGBA rows, padded on the right and at the bottom with the background.
    std::vector<uint8_t> raw(4 * static_cast<std::size_t>(width_) * height_);
    uint8_t bg[4];
    for (int c = 0; c < 4; ++c) bg[c] = static_cast<uint8_t>(std::clamp(settings_.background[c], 0.0f, 1.0f) * 255.0f + 0.5f);  // NOLINT(bugprone-incorrect-roundings): round half up of a non-negative value, as GL does; lround would change images
    for (std::size_t i = 0; i < raw.size(); i += 4) std::memcpy(&raw[i], bg, 4);
    for (int y = 0; y < frame.height; ++y)
      std::memcpy(&raw[4 * static_cast<std::size_t>(y) * width_],
                  frame.rgba8.data() + 4 * static_cast<std::size_t>(frame.height - 1 - y) * frame.width, 4 * static_cast<std::size_t>(frame.width));
    return raw;
  }
  void append(std::vector<uint8_t> encoded, int) override {
    std::size_t off = 0;
    while (off < encoded.size()) {
      const ssize_t n = ::write(pipe_, encoded.data() + off, encoded.size() - off);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0) {
        const std::string why = errno == EPIPE ? "ffmpeg stopped reading (see its message above)" : errno_text();
        abort();
        throw OutputFileError("cannot write '" + file_.path() + "': " + why);
      }
      off += static_cast<std::size_t>(n);
    }
  }
  void finish() override {
    close(pipe_);
    pipe_ = -1;
    const int status = wait_child();
    if (!exited_cleanly(status)) {
      abort();
      throw OutputFileError("cannot write '" + file_.path() + "': ffmpeg failed (" + wait_status_text(status) +
                            "; see its message above)");
    }
    if (!mp4_is_complete(file_.temp_path())) {
      abort();
      throw OutputFileError("cannot write '" + file_.path() +
                            "': ffmpeg's file is incomplete (a full disk? see its message above)");
    }
    file_.commit();
    done_ = true;
  }
  void abort() noexcept override {
    if (pipe_ >= 0) close(pipe_);
    pipe_ = -1;
    if (pid_ > 0) {
      kill(pid_, SIGKILL);
      wait_child();
    }
    file_.discard();
    done_ = true;
  }

 private:
  int wait_child() {
    const int status = wait_process(pid_);
    pid_ = 0;
    if (cleanup_) cleanup_->set_child(0);
    return status;
  }
  AtomicFile file_;
  AnimationSettings settings_;
  SignalCleanup* cleanup_;
  int width_ = 0, height_ = 0;
  pid_t pid_ = 0;
  int pipe_ = -1;
  bool done_ = false;
};

// --- image sequences ------------------------------------------------------------------------

// Every frame goes to its own temporary (in parallel); finish() renames them all at once
// (commit_all), so an interrupted or failed animation leaves the frames of an earlier run as
// they were and no new frame in place.
class SequenceWriter final : public AnimationWriter {
 public:
  SequenceWriter(const AnimationTarget& t, const AnimationSettings& s, SignalCleanup* cleanup)
      : pattern_(t.path), settings_(s), cleanup_(cleanup), files_(static_cast<std::size_t>(s.frames)) {
    created_ = make_parent_folders(sequence_frame_path(pattern_, s.first_frame));
    if (cleanup_)
      for (const std::string& f : created_) cleanup_->add_folder(f);
  }
  ~SequenceWriter() override {
    if (!done_) abort();
  }
  // Each frame is encoded and written to its temporary here, in parallel (each k once).
  std::vector<uint8_t> encode(const Image& frame, int k) const override {
    auto file = std::make_unique<AtomicFile>(sequence_frame_path(pattern_, k));
    try {
      write_image(frame, *file, settings_.frame_meta ? settings_.frame_meta(k) : settings_.meta);
    } catch (const ImageFileError& e) {
      throw AnimationFileError(e.what());
    }
    file->close();
    files_[static_cast<std::size_t>(k - settings_.first_frame)] = std::move(file);  // slot k - first_frame
    return {};
  }
  void append(std::vector<uint8_t>, int) override {}
  void finish() override {
    std::vector<AtomicFile*> all;
    for (auto& f : files_) {
      if (!f) throw std::logic_error("SequenceWriter: a frame was never encoded");
      all.push_back(f.get());
    }
    commit_all(all);
    if (cleanup_) cleanup_->forget_all();
    done_ = true;
  }
  // All or nothing: the temporaries go, then the folders made for them.
  void abort() noexcept override {
    files_.clear();
    for (auto it = created_.rbegin(); it != created_.rend(); ++it) {
      std::error_code ec;
      fs::remove(*it, ec);  // only when empty
    }
    if (cleanup_) cleanup_->forget_all();
    done_ = true;
  }

 private:
  std::string pattern_;
  AnimationSettings settings_;
  SignalCleanup* cleanup_;
  mutable std::vector<std::unique_ptr<AtomicFile>> files_;  // slot k written by encode(k) only
  std::vector<std::string> created_;
  bool done_ = false;
};

}  // namespace

AnimationTarget animation_target(const std::string& path) {
  AnimationTarget t;
  t.path = path;
  const std::string ext = lower_extension(path);
  const auto field = pattern_field(path);
  if (ext == ".gif" || ext == ".mp4") {
    if (field.first != std::string::npos)
      throw AnimationFileError("'" + path + "': a " + ext.substr(1) + " file is one file; a %d pattern is for image sequences such as frames/frame_%04d.png");
    t.kind = ext == ".gif" ? AnimationKind::Gif : AnimationKind::Mp4;
    return t;
  }
  const bool image_ext = ext == ".png" || ext == ".exr" || ext == ".tif" || ext == ".tiff";
  if (!image_ext)
    throw AnimationFileError("'" + path + "': unknown animation format '" + ext +
                             "' (write anim.gif, anim.mp4, or an image sequence such as frames/frame_%04d.png)");
  if (field.first == std::string::npos)
    throw AnimationFileError("'" + path + "': an image sequence needs a frame-number field in its name, e.g. frames/frame_%04d.png");
  t.kind = AnimationKind::Sequence;
  try {
    t.format = prepare_image_output(sequence_frame_path(path, 0));
  } catch (const ImageFileError& e) {
    throw AnimationFileError(e.what());
  }
  return t;
}

std::string sequence_frame_path(const std::string& pattern, int frame) {
  const auto [pos, len] = pattern_field(pattern);
  if (pos == std::string::npos) return pattern;
  const std::string spec = pattern.substr(pos, len);
  char number[64];
  std::snprintf(number, sizeof number, spec.c_str(), frame);
  std::string out;
  // %% becomes % outside the field.
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (i == pos) {
      out += number;
      i += len - 1;
    } else if (pattern[i] == '%' && i + 1 < pattern.size() && pattern[i + 1] == '%') {
      out += '%';
      ++i;
    } else {
      out += pattern[i];
    }
  }
  return out;
}

std::string ffmpeg_missing_message() {
  return "writing MP4 needs ffmpeg, which is not on PATH: install Debian's ffmpeg package "
         "(apt-get install ffmpeg, or scripts/setup), or write a .gif or a frame_%04d.png sequence instead";
}

std::unique_ptr<AnimationWriter> open_animation(const AnimationTarget& target, const AnimationSettings& settings,
                                                SignalCleanup* cleanup) {
  if (settings.width < 1 || settings.height < 1 || settings.frames < 1 || !(settings.fps > 0))
    throw std::invalid_argument("open_animation: needs a size, at least one frame and a positive rate");
  switch (target.kind) {
    case AnimationKind::Gif:
      return std::make_unique<GifAnimationWriter>(target, settings);
    case AnimationKind::Mp4:
      return std::make_unique<Mp4AnimationWriter>(target, settings, cleanup);
    case AnimationKind::Sequence:
      return std::make_unique<SequenceWriter>(target, settings, cleanup);
  }
  throw std::logic_error("open_animation: unknown kind");
}

std::vector<Image> read_animation_frames(const std::string& path) { return oiio_module().read_subimages(path); }

}  // namespace surf4
