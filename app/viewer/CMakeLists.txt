# pathview_viewer: the interactive window (uses pathview_app's command-line
# and report code; pathview_app's `view` command calls it back). Data flow:
#   render_session (worker thread: Renderer passes -> SessionFrame snapshots)
#   -> display (float textures + shaders/) and view_image (the same on the CPU)
#   -> screenshot (PNG + EXR + JSON); ui_panel and orbit_camera edit the
#   ViewParams copy; key_actions names the shortcuts (keys and `key NAME`);
#   bundled_scenes finds assets/*/*.obj for the Scenes list; script drives it
#   all for tests and demos; viewer is the window and its loop (viewer_loading:
#   scenes opened in the background; viewer_screenshots: the screenshot queue;
#   viewer_script: a script run against the window).
find_package(OpenGL REQUIRED)
find_package(glfw3 REQUIRED)
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
pkg_check_modules(EPOXY REQUIRED IMPORTED_TARGET epoxy)

set(PATHVIEW_SHADERS ${PROJECT_SOURCE_DIR}/shaders/display.vert ${PROJECT_SOURCE_DIR}/shaders/display.frag)
set(PATHVIEW_SHADERS_CPP ${CMAKE_CURRENT_BINARY_DIR}/embedded_shaders.cpp)
add_custom_command(
  OUTPUT ${PATHVIEW_SHADERS_CPP}
  COMMAND ${CMAKE_COMMAND} "-DSHADERS=${PATHVIEW_SHADERS}" -DOUTPUT=${PATHVIEW_SHADERS_CPP}
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  DEPENDS ${PATHVIEW_SHADERS} ${CMAKE_CURRENT_SOURCE_DIR}/embed_shaders.cmake
  COMMENT "Embedding display shaders"
  VERBATIM)

add_library(pathview_viewer STATIC
  view_params.h
  render_session.cpp render_session.h
  orbit_camera.cpp orbit_camera.h
  view_image.cpp view_image.h
  display.cpp display.h
  embedded_shaders.h ${PATHVIEW_SHADERS_CPP}
  screenshot.cpp screenshot.h
  convergence_plot.cpp convergence_plot.h
  path_length_chart.cpp path_length_chart.h
  ui_panel.cpp ui_panel.h
  bundled_scenes.cpp bundled_scenes.h
  key_actions.cpp key_actions.h
  script.cpp script.h
  viewer.cpp viewer.h viewer_internal.h
  viewer_loading.cpp viewer_screenshots.cpp viewer_script.cpp
)
target_include_directories(pathview_viewer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
# The source tree's assets: the Scenes list looks there first (then ./assets
# and EXE/../share/pathview/assets), so scenes added to assets/ just appear.
target_compile_definitions(pathview_viewer PRIVATE GLFW_INCLUDE_NONE
  PATHVIEW_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
target_link_libraries(pathview_viewer
  PUBLIC pathview_app pathview_core CLI11::CLI11 nlohmann_json::nlohmann_json
  PRIVATE PkgConfig::IMGUI PkgConfig::EPOXY PkgConfig::STB glfw OpenGL::GL ${CMAKE_DL_LIBS})
