// The six FreeType functions the overlays' text uses, resolved from libfreetype.so.6 with dlopen
// the first time text is drawn: no surf4 program or library links FreeType (and the PNG, Brotli
// and zlib libraries it pulls in) at start-up. FreeType's own headers give the types.
#pragma once

#include <ft2build.h>
#include FT_FREETYPE_H

namespace surf4::detail {

// Each function once: its name, and its type taken from FreeType's declaration.
#define SURF4_FREETYPE_FUNCTIONS(X) \
  X(FT_Init_FreeType)               \
  X(FT_New_Face)                    \
  X(FT_Set_Pixel_Sizes)             \
  X(FT_Load_Char)                   \
  X(FT_Done_Face)                   \
  X(FT_Done_FreeType)

struct FreetypeApi {
#define SURF4_FREETYPE_MEMBER(name) decltype(&::name) name = nullptr;
  SURF4_FREETYPE_FUNCTIONS(SURF4_FREETYPE_MEMBER)
#undef SURF4_FREETYPE_MEMBER
};

// The library, loaded once (thread-safe) from $SURF4_FREETYPE when set, else libfreetype.so.6
// by the loader's search. Throws OverlayFontError (a usage error: exit status 2) naming the file
// and dlerror's text when it cannot be loaded or lacks one of the functions.
const FreetypeApi& freetype_api();

}  // namespace surf4::detail
