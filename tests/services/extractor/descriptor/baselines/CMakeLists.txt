# The paper's baseline descriptors (services/extractor/descriptor/baselines/).
radish_add_test(surface_sampler_test SOURCES surface_sampler_test.cc LIBS radish_baselines)
radish_add_test(d2_test SOURCES d2_test.cc LIBS radish_baselines)
radish_add_test(shape_histograms_test SOURCES shape_histograms_test.cc LIBS radish_baselines)
radish_add_test(baseline_test SOURCES baseline_test.cc LIBS radish_baselines)
radish_add_test(quadratic_form_embedding_test SOURCES quadratic_form_embedding_test.cc LIBS radish_baselines)
