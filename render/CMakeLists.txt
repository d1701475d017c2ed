# decm_render: the OpenGL 3.3 core renderer (render/renderer.h) and its headless side
# (OSMesa context, PNG writer, FrameWriter in render/headless.h).
#
# GL entry points come from a glad 2 loader generated here at build time (never
# committed), loaded through the current context's GetProcAddress — GLFW's in the
# viewer, OSMesa's headless — so no binary links libGL and libOSMesa's gl* together.
# The loader is exported: code that links decm_render may #include <glad/gl.h> and must
# not generate a second one (the glad_gl* symbols would clash).
find_program(GLAD_EXECUTABLE glad REQUIRED)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)

set(DECM_GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${DECM_GLAD_DIR}/src/gl.c ${DECM_GLAD_DIR}/include/glad/gl.h ${DECM_GLAD_DIR}/include/KHR/khrplatform.h
  COMMAND ${GLAD_EXECUTABLE} --api gl:core=3.3 --extensions "" --reproducible --quiet
          --out-path ${DECM_GLAD_DIR} c
  COMMENT "Generating the GL 3.3 core loader with glad"
  VERBATIM)

# The GLSL shaders (assets/shaders/) go into the program as string constants in a header
# written here, so that a PNG written headless needs no files at run time.
set(DECM_SHADERS disc.vert disc.frag solid.vert solid.frag text.vert text.frag)
set(_decm_shader_text "")
foreach(_name ${DECM_SHADERS})
  set(_file ${CMAKE_SOURCE_DIR}/assets/shaders/${_name})
  file(READ ${_file} _src)
  string(MAKE_C_IDENTIFIER ${_name} _id)
  string(APPEND _decm_shader_text "inline constexpr const char* shader_${_id} = R\"glsl(${_src})glsl\";\n")
  set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${_file})
endforeach()
file(CONFIGURE OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/render/shaders.h
     CONTENT "#pragma once\n// Generated from assets/shaders/ by render/CMakeLists.txt: do not edit.\nnamespace decm::render {\n${_decm_shader_text}}  // namespace decm::render\n"
     @ONLY)

add_library(decm_render STATIC
  colour.cpp
  walls.cpp
  renderer.cpp
  text.cpp
  offscreen.cpp
  headless.cpp
  movie.cpp
  ${DECM_GLAD_DIR}/src/gl.c
)
target_include_directories(decm_render PUBLIC ${CMAKE_SOURCE_DIR} ${DECM_GLAD_DIR}/include
                           PRIVATE ${CMAKE_CURRENT_BINARY_DIR}/generated)
# Where the font is looked for first (fonts-dejavu-core); DECM_FONT overrides at run time.
target_compile_definitions(decm_render PRIVATE
  DECM_FONT_PATH="/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
# glad's generated C is not ours to keep warning-clean under -Wpedantic.
set_source_files_properties(${DECM_GLAD_DIR}/src/gl.c PROPERTIES COMPILE_OPTIONS "-w")
target_link_libraries(decm_render PUBLIC decm_engine PRIVATE PkgConfig::OSMESA stb ${CMAKE_DL_LIBS})
