// The six FreeType functions the overlays' text uses, resolved from libfreetype.so.6 with dlopen
// the first time text is drawn: no surf4 program or library links FreeType (and the PNG, Brotli
// and zlib libraries it pulls in) at start-up. FreeType's own headers give the types.
#pragma once

#include <ft2build.h>
#include FT_FREETYPE_H

namespace surf4::detail {

struct FreetypeApi {
  FT_Error (*Init_FreeType)(FT_Library*);
  FT_Error (*New_Face)(FT_Library, const char*, FT_Long, FT_Face*);
  FT_Error (*Set_Pixel_Sizes)(FT_Face, FT_UInt, FT_UInt);
  FT_Error (*Load_Char)(FT_Face, FT_ULong, FT_Int32);
  FT_Error (*Done_Face)(FT_Face);
  FT_Error (*Done_FreeType)(FT_Library);
};

// The library, loaded once (thread-safe) from $SURF4_FREETYPE when set, else libfreetype.so.6
// by the loader's search. Throws OverlayFontError (a usage error: exit status 2) naming the file
// and dlerror's text when it cannot be loaded or lacks one of the functions.
const FreetypeApi& freetype_api();

}  // namespace surf4::detail
