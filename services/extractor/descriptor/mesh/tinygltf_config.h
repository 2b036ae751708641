// tiny_gltf.h with radish's configuration, for every file that includes it
// (the macros change its declarations, so all must agree): no image
// decoding or writing (radish reads geometry only) and no file access of its
// own (gltf_reader.cc gives it the resolver's callbacks). gltf_reader.cc
// defines TINYGLTF_IMPLEMENTATION before including this.
#ifndef RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_TINYGLTF_CONFIG_H_
#define RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_TINYGLTF_CONFIG_H_

#include <fstream>  // tiny_gltf.h writes files even with TINYGLTF_NO_FS

#define TINYGLTF_NO_STB_IMAGE
#define TINYGLTF_NO_STB_IMAGE_WRITE
#define TINYGLTF_NO_EXTERNAL_IMAGE
#define TINYGLTF_NO_FS
#include "tiny_gltf.h"

#endif  // RADISH_SERVICES_EXTRACTOR_DESCRIPTOR_MESH_TINYGLTF_CONFIG_H_
