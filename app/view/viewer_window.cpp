// `surf4 view`'s window, the module surf4_window.so (detail/window_module.h): GLFW for the
// window and input, Dear ImGui (Debian's library, with the GLFW and OpenGL 3 backends it ships)
// for the panel, an OpenGL 4.5 (or 3.3) core context.
// Frames are drawn from the Scene that is the window's state by the CPU splatter, shown as a
// texture, or by the GL mirror in the window's own context, blitted from its framebuffer.
#define GLFW_INCLUDE_NONE
#include <GL/glcorearb.h>
#include <dlfcn.h>
#include <link.h>
#include <GLFW/glfw3.h>
#include <backends/imgui_impl_glfw.h>
#include <backends/imgui_impl_opengl3.h>
#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <mutex>
#include <numbers>
#include <optional>
#include <sstream>
#include <thread>
#include <vector>

#include "app/view/detail/window_module.h"
#include "app/view/rotation.h"
#include "app/view/viewer.h"
#include "core/eval/point_evaluator.h"
#include "core/expr/compile.h"
#include "core/io/animation_io.h"
#include "core/render/point_rule.h"
#include "core/shade/colormap.h"
#include "core/shade/shading.h"
#include "core/util/number_text.h"
#include "gl/renderer_factory.h"
#include "pipeline/backend_suite.h"
#include "pipeline/overlay.h"

namespace {

// Keeps the display's GL driver (Mesa's *_dri.so) loaded until the process ends: glfwTerminate
// unloads it, and the few allocations the driver keeps past its own teardown then point into
// an unmapped library, which LeakSanitizer reports as leaks of an unknown module (the asan
// preset's viewer tests; tests/lsan.supp names the driver once it stays mapped). A process
// exits right after glfwTerminate anyway, so nothing is held longer than it would be.
void keep_gl_driver_loaded() {
  dl_iterate_phdr(
      [](dl_phdr_info* info, size_t, void*) {
        const char* name = info->dlpi_name;
        if (name && std::strstr(name, "_dri.so")) dlopen(name, RTLD_NOW | RTLD_NOLOAD | RTLD_NODELETE);
        return 0;
      },
      nullptr);
}

}  // namespace

namespace surf4::viewer {
namespace {

using Clock = std::chrono::steady_clock;

double ms_between(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double, std::milli>(b - a).count(); }

double max_of(const std::vector<double>& v) { return v.empty() ? 0 : *std::max_element(v.begin(), v.end()); }

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  const std::size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// The window's own GL calls (a texture, its pixel buffer and a framebuffer to blit from),
// loaded through GLFW from the window's context.
#define SURF4_VIEW_GL(X)                                   \
  X(PFNGLGETSTRINGPROC, GetString)                         \
  X(PFNGLVIEWPORTPROC, Viewport)                           \
  X(PFNGLCLEARCOLORPROC, ClearColor)                       \
  X(PFNGLCLEARPROC, Clear)                                 \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                     \
  X(PFNGLGENTEXTURESPROC, GenTextures)                     \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)               \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                     \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                 \
  X(PFNGLTEXIMAGE2DPROC, TexImage2D)                       \
  X(PFNGLTEXSUBIMAGE2DPROC, TexSubImage2D)                 \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                       \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                 \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                       \
  X(PFNGLBUFFERDATAPROC, BufferData)                       \
  X(PFNGLMAPBUFFERRANGEPROC, MapBufferRange)               \
  X(PFNGLUNMAPBUFFERPROC, UnmapBuffer)                     \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)             \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)       \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)             \
  X(PFNGLFRAMEBUFFERTEXTURE2DPROC, FramebufferTexture2D)   \
  X(PFNGLBLITFRAMEBUFFERPROC, BlitFramebuffer)             \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                       \
  X(PFNGLREADPIXELSPROC, ReadPixels)                       \
  X(PFNGLFINISHPROC, Finish)                               \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                     \
  X(PFNGLFENCESYNCPROC, FenceSync)                         \
  X(PFNGLCLIENTWAITSYNCPROC, ClientWaitSync)               \
  X(PFNGLDELETESYNCPROC, DeleteSync)

// GL 4.4 (or ARB_buffer_storage): loaded where the context has it, else left null.
#define SURF4_VIEW_GL_44(X) X(PFNGLBUFFERSTORAGEPROC, BufferStorage)

struct WindowGl {
#define SURF4_VIEW_GL_MEMBER(type, name) type name = nullptr;
  SURF4_VIEW_GL(SURF4_VIEW_GL_MEMBER)
  SURF4_VIEW_GL_44(SURF4_VIEW_GL_MEMBER)
#undef SURF4_VIEW_GL_MEMBER
  int version = 0;  // major * 10 + minor
  void load() {
#define SURF4_VIEW_GL_LOAD(type, name)                                                  \
  name = reinterpret_cast<type>(glfwGetProcAddress("gl" #name));                        \
  if (!name) throw Error(ErrorCategory::System, "surf4 view: OpenGL function gl" #name " is missing");
    SURF4_VIEW_GL(SURF4_VIEW_GL_LOAD)
#undef SURF4_VIEW_GL_LOAD
    GLint major = 0, minor = 0;
    GetIntegerv(GL_MAJOR_VERSION, &major);
    GetIntegerv(GL_MINOR_VERSION, &minor);
    version = major * 10 + minor;
    // A GetProcAddress answer means nothing by itself (GLX returns stubs for any name): the
    // version or the extension decides.
    if (version >= 44 || glfwExtensionSupported("GL_ARB_buffer_storage")) {
#define SURF4_VIEW_GL_LOAD_44(type, name) name = reinterpret_cast<type>(glfwGetProcAddress("gl" #name));
      SURF4_VIEW_GL_44(SURF4_VIEW_GL_LOAD_44)
#undef SURF4_VIEW_GL_LOAD_44
    }
  }
  bool has_buffer_storage() const { return BufferStorage != nullptr; }
};

// The frame on screen: a texture filled from a pixel buffer, blitted to the window. The pixels
// reach the buffer in one of two ways (FrameUpload): a buffer orphaned and mapped each frame,
// or one persistent, coherent mapping of a ring of three frames, each guarded by a fence until
// GL has copied it into the texture (bench/RESULTS.md, "surf4 view: interaction latency, the
// upload").
class FrameTexture {
 public:
  FrameTexture(const WindowGl& gl, FrameUpload upload) : gl_(gl), upload_(upload) {
    if (upload_ == FrameUpload::Persistent && !gl_.has_buffer_storage()) upload_ = FrameUpload::PixelBuffer;
    gl_.GenTextures(1, &tex_);
    gl_.GenBuffers(1, &pbo_);
    gl_.GenFramebuffers(1, &fbo_);
  }
  ~FrameTexture() {
    release_ring();
    gl_.DeleteFramebuffers(1, &fbo_);
    gl_.DeleteBuffers(1, &pbo_);
    gl_.DeleteTextures(1, &tex_);
  }
  FrameTexture(const FrameTexture&) = delete;
  FrameTexture& operator=(const FrameTexture&) = delete;

  FrameUpload upload_kind() const { return upload_; }

  void upload(const Image& image) {
    const std::size_t bytes = 4 * image.pixels();
    gl_.BindTexture(GL_TEXTURE_2D, tex_);
    if (image.width != w_ || image.height != h_) {
      w_ = image.width, h_ = image.height;
      gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
      gl_.TexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
      gl_.TexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w_, h_, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
      gl_.FramebufferTexture2D(GL_READ_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, tex_, 0);
      gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    }
    gl_.PixelStorei(GL_UNPACK_ALIGNMENT, 4);
    if (upload_ == FrameUpload::Persistent) {
      upload_persistent(image, bytes);
    } else {
      // Orphaned each frame: the copy into it returns at once, and the driver moves it into the
      // texture without stalling on the previous frame.
      gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo_);
      gl_.BufferData(GL_PIXEL_UNPACK_BUFFER, static_cast<GLsizeiptr>(bytes), nullptr, GL_STREAM_DRAW);
      void* dst = gl_.MapBufferRange(GL_PIXEL_UNPACK_BUFFER, 0, static_cast<GLsizeiptr>(bytes),
                                     GL_MAP_WRITE_BIT | GL_MAP_INVALIDATE_BUFFER_BIT);
      if (dst) {
        std::memcpy(dst, image.rgba8.data(), bytes);
        gl_.UnmapBuffer(GL_PIXEL_UNPACK_BUFFER);
        gl_.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
      }
    }
    gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
  }

  // Image row 0 is the bottom row, as in GL: the blit needs no flip.
  void draw(int fb_width, int fb_height) const {
    if (!w_) return;
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, fbo_);
    gl_.BindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
    gl_.BlitFramebuffer(0, 0, w_, h_, 0, 0, fb_width, fb_height, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
  }

 private:
  static constexpr int kRing = 3;

  void upload_persistent(const Image& image, std::size_t bytes) {
    if (bytes != slot_bytes_) {
      release_ring();
      // Storage is immutable: a new size is a new buffer.
      gl_.DeleteBuffers(1, &pbo_);
      gl_.GenBuffers(1, &pbo_);
      gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo_);
      const GLbitfield flags = GL_MAP_WRITE_BIT | GL_MAP_PERSISTENT_BIT | GL_MAP_COHERENT_BIT;
      const auto total = static_cast<GLsizeiptr>(kRing * bytes);
      gl_.BufferStorage(GL_PIXEL_UNPACK_BUFFER, total, nullptr, flags);
      ring_ = static_cast<unsigned char*>(gl_.MapBufferRange(GL_PIXEL_UNPACK_BUFFER, 0, total, flags));
      if (!ring_) {
        // The driver refused the mapping: the orphaned buffer from now on.
        upload_ = FrameUpload::PixelBuffer;
        gl_.DeleteBuffers(1, &pbo_);
        gl_.GenBuffers(1, &pbo_);
        std::fprintf(stderr, "surf4 view: the persistent mapping failed; uploading through a pixel buffer\n");
        return upload(image);
      }
      slot_bytes_ = bytes;
    }
    gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo_);
    slot_ = (slot_ + 1) % kRing;
    if (fence_[slot_]) {
      // Three frames back: long since copied, unless the driver queues that far.
      gl_.ClientWaitSync(fence_[slot_], GL_SYNC_FLUSH_COMMANDS_BIT, 1000000000);
      gl_.DeleteSync(fence_[slot_]);
      fence_[slot_] = nullptr;
    }
    const std::size_t offset = slot_ * bytes;
    std::memcpy(ring_ + offset, image.rgba8.data(), bytes);
    gl_.TexSubImage2D(GL_TEXTURE_2D, 0, 0, 0, w_, h_, GL_RGBA, GL_UNSIGNED_BYTE,
                      reinterpret_cast<const void*>(offset));  // NOLINT(performance-no-int-to-ptr): GL passes a buffer offset as a pointer
    fence_[slot_] = gl_.FenceSync(GL_SYNC_GPU_COMMANDS_COMPLETE, 0);
  }

