# pathview_core: everything from scene file to image file, one folder a stage
# (docs/architecture.md). No window code. Includes name the folder:
# #include "materials/bsdf.h".
add_library(pathview_core STATIC
  # base: vectors, rays and the one place that offsets them, CPU dispatch
  base/enum_names.h base/lane_isa.h base/math.h base/ray.h base/parallel.h
  # load: scene files to a Scene (OBJ text, MTL, textures, the camera file),
  # and a scene opened as the commands open it
  load/camera_json.cpp load/camera_json.h
  load/load_gltf.cpp load/load_gltf.h load/tiny_gltf.cpp
  load/load_obj.cpp load/load_obj.h
  load/load_progress.cpp load/load_progress.h
  load/mtl.cpp load/mtl.h
  load/obj_text.cpp load/obj_text.h
  load/open_scene.cpp load/open_scene.h
  load/texture_library.cpp load/texture_library.h
  # scene: triangles, materials by index, textures, the camera, Embree's BVH
  scene/bump.cpp scene/bump.h
  scene/camera.cpp scene/camera.h
  scene/embree_scene.cpp scene/embree_scene.h
  scene/scene.cpp scene/scene.h
  scene/texture.cpp scene/texture.h
  # materials: BSDF parameters and their eval / sample / pdf
  materials/bsdf.h
  materials/material.cpp materials/material.h
  materials/microfacet.h
  # lights: emissive triangles, the environment map and the sky
  lights/environment.cpp lights/environment.h
  lights/lights.cpp lights/lights.h
  # sampling: warps with their pdfs, random and Sobol numbers
  sampling/rng.h
  sampling/sampler.h
  sampling/sampling.cpp sampling/sampling.h
  sampling/sobol_lanes.cpp sampling/sobol_lanes.h
  # integrator: the path loops (scalar, batch, lanes)
  integrator/integrator.cpp integrator/integrator.h
  integrator/path_instruments.h integrator/path_rules.h integrator/path_vertex.h
  integrator/batch_loop.cpp integrator/batch_step.h
  integrator/batch_loop_general.cpp integrator/batch_loop_lambert.cpp
  integrator/lambert_lanes.cpp integrator/lambert_lanes.h
  integrator/path_lanes.cpp integrator/path_lanes.h integrator/path_lanes_body.inc
  integrator/bdpt.cpp integrator/bdpt.h
  # film: the accumulation buffer, pixel filters, error estimate, tonemap, image files
  film/error_estimate.cpp film/error_estimate.h
  film/film.cpp film/film.h
  film/film_io.cpp film/film_io.h
  film/filter.cpp film/filter.h
  film/image_io.cpp film/image_io.h
  film/tonemap.cpp film/tonemap.h
  # render: settings and their table, the progressive renderer over tiles, shards, stop rules
  render/renderer.cpp render/renderer.h
  render/setting_table.cpp render/setting_table.h
  render/settings.cpp render/settings.h
  render/shard.cpp render/shard.h
  render/stop_rule.cpp render/stop_rule.h
)
target_include_directories(pathview_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathview_core
  PUBLIC glm::glm TBB::tbb embree
  PRIVATE tinyobjloader::tinyobjloader tinyexr::tinyexr PkgConfig::STB nlohmann_json::nlohmann_json)
# tinygltf: Debian's header, its implementation compiled here (load/tiny_gltf.cpp,
# without stb_image), not Debian's shared library, so the sanitizers and the
# fuzzer see its parser and images have one decoder (scene/texture.cpp).
target_include_directories(pathview_core SYSTEM PRIVATE ${TINYGLTF_INCLUDE_DIR})
# The same in every file that includes tiny_gltf.h: they change its classes.
target_compile_definitions(pathview_core PRIVATE TINYGLTF_NO_STB_IMAGE TINYGLTF_NO_STB_IMAGE_WRITE)
# The path loop never reads errno: let sqrt be one instruction, not a call guard.
target_compile_options(pathview_core PRIVATE -fno-math-errno)
# The lane kernel's AVX clones compute what the scalar loop computes, bit for
# bit: no fused multiply-adds, and both sides of a branch may be computed.
set_source_files_properties(integrator/lambert_lanes.cpp scene/camera.cpp
  PROPERTIES COMPILE_OPTIONS "-ffp-contract=off;-fno-trapping-math")
# path_lanes: intrinsics are vector expressions GCC would fuse the same way.
set_source_files_properties(integrator/path_lanes.cpp PROPERTIES COMPILE_OPTIONS "-ffp-contract=off")
# quad_hits' lanes compute both sides of its selects (additions only: no
# contraction to forbid).
set_source_files_properties(scene/embree_scene.cpp PROPERTIES COMPILE_OPTIONS "-fno-trapping-math")
