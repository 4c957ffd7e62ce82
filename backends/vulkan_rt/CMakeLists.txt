# SPDX-License-Identifier: MIT
# The Vulkan ray-tracing backend: every .cpp here, plus every shader under shaders/
# compiled with glslc (warnings are errors) and embedded as SPIR-V. New sources and
# shaders join without editing this file (re-run CMake's configure step, which the
# CONFIGURE_DEPENDS globs do by themselves).
file(GLOB cinetrack_vulkan_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cpp)
file(GLOB cinetrack_shader_sources CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/shaders/*.rgen ${PROJECT_SOURCE_DIR}/shaders/*.rmiss
     ${PROJECT_SOURCE_DIR}/shaders/*.rchit ${PROJECT_SOURCE_DIR}/shaders/*.comp)
file(GLOB cinetrack_shader_headers CONFIGURE_DEPENDS
     ${PROJECT_SOURCE_DIR}/shaders/*.h ${PROJECT_SOURCE_DIR}/shaders/*.glsl)

set(spirv_dir ${CMAKE_CURRENT_BINARY_DIR}/spirv)
file(MAKE_DIRECTORY ${spirv_dir})
set(spirv_files "")
foreach(shader ${cinetrack_shader_sources})
  get_filename_component(name ${shader} NAME)
  set(spirv ${spirv_dir}/${name}.spv)
  add_custom_command(
    OUTPUT ${spirv}
    COMMAND ${Vulkan_GLSLC_EXECUTABLE} --target-env=vulkan1.2 -Werror -O
            -I ${PROJECT_SOURCE_DIR}/shaders -o ${spirv} ${shader}
    # Any shared header may be included by any shader; a rebuild of all is cheap.
    DEPENDS ${shader} ${cinetrack_shader_headers}
    COMMENT "glslc ${name}"
    VERBATIM)
  list(APPEND spirv_files ${spirv})
endforeach()

set(embedded_source ${CMAKE_CURRENT_BINARY_DIR}/EmbeddedShaders.cpp)
add_custom_command(
  OUTPUT ${embedded_source}
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${embedded_source} "-DSPIRV_FILES=${spirv_files}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake
  DEPENDS ${spirv_files} ${CMAKE_CURRENT_SOURCE_DIR}/EmbedShaders.cmake
  COMMENT "embedding SPIR-V"
  VERBATIM)

add_library(cinetrack_vulkan STATIC ${cinetrack_vulkan_sources} ${embedded_source})
target_include_directories(cinetrack_vulkan PUBLIC ${PROJECT_SOURCE_DIR})
# Headers only: the loader is opened at run time (VulkanLoader), so the library loads and
# falls back to Embree on machines without Vulkan.
target_link_libraries(cinetrack_vulkan PUBLIC cinetrack_sdk Vulkan::Headers PRIVATE ${CMAKE_DL_LIBS})
target_compile_definitions(cinetrack_vulkan PUBLIC CINETRACK_HAS_VULKAN=1 VK_NO_PROTOTYPES)
cinetrack_target_defaults(cinetrack_vulkan)