  void release_ring() {
    for (GLsync& f : fence_) {
      if (f) gl_.DeleteSync(f);
      f = nullptr;
    }
    if (ring_) {
      gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, pbo_);
      gl_.UnmapBuffer(GL_PIXEL_UNPACK_BUFFER);
      gl_.BindBuffer(GL_PIXEL_UNPACK_BUFFER, 0);
      ring_ = nullptr;
    }
    slot_bytes_ = 0;
  }

  const WindowGl& gl_;
  FrameUpload upload_;
  GLuint tex_ = 0, pbo_ = 0, fbo_ = 0;
  int w_ = 0, h_ = 0;
  unsigned char* ring_ = nullptr;  // the persistent mapping, kRing frames
  std::size_t slot_bytes_ = 0;
  int slot_ = 0;
  GLsync fence_[kRing] = {};
};

// Where render's own GL renderer runs for a screenshot. It binds its own context (OSMesa or
// EGL) for each call and releases it after, which on the window's thread would unbind the
// window's GLX context under the driver (Mesa's contexts share one per-thread current
// context): so with the GL backend a screenshot renders on a thread of its own, the window's
// thread waiting for it. With the splatter, calls run in place.
class RenderThread {
 public:
  explicit RenderThread(bool own_thread) {
    if (own_thread) worker_ = std::thread([this] { loop(); });
  }
  ~RenderThread() {
    if (!worker_.joinable()) return;
    {
      std::lock_guard lock(mutex_);
      stop_ = true;
    }
    cv_.notify_all();
    worker_.join();
  }
  RenderThread(const RenderThread&) = delete;
  RenderThread& operator=(const RenderThread&) = delete;

  // Runs `f` there and waits; its exception comes back here.
  void run(const std::function<void()>& f) {
    if (!worker_.joinable()) return f();
    std::unique_lock lock(mutex_);
    task_ = &f;
    error_ = nullptr;
    cv_.notify_all();
    cv_.wait(lock, [this] { return task_ == nullptr; });
    if (error_) std::rethrow_exception(error_);
  }

 private:
  void loop() {
    std::unique_lock lock(mutex_);
    while (true) {
      cv_.wait(lock, [this] { return stop_ || task_ != nullptr; });
      if (stop_) return;
      try {
        (*task_)();
      } catch (...) {
        error_ = std::current_exception();
      }
      task_ = nullptr;
      cv_.notify_all();
    }
  }

  std::thread worker_;
  std::mutex mutex_;
  std::condition_variable cv_;
  const std::function<void()>* task_ = nullptr;
  std::exception_ptr error_;
  bool stop_ = false;
};

// The full-quality frame of the splatter, drawn off the window's thread by a renderer of its
// own while the window keeps answering input; a frame for a view that has changed meanwhile
// is dropped.
class FullFrame {
 public:
  ~FullFrame() { wait(); }
  void start(Renderer& renderer, const FrameUniforms& u, const SplatSettings& settings, uint64_t version) {
    wait();
    version_ = version;
    ready_ = false;
    busy_ = true;
    worker_ = std::thread([this, &renderer, u, settings] {
      const auto t0 = Clock::now();
      try {
        renderer.draw_into(u, settings, image_);
      } catch (const std::exception& e) {
        error_ = e.what();
      }
      ms_ = ms_between(t0, Clock::now());
      ready_ = true;
    });
  }
  void wait() {
    if (worker_.joinable()) worker_.join();
    busy_ = false;
  }
  bool busy() const { return busy_; }
  bool ready() const { return busy_ && ready_; }
  // The frame (after ready()); the caller checks its version.
  const Image& take(uint64_t* version, double* ms) {
    wait();
    *version = version_, *ms = ms_;
    if (!error_.empty()) throw Error(ErrorCategory::System, "surf4 view: " + error_);
    return image_;
  }

 private:
  std::thread worker_;
  std::atomic<bool> ready_{false};
  bool busy_ = false;
  Image image_;
  uint64_t version_ = 0;
  double ms_ = 0;
  std::string error_;
};

// What a background job makes: the points (sampled again, or the old ones) prepared for drawing.
struct Prepared {
  std::shared_ptr<const PointSet> points;
  PreparedScene scene;
  double auto_lo = 0, auto_hi = 0;  // the transfer's range over the points
  Scene from;                       // the scene it was made for
};

struct JobCancelled {};

// Sampling and preparation off the window's thread: the old points stay on screen until the new
// ones are ready, and a new request cancels the one running (at its next progress report).
class BackgroundJob {
 public:
  ~BackgroundJob() { cancel(); }
  void start(const Scene& request, std::shared_ptr<const PointSet> reuse, const ViewerHooks& hooks) {
    cancel();
    cancel_ = std::make_shared<std::atomic<bool>>(false);
    progress_ = 0;
    running_ = true;
    std::shared_ptr<std::atomic<bool>> flag = cancel_;
    // Half the cores (at least one), so that the frames keep the others; the sampler and the
    // boundary distance give the same results on any number of threads.
    Scene scene = request;
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int asked = request.threads > 0 ? request.threads : cores;
    scene.threads = std::max(1, asked / 2);
    worker_ = std::thread([this, scene, request, reuse, &hooks, flag] {
      try {
        std::shared_ptr<const PointSet> points = reuse;
        if (!points) {
          auto progress = [this, flag](double f, const char* stage) {
            if (*flag) throw JobCancelled{};
            progress_ = f;
            std::lock_guard lock(mutex_);
            stage_ = stage ? stage : "";
          };
          points = std::make_shared<const PointSet>(hooks.points(scene, progress));
        }
        if (*flag) throw JobCancelled{};
        auto p = std::make_unique<Prepared>();
        p->points = points;
        p->from = request;
        Scene auto_range = scene;
        auto_range.range.reset();
        p->scene = prepare_scene(auto_range, *points, hooks.surface(scene), Image::Format::RGBA8);
        p->auto_lo = p->scene.lo, p->auto_hi = p->scene.hi;
        std::lock_guard lock(mutex_);
        if (!*flag) result_ = std::move(p);
      } catch (const JobCancelled&) {
      } catch (const std::exception& e) {
        std::lock_guard lock(mutex_);
        if (!*flag) error_ = e.what();
      }
      running_ = false;
    });
  }
  void cancel() {
    if (cancel_) *cancel_ = true;
    if (worker_.joinable()) worker_.join();
    running_ = false;
  }
  bool running() const { return running_; }
  double progress() const { return progress_; }
  std::string stage() {
    std::lock_guard lock(mutex_);
    return stage_;
  }
  std::unique_ptr<Prepared> take() {
    std::lock_guard lock(mutex_);
    return std::move(result_);
  }
  std::string take_error() {
    std::lock_guard lock(mutex_);
    std::string e;
    std::swap(e, error_);
    return e;
  }

