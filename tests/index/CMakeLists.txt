# index tests: one binary per unit, mirroring index/.
radish_add_test(radish_index_metric_test SOURCES distance/metric_test.cc LIBS radish_index)
radish_add_test(radish_index_normaliser_test SOURCES distance/normaliser_test.cc LIBS radish_index)
radish_add_test(radish_index_log_store_test SOURCES storage/log_store_test.cc LIBS radish_index)
radish_add_test(radish_index_factory_test SOURCES search/factory_test.cc LIBS radish_index)
radish_add_test(radish_index_prefilter_recall_test SOURCES search/prefilter_recall_test.cc LIBS radish_index)
radish_add_test(radish_index_test SOURCES index_test.cc LIBS radish_index)
radish_add_test(radish_index_concurrency_test SOURCES index_concurrency_test.cc LIBS radish_index)
