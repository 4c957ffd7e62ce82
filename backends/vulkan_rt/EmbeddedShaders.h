/* SPDX-License-Identifier: MIT */
#pragma once
// The SPIR-V of every shader under shaders/, compiled by glslc at build time and linked
// into the library (EmbedShaders.cmake generates the table).

#include <cstddef>
#include <cstdint>
#include <string_view>

namespace cinetrack {

struct EmbeddedShader {
  const char* name;  // the source's file name under shaders/, e.g. "classify.rgen"
  const uint32_t* words;
  size_t wordCount;
};

// Null when no shader of that name was built in.
const EmbeddedShader* findEmbeddedShader(std::string_view name);

size_t embeddedShaderCount();
const EmbeddedShader& embeddedShader(size_t index);

}  // namespace cinetrack