 private:
  std::thread worker_;
  std::shared_ptr<std::atomic<bool>> cancel_;
  std::atomic<bool> running_{false};
  std::atomic<double> progress_{0};
  std::mutex mutex_;
  std::string stage_, error_;
  std::unique_ptr<Prepared> result_;
};

// One scripted input: at `seconds` after the window opened (or after `frames` drawn frames),
// do `action` ("set OPTION VALUE", "key NAME", "pick X Y", "save", "quit").
// The panel's "Cross-check the GPU": the two-backend suite (pipeline/backend_suite.h, what
// `surf4 diff --suite` runs) on a thread of its own, with a GL renderer of its own, against the
// splatter; the summary shows in the panel and goes to stderr. The GL is the one in use: with
// --backend gl the window's driver (a context of a hidden window of the same display, current
// on the check's thread), otherwise the viewer's --gl-context. The script action
// `cross-check` presses the button (`await` waits for the result).
class CrossCheck {
 public:
  ~CrossCheck() { stop(); }
  bool running() const { return running_; }
  // On the window's thread (GLFW makes windows there only).
  void start(GlContextKind kind, bool window_driver) {
    if (running_) return;
    reap();
    if (window_driver) {
      glfwDefaultWindowHints();
      glfwWindowHint(GLFW_VISIBLE, GLFW_FALSE);
      glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, 4);
      glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, 5);
      glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
      glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
      hidden_ = glfwCreateWindow(16, 16, "surf4 cross-check", nullptr, nullptr);
      if (!hidden_) {
        set("cross-check: the window's driver gives no second OpenGL 4.5 context");
        return;
      }
    }
    running_ = true;
    set("cross-check: starting");
    GLFWwindow* hidden = hidden_;
    worker_ = std::thread([this, kind, hidden] {
      std::string text;
      if (hidden) glfwMakeContextCurrent(hidden);
      try {
        const std::unique_ptr<Renderer> gl =
            hidden ? GlRenderer::on_current_context(
                         [](const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }, kind)
                   : make_renderer(Backend::Gl, kind);
        const std::size_t total = backend_suite().size();
        std::size_t done = 0, passed = 0;
        std::string failed;
        run_backend_suite(*gl, 0.0, [&](const SuiteSceneResult& r) {
          if (cancel_) throw JobCancelled{};
          ++done, passed += r.pass;
          if (!r.pass) failed += " " + r.name;
          set("cross-check: " + std::to_string(done) + " of " + std::to_string(total) + " scenes");
        });
        const std::string on = gl->description() + (hidden ? " (the window's driver)" : kind == GlContextKind::Egl ? " (EGL)" : " (OSMesa)");
        text = passed == done ? "cross-check: all " + std::to_string(done) + " scenes PASS on " + on
                              : "cross-check: " + std::to_string(done - passed) + " of " + std::to_string(done) +
                                    " scenes FAIL on " + on + ":" + failed;
      } catch (const JobCancelled&) {
        text = "cross-check: cancelled";
      } catch (const std::exception& e) {
        text = std::string("cross-check: ") + e.what();
      }
      if (hidden) glfwMakeContextCurrent(nullptr);
      set(text);
      std::fprintf(stderr, "surf4 view: %s\n", text.c_str());
      running_ = false;
    });
  }
  std::string summary() {
    std::lock_guard lock(mutex_);
    return summary_;
  }
  // On the window's thread, once a check has ended: its thread joined, its window destroyed.
  void reap() {
    if (running_) return;
    if (worker_.joinable()) worker_.join();
    if (hidden_) glfwDestroyWindow(hidden_);
    hidden_ = nullptr;
  }
  // Before the window system closes.
  void stop() {
    cancel_ = true;
    if (worker_.joinable()) worker_.join();
    running_ = false;
    reap();
    cancel_ = false;
  }

 private:
  void set(const std::string& text) {
    std::lock_guard lock(mutex_);
    summary_ = text;
  }
  std::thread worker_;
  std::atomic<bool> running_{false}, cancel_{false};
  std::mutex mutex_;
  std::string summary_;
  GLFWwindow* hidden_ = nullptr;  // the check's context, with the window's driver
};

struct ScriptStep {
  double seconds = 0;
  std::string action;
};

std::vector<ScriptStep> read_script(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UsageError("--script '" + path + "': cannot read the file");
  std::vector<ScriptStep> steps;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const auto first = line.find_first_not_of(" \t");
    if (first == std::string::npos || line[first] == '#') continue;
    std::istringstream ls(line);
    ScriptStep s;
    if (!(ls >> s.seconds)) throw UsageError("--script '" + path + "' line " + std::to_string(n) + ": expected SECONDS ACTION");
    std::getline(ls >> std::ws, s.action);
    steps.push_back(s);
  }
  std::stable_sort(steps.begin(), steps.end(), [](const ScriptStep& a, const ScriptStep& b) { return a.seconds < b.seconds; });
  return steps;
}

// The scene's surface as the title names it.
std::string surface_name(const Scene& s) {
  if (!s.preset.empty()) return "preset " + s.preset;
  if (!s.points.empty()) return std::filesystem::path(s.points).filename().string();
  return s.f;
}

// The next free surf4-view-NNNN in the working directory (numbering on from the highest there).
int next_screenshot_number() {
  int highest = 0;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(".", ec)) {
    const std::string name = entry.path().filename().string();
    if (name.size() < 15 || name.rfind("surf4-view-", 0) != 0) continue;
    int n = 0, digits = 0;
    std::size_t k = 11;
    while (k < name.size() && std::isdigit(static_cast<unsigned char>(name[k])) && digits < 9) n = 10 * n + (name[k++] - '0'), ++digits;
    if (digits >= 4 && k < name.size() && name[k] == '.') highest = std::max(highest, n);
  }
  return highest + 1;
}

// The command line that renders or animates a scene: every option that differs from the
// defaults (the angles left to the caller).
std::string scene_arguments(const Scene& s) {
  const Scene d{};
  std::string out;
  for (const FieldInfo& f : scene_fields()) {
    if (!f.has_option || f.name == "angles") continue;
    const std::string v = field_text(s, f), dv = field_text(d, f);
    if (v == dv) continue;
    const bool plain = v.find_first_of(" \t\"'*;|&$()^") == std::string::npos && !v.empty();
    out += " " + f.option() + " " + (plain ? v : "\"" + v + "\"");
  }
  if (s.width != d.width || s.height != d.height) out += " --size " + std::to_string(s.width) + "x" + std::to_string(s.height);
  return out;
}

std::string angles_text(const Angles& a) {
  std::string out;
  for (int k = 0; k < 6; ++k) out += (k ? "," : "") + shortest_text(a[k]);
  return out;
}

// A string as JSON writes it (quotes, backslashes and control characters escaped).
std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (c == '\n') out += "\\n";
    else if (static_cast<unsigned char>(c) >= 0x20) out += c;
  }
  return out + "\"";
}

struct PickResult {
  bool found = false;
  std::size_t index = 0;
  int px = 0, py = 0;
  Vec4d p{};
  double f_norm = 0, transfer = 0, boundary = 0;
};

class Viewer {
 public:
  Viewer(const Scene& scene, const ViewerOptions& options, const ViewerHooks& hooks)
      : scene_(scene), options_(options), hooks_(hooks) {}
  ~Viewer() { shutdown(); }
  Viewer(const Viewer&) = delete;
  Viewer& operator=(const Viewer&) = delete;

  void run();

