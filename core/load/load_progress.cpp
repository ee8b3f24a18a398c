#include "load/load_progress.h"

namespace pv {

const char* describe(LoadProgress::Stage s) {
  switch (s) {
    case LoadProgress::Stage::reading: return "reading the file";
    case LoadProgress::Stage::parsing: return "parsing the OBJ";
    case LoadProgress::Stage::materials: return "reading materials and textures";
    case LoadProgress::Stage::building: return "building the scene";
    case LoadProgress::Stage::bvh: return "building the BVH";
    case LoadProgress::Stage::done: return "done";
  }
  return "loading";
}

}  // namespace pv
