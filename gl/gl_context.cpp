// The two windowless contexts: OSMesa with OSMesaCreateContextAttribs (4.5 core), and EGL on a
// GPU device (EGL_EXT_device_enumeration, surfaceless), libEGL opened at run time.
#include "gl/gl_context.h"

#include <GL/osmesa.h>
#include <dlfcn.h>

#define EGL_NO_X11  // the EGL headers need no window-system types here
#include <EGL/egl.h>
#include <EGL/eglext.h>

#include <cstdio>
#include <cstring>
#include <string>
#include <type_traits>
#include <vector>

namespace surf4::gl {

std::string GlApi::load(GetProc get_proc) {
  std::string missing;
#define SURF4_GL_LOAD(type, name)                                         \
  name = reinterpret_cast<type>(get_proc("gl" #name));                    \
  if (!name) missing += (missing.empty() ? "gl" : ", gl") + std::string(#name);
  SURF4_GL_FUNCTIONS(SURF4_GL_LOAD)
#undef SURF4_GL_LOAD
  return missing;
}

namespace {

// ---- OSMesa, through dlopen as well: libOSMesa pulls in libLLVM, whose loading and relocation
// cost every process about 65 ms on the reference machine, so only a command that draws with GL
// opens it (bench/RESULTS.md, "Start-up").

struct OsmesaLibrary {
  void* handle = nullptr;
  decltype(&::OSMesaCreateContextAttribs) CreateContextAttribs = nullptr;
  decltype(&::OSMesaDestroyContext) DestroyContext = nullptr;
  decltype(&::OSMesaMakeCurrent) MakeCurrent = nullptr;
  decltype(&::OSMesaGetProcAddress) GetProcAddress = nullptr;

  OsmesaLibrary() {
    handle = dlopen("libOSMesa.so.8", RTLD_NOW | RTLD_LOCAL);
    if (!handle)
      throw GlUnavailable("OSMesa: libOSMesa.so.8 could not be opened (Debian package libosmesa6): " +
                          std::string(dlerror() ? dlerror() : "not found"));
    auto get = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(dlsym(handle, name));
      if (!fn) throw GlUnavailable(std::string("OSMesa: libOSMesa.so.8 has no ") + name);
    };
    get(CreateContextAttribs, "OSMesaCreateContextAttribs");
    get(DestroyContext, "OSMesaDestroyContext");
    get(MakeCurrent, "OSMesaMakeCurrent");
    get(GetProcAddress, "OSMesaGetProcAddress");
  }
  // Never dlclose (as for EGL below).
};

OsmesaLibrary& osmesa_library() {
  static OsmesaLibrary library;
  return library;
}

class OsmesaContext final : public GlContext {
 public:
  OsmesaContext() : lib_(osmesa_library()) {
    const int attribs[] = {OSMESA_FORMAT, OSMESA_RGBA, OSMESA_DEPTH_BITS, 0, OSMESA_STENCIL_BITS, 0,
                           OSMESA_ACCUM_BITS, 0, OSMESA_PROFILE, OSMESA_CORE_PROFILE,
                           OSMESA_CONTEXT_MAJOR_VERSION, 4, OSMESA_CONTEXT_MINOR_VERSION, 5, 0};
    context_ = lib_.CreateContextAttribs(attribs, nullptr);
    if (!context_)
      throw GlError("OSMesa: OSMesaCreateContextAttribs gave no OpenGL 4.5 core context (needs Mesa >= 20 with llvmpipe)");
    // The default framebuffer is never drawn to (the renderer draws into its own framebuffer
    // object), but OSMesa needs one to make the context current.
    make_current();
    const std::string missing =
        api_.load([](const char* name) { return reinterpret_cast<void*>(osmesa_library().GetProcAddress(name)); });
    release();
    if (!missing.empty()) {
      lib_.DestroyContext(context_);
      throw GlError("OSMesa: missing OpenGL entry points: " + missing);
    }
  }
  ~OsmesaContext() override { lib_.DestroyContext(context_); }

  void make_current() override {
    if (!lib_.MakeCurrent(context_, pixel_, GL_UNSIGNED_BYTE, 1, 1)) throw GlError("OSMesa: OSMesaMakeCurrent failed");
  }
  void release() override { lib_.MakeCurrent(nullptr, nullptr, GL_UNSIGNED_BYTE, 0, 0); }

 private:
  OsmesaLibrary& lib_;
  OSMesaContext context_ = nullptr;
  unsigned char pixel_[4] = {};
};

// ---- EGL, through dlopen: surf4 then starts where libEGL is not installed, and only
// `--gl-context egl` needs it.

struct EglLibrary {
  void* handle = nullptr;
  PFNEGLGETPROCADDRESSPROC GetProcAddress = nullptr;
  PFNEGLQUERYDEVICESEXTPROC QueryDevicesEXT = nullptr;
  PFNEGLQUERYDEVICESTRINGEXTPROC QueryDeviceStringEXT = nullptr;
  PFNEGLGETPLATFORMDISPLAYEXTPROC GetPlatformDisplayEXT = nullptr;
  PFNEGLINITIALIZEPROC Initialize = nullptr;
  PFNEGLTERMINATEPROC Terminate = nullptr;
  PFNEGLQUERYSTRINGPROC QueryString = nullptr;
  PFNEGLBINDAPIPROC BindAPI = nullptr;
  PFNEGLCHOOSECONFIGPROC ChooseConfig = nullptr;
  PFNEGLCREATECONTEXTPROC CreateContext = nullptr;
  PFNEGLDESTROYCONTEXTPROC DestroyContext = nullptr;
  PFNEGLMAKECURRENTPROC MakeCurrent = nullptr;
  PFNEGLGETERRORPROC GetError = nullptr;

  EglLibrary() {
    handle = dlopen("libEGL.so.1", RTLD_NOW | RTLD_LOCAL);
    if (!handle) throw GlUnavailable("EGL: libEGL.so.1 is not installed (a GPU driver provides it); use --gl-context osmesa");
    GetProcAddress = reinterpret_cast<PFNEGLGETPROCADDRESSPROC>(dlsym(handle, "eglGetProcAddress"));
    if (!GetProcAddress) throw GlUnavailable("EGL: libEGL.so.1 has no eglGetProcAddress");
    auto get = [&](auto& fn, const char* name) {
      fn = reinterpret_cast<std::remove_reference_t<decltype(fn)>>(GetProcAddress(name));
      if (!fn) throw GlUnavailable(std::string("EGL: ") + name + " is missing (needs EGL 1.5 with EGL_EXT_device_enumeration)");
    };
    get(QueryDevicesEXT, "eglQueryDevicesEXT");
    get(QueryDeviceStringEXT, "eglQueryDeviceStringEXT");
    get(GetPlatformDisplayEXT, "eglGetPlatformDisplayEXT");
    get(Initialize, "eglInitialize");
    get(Terminate, "eglTerminate");
    get(QueryString, "eglQueryString");
    get(BindAPI, "eglBindAPI");
    get(ChooseConfig, "eglChooseConfig");
    get(CreateContext, "eglCreateContext");
    get(DestroyContext, "eglDestroyContext");
    get(MakeCurrent, "eglMakeCurrent");
    get(GetError, "eglGetError");
  }
  // Never dlclose: drivers register atexit handlers and thread-local state inside the library.
};

EglLibrary& egl_library() {
  static EglLibrary library;  // a throw here is retried on the next call (static init rule)
  return library;
}

bool has_extension(const char* list, const char* name) {
  if (!list) return false;
  const std::size_t n = std::strlen(name);
  for (const char* p = list; (p = std::strstr(p, name)); p += n)
    if ((p == list || p[-1] == ' ') && (p[n] == ' ' || p[n] == '\0')) return true;
  return false;
}

class EglContext final : public GlContext {
 public:
  explicit EglContext(bool allow_software) : egl_(egl_library()) {
    EGLint count = 0;
    if (!egl_.QueryDevicesEXT(0, nullptr, &count) || count <= 0)
      throw GlUnavailable("EGL: no devices found (no GPU driver); use --gl-context osmesa");
    std::vector<EGLDeviceEXT> devices(count);
    egl_.QueryDevicesEXT(count, devices.data(), &count);
    EGLDeviceEXT chosen = EGL_NO_DEVICE_EXT, software = EGL_NO_DEVICE_EXT;
    for (EGLDeviceEXT d : devices) {
      // Mesa's software device (llvmpipe) marks itself with EGL_MESA_device_software.
      if (has_extension(egl_.QueryDeviceStringEXT(d, EGL_EXTENSIONS), "EGL_MESA_device_software")) {
        if (software == EGL_NO_DEVICE_EXT) software = d;
      } else if (chosen == EGL_NO_DEVICE_EXT) {
        chosen = d;
      }
    }
    if (chosen == EGL_NO_DEVICE_EXT && allow_software) chosen = software;
    if (chosen == EGL_NO_DEVICE_EXT)
      throw GlUnavailable("EGL: no GPU device (only Mesa's software renderer is listed); use --gl-context osmesa");

    display_ = egl_.GetPlatformDisplayEXT(EGL_PLATFORM_DEVICE_EXT, chosen, nullptr);
    EGLint major = 0, minor = 0;
    if (display_ == EGL_NO_DISPLAY || !egl_.Initialize(display_, &major, &minor))
      throw GlUnavailable("EGL: the GPU device's display does not initialise (error " + hex(egl_.GetError()) + ")");
    const char* extensions = egl_.QueryString(display_, EGL_EXTENSIONS);
    if (!has_extension(extensions, "EGL_KHR_surfaceless_context"))
      fail("EGL: the device lacks EGL_KHR_surfaceless_context");
    if (!egl_.BindAPI(EGL_OPENGL_API)) fail("EGL: eglBindAPI(EGL_OPENGL_API) failed: no desktop OpenGL on this device");
    const EGLint config_attribs[] = {EGL_RENDERABLE_TYPE, EGL_OPENGL_BIT, EGL_NONE};
    EGLConfig config = nullptr;
    EGLint configs = 0;
    const bool no_config = has_extension(extensions, "EGL_KHR_no_config_context");
    if (!no_config && (!egl_.ChooseConfig(display_, config_attribs, &config, 1, &configs) || configs < 1))
      fail("EGL: no OpenGL-renderable config");
    const EGLint context_attribs[] = {EGL_CONTEXT_MAJOR_VERSION, 4, EGL_CONTEXT_MINOR_VERSION, 5,
                                      EGL_CONTEXT_OPENGL_PROFILE_MASK, EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT, EGL_NONE};
    context_ = egl_.CreateContext(display_, no_config ? EGL_NO_CONFIG_KHR : config, EGL_NO_CONTEXT, context_attribs);
    if (context_ == EGL_NO_CONTEXT) fail("EGL: no OpenGL 4.5 core context (error " + hex(egl_.GetError()) + ")");
    make_current();
    // eglGetProcAddress returns core entry points too (EGL 1.5, EGL_KHR_get_all_proc_addresses).
    static EglLibrary* lib = &egl_;
    const std::string missing = api_.load([](const char* name) { return reinterpret_cast<void*>(lib->GetProcAddress(name)); });
    release();
    if (!missing.empty()) fail("EGL: missing OpenGL entry points: " + missing);
  }
  ~EglContext() override { destroy(); }

  void make_current() override {
    if (!egl_.MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, context_))
      throw GlError("EGL: eglMakeCurrent failed (error " + hex(egl_.GetError()) + ")");
  }
  void release() override { egl_.MakeCurrent(display_, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT); }

 private:
  static std::string hex(EGLint e) {
    char b[16];
    std::snprintf(b, sizeof b, "0x%04x", static_cast<unsigned>(e));
    return b;
  }
  void destroy() {
    if (context_ != EGL_NO_CONTEXT) egl_.DestroyContext(display_, context_);
    context_ = EGL_NO_CONTEXT;
    // The display is shared by every context on the device (EGL returns the same handle), so
    // it is not terminated here.
  }
  [[noreturn]] void fail(const std::string& message) {
    destroy();
    throw GlUnavailable(message);
  }

  EglLibrary& egl_;
  EGLDisplay display_ = EGL_NO_DISPLAY;
  EGLContext context_ = EGL_NO_CONTEXT;
};

// ---- The caller's context: nothing to create, bind or destroy.

class CurrentContext final : public GlContext {
 public:
  explicit CurrentContext(GlApi::GetProc get_proc) {
    const std::string missing = api_.load(get_proc);
    if (!missing.empty()) throw GlError("GL: the current context lacks OpenGL entry points: " + missing);
    if (!api_.GetString(GL_VERSION)) throw GlError("GL: no OpenGL context is current on this thread");
  }
  // The window's own drawing may leave an error flag set; it is not the renderer's, so it is
  // cleared before the renderer's checks (a bounded loop: a lost context repeats its error).
  void make_current() override {
    for (int k = 0; k < 16 && api_.GetError() != GL_NO_ERROR; ++k) {
    }
  }
  void release() override {}
};

}  // namespace

std::unique_ptr<GlContext> wrap_current_context(GlApi::GetProc get_proc) { return std::make_unique<CurrentContext>(get_proc); }

std::unique_ptr<GlContext> make_osmesa_context() { return std::make_unique<OsmesaContext>(); }

std::unique_ptr<GlContext> make_egl_context(bool allow_software) { return std::make_unique<EglContext>(allow_software); }

std::unique_ptr<GlContext> make_context(GlContextKind kind) {
  return kind == GlContextKind::Egl ? make_egl_context(false) : make_osmesa_context();
}

}  // namespace surf4::gl
