// Memory before allocating: how much a render will need, how much the machine
// (or its cgroup) has, and the words to say both, so that a too-large image is
// refused with a message instead of ending in std::bad_alloc.
#pragma once

#include <cstdint>
#include <optional>
#include <string>

namespace pv {

// Bytes available to this process: PATHVIEW_MEMORY_LIMIT_BYTES when set (for
// tests and for users who want a lower ceiling), else the smaller of
// /proc/meminfo's MemAvailable and the cgroup v2 limit left
// (memory.max - memory.current). Nothing when none of these can be read.
std::optional<uint64_t> available_memory_bytes();

// What rendering a width x height image with `sides` renderers keeps at its
// peak: the films, plus (for the command line) the output image and an
// encoder's copy of it.
struct RenderMemory {
  uint64_t film = 0;
  uint64_t outputs = 0;
  uint64_t scene = 0;  // estimate from the scene file's size
  uint64_t total() const { return film + outputs + scene; }
};
RenderMemory estimate_render_memory(int width, int height, int sides, bool with_outputs, uint64_t scene_file_bytes);

// The refusal, or nothing when `need` fits: "a 16384 x 16384 image needs
// 37.5 GiB (film 25.0 GiB, ...) but 21.9 GiB is available".
std::optional<std::string> check_render_memory(int width, int height, const RenderMemory& need);

// 1536 -> "1.5 KiB"; binary units, one decimal.
std::string format_bytes(uint64_t bytes);

}  // namespace pv
