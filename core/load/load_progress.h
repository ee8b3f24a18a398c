// How far a scene load has got, written by the loading thread and read by
// another (the viewer's window draws it while the scene loads).
#pragma once

#include <atomic>

namespace pv {

struct LoadProgress {
  enum class Stage : int { reading, parsing, materials, building, bvh, done };
  std::atomic<Stage> stage{Stage::reading};
  std::atomic<float> fraction{0.0f};  // of the current stage, 0..1 (where it is known)

  void begin(Stage s) {
    fraction.store(0.0f, std::memory_order_relaxed);
    stage.store(s, std::memory_order_relaxed);
  }
};

// Words for a stage, as the window shows them: "parsing the OBJ".
const char* describe(LoadProgress::Stage s);

}  // namespace pv
