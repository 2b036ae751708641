# Renderer tests. The EGL cases skip with the reason where EGL is missing.
radish_add_test(renderer_test SOURCES renderer_test.cc LIBS radish_descriptor)
# These three create EGL contexts: Mesa's driver, unloaded at exit before
# LeakSanitizer reports, leaves 112 bytes it cannot attribute (NO_LEAK_CHECK).
radish_add_test(renderer_conventions_test
  SOURCES renderer_conventions_test.cc LIBS radish_descriptor NO_LEAK_CHECK)
radish_add_test(renderer_agreement_test
  SOURCES renderer_agreement_test.cc LIBS radish_descriptor NO_LEAK_CHECK)
radish_add_test(egl_renderer_test
  SOURCES egl_renderer_test.cc LIBS radish_descriptor Threads::Threads NO_LEAK_CHECK)
radish_add_test(png_encode_test
  SOURCES png_encode_test.cc LIBS radish_descriptor PNG::PNG)
# The shaded thumbnail: placement, light, refusals, determinism.
radish_add_test(thumbnail_test SOURCES thumbnail_test.cc
  LIBS radish_thumbnail radish_testing_png)
# The CPU rasteriser's paired views against each view drawn alone.
radish_add_test(cpu_rasterizer_test SOURCES cpu_rasterizer_test.cc
  LIBS radish_descriptor)
