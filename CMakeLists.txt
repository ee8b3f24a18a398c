cmake_minimum_required(VERSION 3.22)
project(pathview VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(PATHVIEW_BUILD_VIEWER "Build the interactive viewer (needs GLFW, ImGui, OpenGL)" ON)
option(PATHVIEW_BUILD_TESTS "Build the GoogleTest suite" ON)

find_package(embree 3 REQUIRED)
find_package(TBB REQUIRED)
find_package(glm REQUIRED)
find_package(tinyobjloader REQUIRED)
find_package(tinyexr REQUIRED)
find_package(CLI11 REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(TinyGLTF REQUIRED)
get_target_property(TINYGLTF_INCLUDE_DIR TinyGLTF::TinyGLTF INTERFACE_INCLUDE_DIRECTORIES)
find_package(PkgConfig REQUIRED)
pkg_check_modules(STB REQUIRED IMPORTED_TARGET stb)

add_compile_options(-Wall -Wextra -Wno-unused-parameter)

# Sanitizer builds: PATHVIEW_SANITIZE=address (AddressSanitizer + UBSan) or thread.
set(PATHVIEW_SANITIZE "" CACHE STRING "Sanitizer build: address (ASan+UBSan) or thread (TSan)")
if(PATHVIEW_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
elseif(PATHVIEW_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
elseif(NOT PATHVIEW_SANITIZE STREQUAL "")
  message(FATAL_ERROR "PATHVIEW_SANITIZE must be address, thread or empty")
endif()

# libFuzzer over the scene loader (clang only): builds just the core and the fuzzer.
option(PATHVIEW_FUZZ "Build the libFuzzer target fuzz_load_obj (needs clang)" OFF)
if(PATHVIEW_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
    message(FATAL_ERROR "PATHVIEW_FUZZ needs clang: configure with -DCMAKE_CXX_COMPILER=clang++")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
  set(PATHVIEW_BUILD_VIEWER OFF CACHE BOOL "" FORCE)
  set(PATHVIEW_BUILD_TESTS OFF CACHE BOOL "" FORCE)
endif()

add_subdirectory(core)
add_subdirectory(app)

if(PATHVIEW_FUZZ)
  add_subdirectory(tests/fuzz)
endif()

# `cmake --install build/release --prefix /usr/local`: the executable (its
# shaders are compiled in) and the bundled scenes, which the viewer finds at
# EXE/../share/pathview/assets. The libraries come from Debian's packages.
include(GNUInstallDirs)
install(TARGETS pathview RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY assets/ DESTINATION ${CMAKE_INSTALL_DATADIR}/pathview/assets
  PATTERN "*.py" EXCLUDE
  PATTERN "__pycache__" EXCLUDE)

if(PATHVIEW_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