 private:
  void open_window();
  void shutdown();
  void load_points();
  void apply_prepared(std::unique_ptr<Prepared> p);
  void sync_prepared();
  // Draws the frame: into frame_, or (true) straight into the GL renderer's framebuffer.
  bool render_frame(bool full_quality, double* ms_render);
  // Uploads a frame, with the scene's picture aids (colour bar, axes) drawn over a copy of it.
  void show(const Image& image);
  void build_panel();
  void on_key(int key, int mods);
  void on_mouse_button(int button, int action, int mods);
  void on_cursor(double x, double y);
  void on_scroll(double dy);
  void turn(int i, int j, double radians);
  void set_rotation(const Mat4d& R);
  void screenshot();
  void save_screenshot();
  void pick(int px, int py);
  void request_resample(bool new_points);
  void set_transfer(const std::string& text);
  void run_script_step(const std::string& action);
  Image read_window() const;
  void finish_recording();
  void changed() {
    dirty_ = true;
    ++version_;
    last_motion_ = Clock::now();
  }
  // One input event as GLFW delivers it: handled by `handle`, and timed when it changes the view.
  template <class Handle>
  void input(Handle&& handle) {
    const auto delivered = Clock::now();
    const uint64_t before = version_;
    if (!poll_saw_event_) {
      // An event handled at once by a wait that had slept arrived as it was delivered; one found
      // queued may have waited there since the previous poll returned.
      poll_saw_event_ = true;
      arrival_floor_ = delivered - poll_entered_ > std::chrono::milliseconds(1) ? delivered : prev_poll_left_;
    }
    handle();
    if (version_ != before) pending_inputs_.push_back({delivered, arrival_floor_, version_});
  }
  // Before and after each poll of the window system's events.
  void poll(double timeout_seconds) {
    poll_entered_ = Clock::now();
    poll_saw_event_ = false;
    if (timeout_seconds > 0) glfwWaitEventsTimeout(timeout_seconds);
    else glfwPollEvents();
    prev_poll_left_ = Clock::now();
  }
  // The frame drawn from version `drawn` is on screen: the inputs it reflects are timed.
  void presented(uint64_t drawn, Clock::time_point at) {
    std::size_t kept = 0;
    for (const PendingInput& p : pending_inputs_) {
      if (p.version <= drawn) {
        latency_ms_.push_back(ms_between(p.delivered, at));
        latency_bound_ms_.push_back(ms_between(p.earliest, at));
      } else {
        pending_inputs_[kept++] = p;
      }
    }
    pending_inputs_.resize(kept);
  }

  Scene scene_;
  ViewerOptions options_;
  const ViewerHooks& hooks_;
  GLFWwindow* window_ = nullptr;
  bool imgui_ = false;
  WindowGl gl_;
  std::unique_ptr<FrameTexture> texture_;
  std::unique_ptr<RenderThread> render_thread_;
  std::unique_ptr<Renderer> renderer_;
  GlRenderer* window_gl_ = nullptr;  // renderer_, when it is the GL renderer in the window's context
  unsigned direct_fbo_ = 0;  // the GL renderer's framebuffer holds the frame on screen (0: the texture does)
  std::string gl_renderer_name_, renderer_description_;
  std::unique_ptr<Prepared> prepared_;
  BackgroundJob job_;
  std::string job_error_;
  CrossCheck cross_check_;

  Mat4d rotation_ = identity4();
  Angles spin_base_{};
  Clock::time_point start_, last_motion_, spin_clock_;
  double spin_phase_ = 0;
  bool dirty_ = true, need_full_ = false, show_panel_ = true, quit_ = false;
  uint64_t version_ = 0;       // counts the changes of what the frame shows
  std::unique_ptr<Renderer> full_renderer_;  // the splatter's full-quality frames (FullFrame)
  FullFrame full_;
  Image frame_;
  Image aided_;  // the frame with the picture aids, when the scene asks for them
  int dragging_ = -1, drag_mods_ = 0;
  double last_x_ = 0, last_y_ = 0, press_x_ = 0, press_y_ = 0, cursor_x_ = 0, cursor_y_ = 0;
  bool moved_since_press_ = false;

  std::string transfer_text_, transfer_error_, domain_text_, status_;
  std::vector<Angles> keyframes_;
  std::optional<PickResult> picked_;
  std::vector<std::string> saved_;
  std::string capture_path_, record_path_;  // the window (panel included) into a PNG, or a GIF
  int record_frames_ = 0;
  std::vector<Image> recorded_;
  std::vector<ScriptStep> script_;
  std::size_t script_next_ = 0;

  std::vector<double> frame_ms_, render_ms_, upload_ms_;
  std::vector<double> full_ms_;  // the splatter's full-quality frames, drawn off the window's thread
  // Interaction latency (docs/DESIGN.md §13): per input event that changed
  // the view, from its delivery (and from the earliest it can have arrived unseen) to the first
  // frame on screen that reflects it.
  struct PendingInput {
    Clock::time_point delivered, earliest;
    uint64_t version;  // the view's version once the event was handled
  };
  std::vector<PendingInput> pending_inputs_;
  std::vector<double> latency_ms_, latency_bound_ms_;
  Clock::time_point poll_entered_, prev_poll_left_, arrival_floor_;
  bool poll_saw_event_ = false;
  double max_gap_ms_ = 0;
  Clock::time_point last_frame_;
  bool have_last_frame_ = false;
  std::size_t frames_ = 0, frames_direct_ = 0;  // drawn; of those, blitted from the GL renderer's framebuffer
};

void Viewer::open_window() {
  const char* display = std::getenv("DISPLAY");
  const char* wayland = std::getenv("WAYLAND_DISPLAY");
  if ((!display || !*display) && (!wayland || !*wayland)) throw UsageError("surf4 view: no display (set DISPLAY or use surf4 render)");
  if (!glfwInit()) throw UsageError("surf4 view: no display (set DISPLAY or use surf4 render): the window system did not open");
  const std::string title = "surf4 \xe2\x80\x94 " + surface_name(scene_);
  // OpenGL 4.5 core first (the GL renderer draws in this context; the splatter's frames use its
  // persistent mapping), then 3.3 core, where the splatter's frames need no more.
  auto open = [&](int major, int minor) {
    glfwDefaultWindowHints();
    glfwWindowHint(GLFW_CONTEXT_VERSION_MAJOR, major);
    glfwWindowHint(GLFW_CONTEXT_VERSION_MINOR, minor);
    glfwWindowHint(GLFW_OPENGL_PROFILE, GLFW_OPENGL_CORE_PROFILE);
    glfwWindowHint(GLFW_OPENGL_FORWARD_COMPAT, GLFW_TRUE);
    glfwWindowHint(GLFW_RESIZABLE, GLFW_FALSE);
    window_ = glfwCreateWindow(scene_.width, scene_.height, title.c_str(), nullptr, nullptr);
  };
  glfwSetErrorCallback(nullptr);  // a refused version is answered below, not printed
  open(4, 5);
  if (!window_ && scene_.backend == Backend::Gl)
    throw UsageError(
        "surf4 view --backend gl: this display's OpenGL driver gives no OpenGL 4.5 core context, which the GL "
        "renderer needs in the window (use --backend raster, or surf4 render --backend gl)");
  if (!window_) open(3, 3);
  if (!window_) throw UsageError("surf4 view: cannot open an OpenGL 3.3 core window on this display (set DISPLAY or use surf4 render)");
  glfwMakeContextCurrent(window_);
  keep_gl_driver_loaded();
  glfwSwapInterval(0);
  gl_.load();
  const auto* name = reinterpret_cast<const char*>(gl_.GetString(GL_RENDERER));
  gl_renderer_name_ = name ? name : "";
  texture_ = std::make_unique<FrameTexture>(gl_, options_.upload);

  glfwSetWindowUserPointer(window_, this);
  glfwSetKeyCallback(window_, [](GLFWwindow* w, int key, int, int action, int mods) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    if (action == GLFW_PRESS || action == GLFW_REPEAT) v->input([&] { v->on_key(key, mods); });
  });
  glfwSetMouseButtonCallback(window_, [](GLFWwindow* w, int button, int action, int mods) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    v->input([&] { v->on_mouse_button(button, action, mods); });
  });
  glfwSetCursorPosCallback(window_, [](GLFWwindow* w, double x, double y) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    v->input([&] { v->on_cursor(x, y); });
  });
  glfwSetScrollCallback(window_, [](GLFWwindow* w, double, double dy) {
    Viewer* v = static_cast<Viewer*>(glfwGetWindowUserPointer(w));
    v->input([&] { v->on_scroll(dy); });
  });

  IMGUI_CHECKVERSION();
  ImGui::CreateContext();
  ImGui::GetIO().IniFilename = nullptr;
  ImGui::StyleColorsDark();
  // Installs its callbacks after ours, calling ours first.
  ImGui_ImplGlfw_InitForOpenGL(window_, true);
  ImGui_ImplOpenGL3_Init("#version 330 core");
  imgui_ = true;
}

void Viewer::shutdown() {
  job_.cancel();
  full_.wait();
  render_thread_.reset();
  cross_check_.stop();
  if (window_) glfwMakeContextCurrent(window_);
  window_gl_ = nullptr;
  renderer_.reset();  // in the window's context, for the GL renderer's objects
  if (imgui_) {
    ImGui_ImplOpenGL3_Shutdown();
    ImGui_ImplGlfw_Shutdown();
    ImGui::DestroyContext();
    imgui_ = false;
  }
  texture_.reset();
  if (window_) {
    glfwDestroyWindow(window_);
    window_ = nullptr;
    glfwTerminate();
  }
}

