// tinygltf's implementation, compiled once here. Images are not decoded by
// tinygltf (core/CMakeLists.txt builds it without stb_image): load_gltf
// hands their bytes to the project's one decoder (decode_texture), with
// its size checks.
#define TINYGLTF_IMPLEMENTATION
#include <tiny_gltf.h>
