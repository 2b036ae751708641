# radish_render: the renderer seam (renderer.h), EGL offscreen and a CPU
# rasteriser that draws the same images, and a PNG encoder for dumps. The
# views themselves are part of the record (record/views.h).
add_library(radish_render STATIC
  cpu_rasterizer.cc
  egl_display.cc
  egl_renderer.cc
  png_encode.cc
  render_inputs.cc
  renderer.cc)
target_link_libraries(radish_render
  PUBLIC radish_mesh radish_record absl::status absl::statusor
  PRIVATE OpenGL::EGL OpenGL::OpenGL PNG::PNG absl::strings absl::str_format)

# radish_thumbnail: a shaded picture of a mesh for people (thumbnail.h), on
# the CPU rasteriser; it normalises as Describe() does (radish_geometry).
add_library(radish_thumbnail STATIC thumbnail.cc)
target_link_libraries(radish_thumbnail
  PUBLIC radish_render radish_mesh radish_record absl::status absl::statusor
  PRIVATE radish_geometry absl::strings)
