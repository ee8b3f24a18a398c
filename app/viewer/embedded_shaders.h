// The display shaders of shaders/, compiled into the executable at build time
// (see embed_shaders.cmake).
#pragma once

namespace pv::shaders {
extern const char* const display_vert;
extern const char* const display_frag;
}  // namespace pv::shaders
