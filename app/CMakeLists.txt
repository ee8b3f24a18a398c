# pathview: the one executable. Command line, headless render, benchmark and
# the interactive viewer, all over pathview_core.
add_library(pathview_app STATIC
  bench_command.cpp bench_command.h
  bench/baseline.cpp bench/baseline.h
  bench/bench_report.cpp bench/bench_report.h
  bench/configs.cpp bench/configs.h
  bench/convergence.cpp bench/convergence.h
  bench/measure.cpp bench/measure.h
  bench/reference.cpp bench/reference.h
  bench/scene_sizes.cpp bench/scene_sizes.h
  bench/throughput.cpp bench/throughput.h
  cli_options.cpp cli_options.h
  file_util.cpp file_util.h
  memory_check.cpp memory_check.h
  merge_command.cpp merge_command.h
  partial_film.cpp partial_film.h
  progress.cpp progress.h
  render_command.cpp render_command.h
  report.cpp report.h
  view_command.cpp view_command.h
)
target_include_directories(pathview_app PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pathview_app PUBLIC pathview_core CLI11::CLI11 nlohmann_json::nlohmann_json)
target_compile_definitions(pathview_app PRIVATE PATHVIEW_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets"
  PATHVIEW_BENCH_DIR="${CMAKE_CURRENT_SOURCE_DIR}/bench")

add_executable(pathview main.cpp)
target_link_libraries(pathview PRIVATE pathview_app)

# The interactive viewer (app/viewer/): linked into pathview_app, which
# dispatches `pathview view` to it.
if(PATHVIEW_BUILD_VIEWER)
  add_subdirectory(viewer)
  target_link_libraries(pathview_app PUBLIC pathview_viewer)
  target_compile_definitions(pathview_app PRIVATE PATHVIEW_HAS_VIEWER)
endif()
