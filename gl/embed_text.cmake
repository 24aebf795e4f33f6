# Turns a text file into a C++ header holding it as one raw string literal, at build time:
# cmake -DINPUT=in.glsl -DOUTPUT=out.h -DNAME=kIdentifier -P embed_text.cmake
# The GL shaders paste core/shade/shading.glsl through this, never through a hand copy.
file(READ "${INPUT}" text)
set(delimiter "surf4_embed")
string(FIND "${text}" ")${delimiter}\"" clash)
if(NOT clash EQUAL -1)
  message(FATAL_ERROR "${INPUT} contains the raw-string delimiter )${delimiter}\"")
endif()
file(WRITE "${OUTPUT}"
  "// Generated from ${INPUT} by gl/embed_text.cmake; edit the source, not this file.\n"
  "#pragma once\n"
  "inline constexpr const char ${NAME}[] = R\"${delimiter}(${text})${delimiter}\";\n")
