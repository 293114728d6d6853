// Debian's tinygltf (libtinygltf-dev) compiled here, so that the sanitizer and fuzzing builds
// instrument it too. Images are not decoded by it (no stb): gltf_scene.cpp reads the external
// ones with our image reader and warns about embedded ones; files are read through the
// callbacks of gltf_scene.cpp (regular files only).
#define TINYGLTF_IMPLEMENTATION
#include "io/gltf_tinygltf.h"