void Viewer::load_points() {
  // The first points are sampled before the window is usable (as render does); later ones in
  // the background.
  auto p = std::make_unique<Prepared>();
  p->points = std::make_shared<const PointSet>(hooks_.points(scene_, {}));
  p->from = scene_;
  Scene auto_range = scene_;
  auto_range.range.reset();
  p->scene = prepare_scene(auto_range, *p->points, hooks_.surface(scene_), Image::Format::RGBA8);
  p->auto_lo = p->scene.lo, p->auto_hi = p->scene.hi;
  // One zoom and centre for the session (fitted once, as animate does), written into the scene
  // so that its file renders the same view.
  if (!scene_.scale || !scene_.center) {
    const View v = scene_view(scene_, *p->points);
    scene_.scale = v.scale;
    scene_.center = v.center;
  }
  apply_prepared(std::move(p));
}

void Viewer::apply_prepared(std::unique_ptr<Prepared> p) {
  // The full frame in flight draws the old points: it ends before they are freed.
  full_.wait();
  prepared_ = std::move(p);
  renderer_->upload(prepared_->scene.points);
  if (full_renderer_) full_renderer_->upload(prepared_->scene.points);
  sync_prepared();
  changed();
}

// The view-independent settings that need no new preparation, from the scene.
void Viewer::sync_prepared() {
  PreparedScene& ps = prepared_->scene;
  const Scene& s = scene_;
  ps.light = shade::Illumination{s.ambient, s.specular, s.silhouette, s.boundary};
  if (const shade::Colormap* cm = shade::find_colormap(s.colormap)) ps.colormap = cm;
  ps.lo = s.range ? (*s.range)[0] : prepared_->auto_lo;
  ps.hi = s.range ? (*s.range)[1] : prepared_->auto_hi;
  ps.settings.composite = s.composite;
  ps.settings.splat = s.splat;
  ps.settings.surfel_scale = static_cast<float>(s.surfel_scale);
  ps.settings.point_size = s.point_size;
  for (int c = 0; c < 4; ++c) ps.settings.background[c] = static_cast<float>(s.background[c]);
  ps.settings.exposure = static_cast<float>(s.exposure);
}

bool Viewer::render_frame(bool full_quality, double* ms_render) {
  const View view = scene_view(scene_, *prepared_->points);
  const FrameUniforms u = prepared_->scene.uniforms(view);
  SplatSettings settings = prepared_->scene.settings;
  if (!full_quality) {
    // Moving: the paper's point splats, last point wins (a few ms for millions of points).
    settings.splat = SplatMode::Point;
    settings.composite = Composite::Over;
  }
  const auto t0 = Clock::now();
  // The GL renderer's own framebuffer is the frame when GL completes it by itself (point
  // splats, over) and no picture aid is drawn over it on the CPU.
  unsigned fbo = 0;
  if (window_gl_ && !scene_.colorbar && !scene_.axes) fbo = window_gl_->draw_to_framebuffer(u, settings);
  if (!fbo) renderer_->draw_into(u, settings, frame_);
  *ms_render = ms_between(t0, Clock::now());
  if (fbo) direct_fbo_ = fbo;
  return fbo != 0;
}

void Viewer::show(const Image& image) {
  direct_fbo_ = 0;
  if (!scene_.colorbar && !scene_.axes) {
    texture_->upload(image);
    return;
  }
  aided_ = image;
  try {
    draw_overlays(aided_, overlay_request(scene_, prepared_->scene), scene_view(scene_, *prepared_->points));
  } catch (const Error& e) {
    std::fprintf(stderr, "surf4: %s (the picture aids are off)\n", e.what());
    scene_.colorbar = scene_.axes = false;
  }
  texture_->upload(aided_);
}

void Viewer::set_rotation(const Mat4d& R) {
  scene_.angles = tidy_angles(decompose_rotation(R));
  rotation_ = view_rotation(scene_.angles);
  changed();
}

void Viewer::turn(int i, int j, double radians) { set_rotation(turn_screen(rotation_, i, j, radians)); }

void Viewer::on_key(int key, int mods) {
  const bool shift = mods & GLFW_MOD_SHIFT, ctrl = mods & GLFW_MOD_CONTROL;
  // Ctrl+S saves even while a text field of the panel has the keyboard.
  if (ImGui::GetIO().WantCaptureKeyboard && !(ctrl && key == GLFW_KEY_S)) return;
  const double step = std::numbers::pi / 12;  // 15 degrees
  const int hidden = shift ? 3 : 2;
  switch (key) {
    case GLFW_KEY_ESCAPE:
    case GLFW_KEY_Q: quit_ = true; break;
    case GLFW_KEY_TAB: show_panel_ = !show_panel_; break;
    case GLFW_KEY_LEFT: turn(0, hidden, -step); break;
    case GLFW_KEY_RIGHT: turn(0, hidden, step); break;
    case GLFW_KEY_UP: turn(1, hidden, step); break;
    case GLFW_KEY_DOWN: turn(1, hidden, -step); break;
    case GLFW_KEY_R:
      set_rotation(identity4());
      break;
    case GLFW_KEY_K: keyframes_.push_back(scene_.angles); break;
    case GLFW_KEY_S:
      if (ctrl) screenshot();
      break;
    default:
      if (key >= GLFW_KEY_1 && key <= GLFW_KEY_6) set_rotation(plane_view(key - GLFW_KEY_1));
      break;
  }
}

void Viewer::on_mouse_button(int button, int action, int mods) {
  if (action == GLFW_PRESS) {
    if (ImGui::GetIO().WantCaptureMouse) return;
    dragging_ = button;
    drag_mods_ = mods;
    // The position of the last motion event, not the pointer's now: events queued while a
    // frame was drawn are replayed in order.
    last_x_ = cursor_x_, last_y_ = cursor_y_;
    press_x_ = last_x_, press_y_ = last_y_;
    moved_since_press_ = false;
  } else if (action == GLFW_RELEASE && button == dragging_) {
    if (button == GLFW_MOUSE_BUTTON_LEFT && !moved_since_press_) pick(static_cast<int>(press_x_), static_cast<int>(press_y_));
    dragging_ = -1;
  }
}

void Viewer::on_cursor(double x, double y) {
  cursor_x_ = x, cursor_y_ = y;
  if (dragging_ < 0) return;
  const double dx = x - last_x_, dy = y - last_y_;
  last_x_ = x, last_y_ = y;
  if (std::abs(x - press_x_) + std::abs(y - press_y_) > 2) moved_since_press_ = true;
  if (!moved_since_press_ || (dx == 0 && dy == 0)) return;
  // A drag across the shorter side of the window turns by 180 degrees.
  const double k = std::numbers::pi / std::min(scene_.width, scene_.height);
  if (dragging_ == GLFW_MOUSE_BUTTON_LEFT) {
    if (drag_mods_ & GLFW_MOD_CONTROL) {
      turn(0, 1, -k * dx);
    } else {
      const int hidden = (drag_mods_ & GLFW_MOD_SHIFT) ? 3 : 2;
      Mat4d R = turn_screen(rotation_, 0, hidden, k * dx);
      R = turn_screen(R, 1, hidden, -k * dy);
      set_rotation(R);
    }
  } else if (dragging_ == GLFW_MOUSE_BUTTON_RIGHT) {
    const View v = scene_view(scene_, *prepared_->points);
    const auto ndc = v.ndc_scale();
    const double sx = dx * 2.0 / (scene_.width * ndc[0]), sy = -dy * 2.0 / (scene_.height * ndc[1]);
    ScenePoint4 c = *scene_.center;
    for (int a = 0; a < 4; ++a) c[a] -= (sx * v.m1()[a] + sy * v.m2()[a]) / v.scale;
    scene_.center = c;
    changed();
  }
}

void Viewer::on_scroll(double dy) {
  if (ImGui::GetIO().WantCaptureMouse) return;
  scene_.scale = *scene_.scale * std::pow(1.1, dy);
  changed();
}

void Viewer::screenshot() {
  try {
    save_screenshot();
    status_.clear();
  } catch (const std::exception& e) {
    // A failed write (a full disk, a folder not writable) leaves the session open.
    status_ = std::string("screenshot failed: ") + e.what();
    std::fprintf(stderr, "surf4 view: %s\n", status_.c_str());
  }
}

