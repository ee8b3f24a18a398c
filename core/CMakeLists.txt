# pathview_core: everything from scene file to image file. No window code.
add_library(pathview_core STATIC
  bsdf.h
  bump.cpp bump.h
  camera.cpp camera.h
  error_estimate.cpp error_estimate.h
  embree_scene.cpp embree_scene.h
  enum_names.h
  film.cpp film.h
  film_io.cpp film_io.h
  filter.cpp filter.h
  image_io.cpp image_io.h
  integrator.cpp integrator.h
  lambert_lanes.cpp lambert_lanes.h
  lane_isa.h
  path_batch.cpp path_vertex.h
  path_lanes.cpp path_lanes.h
  environment.cpp environment.h
  lights.cpp lights.h
  material.cpp material.h
  microfacet.h
  load_obj.cpp load_obj.h
  load_progress.cpp load_progress.h
  math.h
  ray.h
  renderer.cpp renderer.h
  rng.h
  sampler.h
  sampling.cpp sampling.h
  sobol_lanes.cpp sobol_lanes.h
  scene.cpp scene.h
  settings.cpp settings.h
  shard.cpp shard.h
  texture.cpp texture.h
  tonemap.cpp tonemap.h
)
target_include_directories(pathview_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathview_core
  PUBLIC glm::glm TBB::tbb embree
  PRIVATE tinyobjloader::tinyobjloader tinyexr::tinyexr PkgConfig::STB nlohmann_json::nlohmann_json)
# The path loop never reads errno: let sqrt be one instruction, not a call guard.
target_compile_options(pathview_core PRIVATE -fno-math-errno)
# The lane kernel's AVX clones compute what the scalar loop computes, bit for
# bit: no fused multiply-adds, and both sides of a branch may be computed.
set_source_files_properties(lambert_lanes.cpp camera.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math")
# path_lanes: intrinsics are vector expressions GCC would fuse the same way.
set_source_files_properties(path_lanes.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# quad_hits' lanes compute both sides of its selects (additions only: no
# contraction to forbid).
set_source_files_properties(embree_scene.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
