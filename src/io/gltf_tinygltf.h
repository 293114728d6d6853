// Internal to src/io: tinygltf as every file here includes it. The options must agree in all
// of them (they change the TinyGLTF class): no stb image decoding or writing, no external
// images (see gltf_tinygltf.cpp).
#pragma once
#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE
#define TINYGLTF_NO_INCLUDE_STB_IMAGE_WRITE
#include <tiny_gltf.h>
