# The renderer seam (renderer.h): EGL offscreen and a CPU rasteriser that
# draws the same images, plus the standard views and a PNG encoder for dumps.
target_sources(radish_descriptor PRIVATE
  cpu_rasterizer.cc
  egl_renderer.cc
  png_encode.cc
  render_inputs.cc
  renderer.cc
  views.cc)