void Viewer::save_screenshot() {
  const int n = next_screenshot_number();
  char base[32];
  std::snprintf(base, sizeof base, "surf4-view-%04d", n);
  const std::string png = std::string(base) + ".png", toml = std::string(base) + ".toml";
  // Exactly render's path: the scene's own backend, all of it prepared afresh.
  Image image;
  render_thread_->run([&] {
    image = render_scene(scene_, *prepared_->points, hooks_.surface(scene_), Image::Format::RGBA8, nullptr, options_.gl_context);
  });
  hooks_.write(image, png, scene_, toml);
  saved_.push_back(png);
  if (!options_.stats) {
    std::printf("%s %s\n", png.c_str(), toml.c_str());
    std::fflush(stdout);
  }
}

void Viewer::pick(int mx, int my) {
  const PointSet& pts = *prepared_->points;
  const View view = scene_view(scene_, pts);
  const FrameUniforms u = prepared_->scene.uniforms(view);
  const int X = mx, Y = scene_.height - 1 - my;  // image row 0 is the bottom one
  const int s = scene_.point_size;
  const SplatPoints& P = prepared_->scene.points;
  const glm::vec2 half(0.5f * static_cast<float>(u.width), 0.5f * static_cast<float>(u.height));
  PickResult r;
  r.px = X, r.py = Y;
  // The `over` winner of point splats: the last point in buffer order whose square covers the
  // pixel, by the splatter's own projection and pixel rule.
  for (std::size_t k = P.count; k-- > 0;) {
    const glm::vec2 ndc = shade::surf4_ndc(glm::vec4(P.px[k], P.py[k], P.pz[k], P.pw[k]), u.view);
    if (!(ndc.x >= -1.0f && ndc.x <= 1.0f && ndc.y >= -1.0f && ndc.y <= 1.0f)) continue;
    const glm::vec2 win = shade::surf4_window(ndc, half);
    const int x0 = first_covered_pixel(win.x, s), y0 = first_covered_pixel(win.y, s);
    if (X >= x0 && X < x0 + s && Y >= y0 && Y < y0 + s) {
      r.found = true;
      r.index = k;
      break;
    }
  }
  if (r.found) {
    const std::size_t k = r.index;
    for (int a = 0; a < 4; ++a) r.p[a] = pts.point(k)[a];
    try {
      PointEvaluator<double> F(hooks_.surface(scene_).map());
      double out[2] = {0, 0};
      F.eval(r.p.data(), out);
      r.f_norm = std::hypot(out[0], out[1]);
    } catch (const std::exception&) {
      r.f_norm = std::nan("");
    }
    r.transfer = P.t[k];
    r.boundary = P.d[k];
  }
  picked_ = r;
  if (!options_.stats) {
    if (r.found)
      std::printf("pick %d %d: point %zu at %.9g,%.9g,%.9g,%.9g |F| %.3g t %.6g D %.6g\n", X, Y, r.index, r.p[0], r.p[1], r.p[2],
                  r.p[3], r.f_norm, r.transfer, r.boundary);
    else
      std::printf("pick %d %d: background\n", X, Y);
    std::fflush(stdout);
  }
}

void Viewer::request_resample(bool new_points) {
  job_error_.clear();
  job_.start(scene_, new_points ? nullptr : prepared_->points, hooks_);
}

void Viewer::set_transfer(const std::string& text) {
  try {
    (void)compile_scalar(text, 4);
  } catch (const ExprError& e) {
    transfer_error_ = e.what();  // the old transfer stays in use
    return;
  }
  transfer_error_.clear();
  scene_.transfer = text;
  request_resample(false);
}

void Viewer::run_script_step(const std::string& action) {
  std::istringstream in(action);
  std::string verb;
  in >> verb;
  std::string rest;
  std::getline(in >> std::ws, rest);
  if (verb == "quit") {
    quit_ = true;
  } else if (verb == "save") {
    screenshot();
  } else if (verb == "pick") {
    int x = 0, y = 0;
    std::istringstream(rest) >> x >> y;
    pick(x, y);
  } else if (verb == "capture") {
    capture_path_ = rest;
  } else if (verb == "cross-check") {
    cross_check_.start(options_.gl_context, window_gl_ != nullptr);
  } else if (verb == "record") {
    std::istringstream rs(rest);
    rs >> record_path_ >> record_frames_;
    recorded_.clear();
  } else if (verb == "transfer") {
    set_transfer(rest);
  } else if (verb == "set") {
    std::istringstream rs(rest);
    std::string option, value;
    rs >> option;
    std::getline(rs >> std::ws, value);
    for (const FieldInfo& f : scene_fields()) {
      if (f.option() != option) continue;
      Scene next = scene_;
      set_field_text(next, f, value);
      validate_fields(next);
      const bool sampling = f.section == "sampling" || f.section == "surface";
      // The splat mode decides which points are prepared (surfels leave out those beyond the domain).
      const bool prepare = f.name == "boundary_distance" || f.name == "transfer" || f.name == "threads" ||
                           (f.name == "splat" && next.splat != prepared_->from.splat);
      scene_ = next;
      if (sampling) request_resample(true);
      else if (prepare) request_resample(false);
      else sync_prepared();
      changed();
      return;
    }
    throw UsageError("--script: unknown option '" + option + "'");
  } else {
    throw UsageError("--script: unknown action '" + action + "' (set, transfer, pick, save, capture, record, cross-check, await, quit)");
  }
}

// The window as it is on screen, panel included (the back buffer, before the swap).
Image Viewer::read_window() const {
  int w = 0, h = 0;
  glfwGetFramebufferSize(window_, &w, &h);
  Image image = Image::make(w, h, Image::Format::RGBA8);
  gl_.ReadBuffer(GL_BACK);
  gl_.PixelStorei(GL_PACK_ALIGNMENT, 4);
  gl_.ReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, image.rgba8.data());
  for (std::size_t k = 3; k < image.rgba8.size(); k += 4) image.rgba8[k] = 255;
  return image;
}

void Viewer::finish_recording() {
  AnimationSettings settings;
  settings.width = recorded_.front().width;
  settings.height = recorded_.front().height;
  settings.frames = static_cast<int>(recorded_.size());
  settings.fps = 20;
  std::unique_ptr<AnimationWriter> out = open_animation(animation_target(record_path_), settings, nullptr);
  for (int k = 0; k < settings.frames; ++k) out->append(out->encode(recorded_[k], k), k);
  out->finish();
  recorded_.clear();
  record_path_.clear();
}

