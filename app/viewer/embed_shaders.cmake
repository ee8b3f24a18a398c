# Turns the GLSL files given in SHADERS into OUTPUT, a C++ source with one
# string constant per shader (display.vert -> pv::shaders::display_vert), so
# the executable carries its shaders and runs from any folder.
set(text "// Generated from shaders/ by embed_shaders.cmake; do not edit.\n#include \"embedded_shaders.h\"\n\nnamespace pv::shaders {\n")
foreach(shader IN LISTS SHADERS)
  file(READ "${shader}" source)
  get_filename_component(name "${shader}" NAME)
  string(REPLACE "." "_" name "${name}")
  string(APPEND text "const char* const ${name} = R\"glsl(${source})glsl\";\n")
endforeach()
string(APPEND text "}  // namespace pv::shaders\n")
file(WRITE "${OUTPUT}.tmp" "${text}")
file(COPY_FILE "${OUTPUT}.tmp" "${OUTPUT}" ONLY_IF_DIFFERENT)
file(REMOVE "${OUTPUT}.tmp")
