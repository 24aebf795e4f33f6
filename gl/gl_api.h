// The OpenGL 4.5 entry points the GL backend calls, as one table of function pointers loaded
// from the context's own GetProcAddress (OSMesa or EGL). Private to gl/.
#pragma once

#include <GL/glcorearb.h>

#include <string>

namespace surf4::gl {

// Every function the backend uses, once (an X-macro, as libfive lists its opcodes): the table,
// its loader and its check for missing entries all iterate this list. Calls go through the
// table rather than link-time symbols so that a call always reaches the context that was made
// current: an EGL context's driver is not libOSMesa, and a libGL linked in by accident would
// otherwise shadow libOSMesa's symbols with a dispatch that has no context (silent no-ops).
#define SURF4_GL_FUNCTIONS(X)                                               \
  X(PFNGLGETSTRINGPROC, GetString)                                          \
  X(PFNGLGETERRORPROC, GetError)                                            \
  X(PFNGLGETINTEGERVPROC, GetIntegerv)                                      \
  X(PFNGLGETFLOATVPROC, GetFloatv)                                          \
  X(PFNGLVIEWPORTPROC, Viewport)                                            \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                        \
  X(PFNGLCLEARPROC, Clear)                                                  \
  X(PFNGLENABLEPROC, Enable)                                                \
  X(PFNGLDISABLEPROC, Disable)                                              \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                          \
  X(PFNGLBLENDEQUATIONPROC, BlendEquation)                                  \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                      \
  X(PFNGLREADBUFFERPROC, ReadBuffer)                                        \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                        \
  X(PFNGLFINISHPROC, Finish)                                                \
  X(PFNGLCREATESHADERPROC, CreateShader)                                    \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                    \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                                  \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                      \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                            \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                    \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                                  \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                    \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                      \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                    \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                          \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                                  \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                        \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                        \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                          \
  X(PFNGLUNIFORM2FPROC, Uniform2f)                                          \
  X(PFNGLUNIFORM4FPROC, Uniform4f)                                          \
  X(PFNGLUNIFORM1IPROC, Uniform1i)                                          \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                              \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                              \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                        \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                        \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                        \
  X(PFNGLBUFFERDATAPROC, BufferData)                                        \
  X(PFNGLMAPBUFFERRANGEPROC, MapBufferRange)                                \
  X(PFNGLUNMAPBUFFERPROC, UnmapBuffer)                                      \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                                  \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                      \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)              \
  X(PFNGLDISABLEVERTEXATTRIBARRAYPROC, DisableVertexAttribArray)            \
  X(PFNGLGENTEXTURESPROC, GenTextures)                                      \
  X(PFNGLBINDTEXTUREPROC, BindTexture)                                      \
  X(PFNGLACTIVETEXTUREPROC, ActiveTexture)                                  \
  X(PFNGLTEXIMAGE1DPROC, TexImage1D)                                        \
  X(PFNGLTEXSUBIMAGE1DPROC, TexSubImage1D)                                  \
  X(PFNGLTEXPARAMETERIPROC, TexParameteri)                                  \
  X(PFNGLDELETETEXTURESPROC, DeleteTextures)                                \
  X(PFNGLGENFRAMEBUFFERSPROC, GenFramebuffers)                              \
  X(PFNGLBINDFRAMEBUFFERPROC, BindFramebuffer)                              \
  X(PFNGLFRAMEBUFFERRENDERBUFFERPROC, FramebufferRenderbuffer)              \
  X(PFNGLCHECKFRAMEBUFFERSTATUSPROC, CheckFramebufferStatus)                \
  X(PFNGLDELETEFRAMEBUFFERSPROC, DeleteFramebuffers)                        \
  X(PFNGLGENRENDERBUFFERSPROC, GenRenderbuffers)                            \
  X(PFNGLBINDRENDERBUFFERPROC, BindRenderbuffer)                            \
  X(PFNGLRENDERBUFFERSTORAGEPROC, RenderbufferStorage)                      \
  X(PFNGLDELETERENDERBUFFERSPROC, DeleteRenderbuffers)                      \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)

struct GlApi {
#define SURF4_GL_MEMBER(type, name) type name = nullptr;
  SURF4_GL_FUNCTIONS(SURF4_GL_MEMBER)
#undef SURF4_GL_MEMBER

  // Fills every entry with get_proc("gl" + name). Returns the names that came back null
  // (empty when all were found).
  using GetProc = void* (*)(const char* name);
  std::string load(GetProc get_proc);
};

}  // namespace surf4::gl