void Viewer::build_panel() {
  if (!show_panel_) return;
  ImGui::SetNextWindowPos(ImVec2(8, 8), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowSize(ImVec2(270, static_cast<float>(std::min(scene_.height - 16, 760))), ImGuiCond_FirstUseEver);
  ImGui::SetNextWindowBgAlpha(0.75f);
  ImGui::Begin("surf4 view (Tab hides)");
  ImGui::PushItemWidth(150);
  bool settings = false;
  ImGui::Text("frame %.1f ms, render %.1f ms%s", frame_ms_.empty() ? 0.0 : frame_ms_.back(),
              render_ms_.empty() ? 0.0 : render_ms_.back(), need_full_ ? " (moving)" : "");
  if (ImGui::CollapsingHeader("View", ImGuiTreeNodeFlags_DefaultOpen)) {
    static const char* const kAngle[6] = {"th1 xy", "th2 yz", "th3 zw", "th4 xy", "th5 yz", "th6 xy"};
    bool angles = false;
    for (int k = 0; k < 6; ++k) {
      float a = static_cast<float>(scene_.angles[k]);
      if (ImGui::SliderFloat(kAngle[k], &a, -180.0f, 180.0f, "%.1f")) scene_.angles[k] = a, angles = true;
    }
    if (angles) {
      rotation_ = view_rotation(scene_.angles);
      changed();
    }
    float zoom = static_cast<float>(*scene_.scale);
    if (ImGui::SliderFloat("zoom", &zoom, 0.05f, 50.0f, "%.3f", ImGuiSliderFlags_Logarithmic)) scene_.scale = zoom, changed();
    for (int k = 0; k < 6; ++k) {
      if (k) ImGui::SameLine();
      if (ImGui::SmallButton(plane_view_name(k))) set_rotation(plane_view(k));
    }
    if (ImGui::Button("Reset (R)")) set_rotation(identity4());
    ImGui::SameLine();
    if (ImGui::Button("Screenshot (Ctrl+S)")) screenshot();
    if (ImGui::Checkbox("spin", &options_.spin) && options_.spin) {
      spin_base_ = scene_.angles;  // from the view on screen
      spin_phase_ = 0;
      spin_clock_ = Clock::now();
    }
    if (!status_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", status_.c_str());
  }
  if (ImGui::CollapsingHeader("Surface and sampling", ImGuiTreeNodeFlags_DefaultOpen)) {
    ImGui::TextWrapped("%s", surface_name(scene_).c_str());
    ImGui::Text("%zu points", prepared_->points->size());
    if (scene_.points.empty()) {
      bool resample = false;
      ImGui::SliderInt("depth", &scene_.depth, 8, 36);
      resample |= ImGui::IsItemDeactivatedAfterEdit();
      ImGui::SliderInt("refine", &scene_.refine, 0, 4);
      resample |= ImGui::IsItemDeactivatedAfterEdit();
      ImGui::InputText("domain", &domain_text_);
      if (ImGui::IsItemDeactivatedAfterEdit()) {
        scene_.domain = domain_text_;
        resample = true;
      }
      if (resample) request_resample(true);
    }
    if (job_.running()) {
      ImGui::ProgressBar(static_cast<float>(job_.progress()), ImVec2(-1, 0), job_.stage().c_str());
      if (ImGui::SmallButton("cancel")) job_.cancel();
    }
    if (!job_error_.empty()) ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", job_error_.c_str());
  }
  if (ImGui::CollapsingHeader("Colour and light")) {
    ImGui::InputText("transfer", &transfer_text_);
    if (ImGui::IsItemDeactivatedAfterEdit()) set_transfer(transfer_text_);
    if (!transfer_error_.empty()) {
      ImGui::TextColored(ImVec4(1, 0.4f, 0.4f, 1), "%s", transfer_error_.c_str());
    }
    if (ImGui::BeginCombo("colormap", scene_.colormap.c_str())) {
      for (const shade::Colormap& cm : shade::colormaps()) {
        const std::string name(cm.name);
        if (ImGui::Selectable(name.c_str(), name == scene_.colormap)) scene_.colormap = name, settings = true;
      }
      ImGui::EndCombo();
    }
    bool fixed = scene_.range.has_value();
    if (ImGui::Checkbox("fixed range", &fixed)) {
      if (fixed) scene_.range = SceneRange{prepared_->auto_lo, prepared_->auto_hi};
      else scene_.range.reset();
      settings = true;
    }
    if (scene_.range) {
      float r[2] = {static_cast<float>((*scene_.range)[0]), static_cast<float>((*scene_.range)[1])};
      if (ImGui::InputFloat2("range", r) && r[0] < r[1]) scene_.range = SceneRange{r[0], r[1]}, settings = true;
    }
    auto slider = [&](const char* label, double& v, float lo, float hi) {
      float f = static_cast<float>(v);
      if (ImGui::SliderFloat(label, &f, lo, hi, "%.3f")) v = f, settings = true;
    };
    slider("Ia ambient", scene_.ambient, 0, 1);
    slider("ks specular", scene_.specular, 0, 32);
    slider("ki silhouette", scene_.silhouette, 0, 32);
    slider("kb boundary", scene_.boundary, 0, 20);
    int mode = static_cast<int>(scene_.boundary_distance);
    if (ImGui::Combo("D(p)", &mode, "embree\0box\0off\0")) {
      scene_.boundary_distance = static_cast<BoundaryMode>(mode);
      request_resample(false);
    }
  }
  if (ImGui::CollapsingHeader("Image")) {
    int splat = static_cast<int>(scene_.splat);
    if (ImGui::Combo("splat", &splat, "point\0surfel\0")) {
      scene_.splat = static_cast<SplatMode>(splat), settings = true;
      // Surfels draw only the sampled piece inside the domain (prepare_scene), point splats every
      // point: the points are prepared again for the other mode (the old ones stay on screen).
      if (scene_.splat != prepared_->from.splat) request_resample(false);
    }
    int composite = static_cast<int>(scene_.composite);
    if (ImGui::Combo("composite", &composite, "over\0add\0max\0mean\0"))
      scene_.composite = static_cast<Composite>(composite), settings = true;
    if (ImGui::SliderInt("point size", &scene_.point_size, 1, 16)) settings = true;
    float bg[4];
    for (int c = 0; c < 4; ++c) bg[c] = static_cast<float>(scene_.background[c]);
    if (ImGui::ColorEdit4("background", bg)) {
      for (int c = 0; c < 4; ++c) scene_.background[c] = bg[c];
      settings = true;
    }
    if (ImGui::Checkbox("colour bar", &scene_.colorbar)) settings = true;
    ImGui::SameLine();
    if (ImGui::Checkbox("4-D axes", &scene_.axes)) settings = true;
    ImGui::TextWrapped("%s", renderer_description_.c_str());
    if (ImGui::Button(cross_check_.running() ? "Cross-checking the GPU..." : "Cross-check the GPU") && !cross_check_.running())
      cross_check_.start(options_.gl_context, window_gl_ != nullptr);
    const std::string check = cross_check_.summary();
    if (!check.empty()) ImGui::TextWrapped("%s", check.c_str());
  }
  if (picked_ && ImGui::CollapsingHeader("Picked point", ImGuiTreeNodeFlags_DefaultOpen)) {
    const PickResult& r = *picked_;
    if (!r.found) {
      ImGui::Text("pixel %d,%d: background", r.px, r.py);
    } else {
      ImGui::Text("pixel %d,%d: point %zu", r.px, r.py, r.index);
      ImGui::Text("x %.6f  y %.6f", r.p[0], r.p[1]);
      ImGui::Text("z %.6f  w %.6f", r.p[2], r.p[3]);
      ImGui::Text("|F(p)| %.3g  t %.6g", r.f_norm, r.transfer);
      if (r.boundary >= 3e38) ImGui::Text("distance to boundary: none");
      else ImGui::Text("distance to boundary %.6g", r.boundary);
    }
  }
  if (ImGui::CollapsingHeader("Keyframes (K adds)")) {
    ImGui::Text("%zu keyframes", keyframes_.size());
    if (keyframes_.size() >= 2) {
      std::string cmd = "surf4 animate" + scene_arguments(scene_) + " --path \"";
      for (std::size_t k = 0; k < keyframes_.size(); ++k) cmd += (k ? "; " : "") + angles_text(keyframes_[k]);
      cmd += "\" -o keyframes.gif";
      ImGui::InputTextMultiline("##cmd", &cmd, ImVec2(-1, 80), ImGuiInputTextFlags_ReadOnly);
    }
    if (ImGui::SmallButton("clear")) keyframes_.clear();
  }
  ImGui::PopItemWidth();
  ImGui::End();
  if (settings) {
    sync_prepared();
    changed();
  }
}

void Viewer::run() {
  // Where the viewer cannot open, it says so before any sampling is done.
  open_window();
  render_thread_ = std::make_unique<RenderThread>(scene_.backend == Backend::Gl);
  if (scene_.backend == Backend::Gl) {
    // In the window's context: its frames are blitted from the renderer's framebuffer.
    std::unique_ptr<GlRenderer> gl = GlRenderer::on_current_context(
        [](const char* name) { return reinterpret_cast<void*>(glfwGetProcAddress(name)); }, options_.gl_context);
    window_gl_ = gl.get();
    renderer_ = std::move(gl);
  } else {
    renderer_ = make_renderer(scene_.backend, options_.gl_context, scene_.threads);
  }
  renderer_description_ = renderer_->description();
  if (scene_.backend == Backend::Raster) {
    // One core fewer than the moving frames (at least one): a motion that starts while a
    // full-quality frame is drawn finds a core free for its own frames (bench/RESULTS.md,
    // "surf4 view: interaction latency"; a lower priority for this thread instead starved it
    // on a loaded machine).
    const int cores = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
    const int threads = scene_.threads > 0 ? scene_.threads : cores;
    full_renderer_ = make_renderer(Backend::Raster, options_.gl_context, std::max(1, threads - 1));
  }
  load_points();
  rotation_ = view_rotation(scene_.angles);
  transfer_text_ = scene_.transfer;
  domain_text_ = scene_.domain;
  show_panel_ = !options_.hide_panel;
  if (!options_.script.empty()) script_ = read_script(options_.script);
  start_ = Clock::now();
  spin_clock_ = start_;
  spin_base_ = scene_.angles;
  frame_ = Image::make(scene_.width, scene_.height, Image::Format::RGBA8);
  int ui_frames = 3;  // ImGui settles within a few frames of an event
  while (!quit_ && !glfwWindowShouldClose(window_)) {
    // Frames only when something changed; otherwise the window sleeps until input (or, while
    // a full-quality frame or a re-sampling is on its way, looks again every 10 ms).
    const bool busy = dirty_ || options_.spin || ui_frames > 0 || script_next_ < script_.size() || !record_path_.empty();
    poll(busy ? 0.0 : need_full_ || full_.busy() || job_.running() ? 0.01 : 0.5);
    const auto t_frame = Clock::now();
    const double t = std::chrono::duration<double>(t_frame - start_).count();
    // "await" holds the script until the background job, a recording and (unless spinning) the
    // full-quality frame are done.
    while (script_next_ < script_.size() && script_[script_next_].seconds <= t) {
      if (script_[script_next_].action == "await") {
        const bool frame_pending = !options_.spin && (dirty_ || need_full_ || full_.busy());
        if (job_.running() || frame_pending || !record_path_.empty() || cross_check_.running()) break;
        ++script_next_;
        continue;
      }
      run_script_step(script_[script_next_++].action);
    }
    cross_check_.reap();
    if (std::unique_ptr<Prepared> p = job_.take()) {
      // Keep what the user changed meanwhile; take the sampling the job was made for.
      apply_prepared(std::move(p));
    }
    if (std::string e = job_.take_error(); !e.empty()) {
      // The request failed (a bad domain, say): the scene goes back to what the points on
      // screen were made with, so that a screenshot's scene still renders them.
      job_error_ = e;
      const Scene& from = prepared_->from;
      scene_.f = from.f, scene_.preset = from.preset, scene_.points = from.points;
      scene_.domain = from.domain, scene_.depth = from.depth, scene_.refine = from.refine;
      scene_.refine_keep = from.refine_keep, scene_.projector = from.projector, scene_.seed = from.seed;
      scene_.transfer = from.transfer, scene_.boundary_distance = from.boundary_distance;
      domain_text_ = scene_.domain;
    }
    if (options_.spin) {
      // The kaleidoscope path: from the start view to th2..th5 + 90 degrees and back.
      // While recording, one GIF frame (1/20 s) per window frame, whatever the frame rate.
      const double dt = record_path_.empty() ? std::chrono::duration<double>(t_frame - spin_clock_).count() : 0.05;
      spin_clock_ = t_frame;
      spin_phase_ += dt / options_.spin_seconds;
      const double s = 0.5 - 0.5 * std::cos(2 * std::numbers::pi * spin_phase_);
      Angles a = spin_base_;
      for (int k = 1; k <= 4; ++k) a[k] += 90.0 * s;
      scene_.angles = tidy_angles(a);
      rotation_ = view_rotation(scene_.angles);
      changed();
    }

    ImGui_ImplOpenGL3_NewFrame();
    ImGui_ImplGlfw_NewFrame();
    ImGui::NewFrame();
    build_panel();
    ImGui::Render();

    const bool moving = options_.spin || dragging_ >= 0 || ms_between(last_motion_, t_frame) < 150;
    bool drew = false;
    uint64_t drawn_version = 0;  // the version of the view that the drawn frame shows
    double ms_render = 0;
    if (full_.ready()) {
      uint64_t version = 0;
      const Image& image = full_.take(&version, &ms_render);
      full_ms_.push_back(ms_render);
      if (version == version_) {
        show(image);
        drew = true;
        drawn_version = version;
      } else {
        need_full_ = true;  // the view changed meanwhile
      }
    }
    if (moving && dirty_) {
      if (!render_frame(false, &ms_render)) {
        const auto t_upload = Clock::now();
        show(frame_);
        upload_ms_.push_back(ms_between(t_upload, Clock::now()));
      }
      need_full_ = true;
      dirty_ = false;
      drew = true;
      drawn_version = version_;
    } else if (!moving && (dirty_ || need_full_) && !full_.busy()) {
      if (full_renderer_) {
        const View view = scene_view(scene_, *prepared_->points);
        full_.start(*full_renderer_, prepared_->scene.uniforms(view), prepared_->scene.settings, version_);
      } else {
        if (!render_frame(true, &ms_render)) show(frame_);
        drew = true;
        drawn_version = version_;
      }
      need_full_ = false;
      dirty_ = false;
    }
    int fbw = 0, fbh = 0;
    glfwGetFramebufferSize(window_, &fbw, &fbh);
    gl_.BindFramebuffer(GL_FRAMEBUFFER, 0);  // the GL renderer leaves its own bound
    gl_.Viewport(0, 0, fbw, fbh);
    gl_.ClearColor(0, 0, 0, 1);
    gl_.Clear(GL_COLOR_BUFFER_BIT);
    if (direct_fbo_) {
      // Image row 0 is the bottom row, as in GL: the blit needs no flip.
      gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, direct_fbo_);
      gl_.BlitFramebuffer(0, 0, scene_.width, scene_.height, 0, 0, fbw, fbh, GL_COLOR_BUFFER_BIT, GL_NEAREST);
      gl_.BindFramebuffer(GL_READ_FRAMEBUFFER, 0);
    } else {
      texture_->draw(fbw, fbh);
    }
    ImGui_ImplOpenGL3_RenderDrawData(ImGui::GetDrawData());
    if (!capture_path_.empty()) {
      write_image(read_window(), capture_path_);
      capture_path_.clear();
    }
    if (!record_path_.empty() && dirty_ == false) {
      recorded_.push_back(read_window());
      if (static_cast<int>(recorded_.size()) >= record_frames_) finish_recording();
    }
    glfwSwapBuffers(window_);
    // On screen once GL has finished the swap: the time of presentation, and no frame queued
    // behind it in the driver (a queue would add its length to the latency).
    if (drew) gl_.Finish();
    const auto t_end = Clock::now();
    if (drew) {
      presented(drawn_version, t_end);
      ++frames_;
      frames_direct_ += direct_fbo_ != 0;
      frame_ms_.push_back(ms_between(t_frame, t_end));
      render_ms_.push_back(ms_render);
      if (have_last_frame_) max_gap_ms_ = std::max(max_gap_ms_, ms_between(last_frame_, t_end));
      last_frame_ = t_end;
      have_last_frame_ = true;
      if (frames_ == 1) std::fprintf(stderr, "surf4 view: ready\n");
      if (options_.quit_after_frames > 0 && static_cast<int>(frames_) >= options_.quit_after_frames) quit_ = true;
    }
    // A drag held still waits for its next motion (delivered at once) rather than redrawing.
    ui_frames = (drew || ImGui::GetIO().WantCaptureMouse) ? 3 : ui_frames - 1;
  }
  job_.cancel();
  if (options_.stats) {
    std::string saved;
    for (const std::string& s : saved_) saved += (saved.empty() ? "" : ", ") + json_string(s);
    std::printf(
        "{\"frames\": %zu, \"ms_frame_median\": %.3f, \"ms_render_median\": %.3f, \"ms_upload_median\": %.3f, \"ms_frame_gap_max\": %.3f, "
        "\"points\": %zu, \"depth\": %d, \"backend\": \"%s\", \"gl_renderer\": %s, \"saved\": [%s], \"angles\": [%s], "
        "\"transfer\": %s, \"transfer_error\": %s, \"sampling_error\": %s, \"ms_latency_median\": %.3f, \"ms_latency_max\": %.3f, "
        "\"ms_latency_bound_median\": %.3f, \"ms_latency_bound_max\": %.3f, \"latency_events\": %zu, \"upload\": \"%s\", "
        "\"window_gl\": \"%d.%d\", \"frames_direct\": %zu, \"ms_full_median\": %.3f, \"full_frames\": %zu}\n",
        frames_, median(frame_ms_), median(render_ms_), median(upload_ms_), max_gap_ms_, prepared_->points->size(), scene_.depth,
        std::string(renderer_->name()).c_str(), json_string(gl_renderer_name_).c_str(), saved.c_str(),
        angles_text(scene_.angles).c_str(), json_string(scene_.transfer).c_str(), json_string(transfer_error_).c_str(),
        json_string(job_error_).c_str(), median(latency_ms_), max_of(latency_ms_), median(latency_bound_ms_),
        max_of(latency_bound_ms_), latency_ms_.size(),
        texture_->upload_kind() == FrameUpload::Persistent ? "persistent" : "pbo", gl_.version / 10, gl_.version % 10, frames_direct_, median(full_ms_),
        full_ms_.size());
    std::fflush(stdout);
  }
}

void run_window(const Scene& scene, const ViewerOptions& options, const ViewerHooks& hooks) {
  Viewer viewer(scene, options, hooks);
  viewer.run();
}

}  // namespace
}  // namespace surf4::viewer

extern "C" __attribute__((visibility("default"))) const surf4::viewer::WindowModule* surf4_window_module() {
  using namespace surf4::viewer;
  static const WindowModule module{kWindowModuleAbi, sizeof(surf4::Scene), sizeof(ViewerOptions), sizeof(ViewerHooks),
                                   &run_window};
  return &module;
}
