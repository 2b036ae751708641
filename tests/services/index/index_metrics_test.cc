// IndexMetricFamilies: every Stats() figure lands in its named family.
#include "services/index/index_metrics.h"

#include <map>
#include <string>

#include "gtest/gtest.h"

namespace radish {
namespace {

// name -> the family's single value (gauge or counter); labelled families
// as name{label=value}.
std::map<std::string, double> Flatten(
    const std::vector<prometheus::MetricFamily>& families) {
  std::map<std::string, double> out;
  for (const prometheus::MetricFamily& f : families) {
    for (const prometheus::ClientMetric& m : f.metric) {
      std::string key = f.name;
      for (const auto& l : m.label) key += "{" + l.name + "=" + l.value + "}";
      const double v = f.type == prometheus::MetricType::Counter
                           ? m.counter.value
                           : m.gauge.value;
      EXPECT_TRUE(out.emplace(key, v).second) << "duplicate " << key;
    }
  }
  return out;
}

TEST(IndexMetrics, PublishesEveryFigureOfStats) {
  index::IndexStats s;
  s.count = 1234;
  s.backend.memory_bytes = 99'000;
  s.normalisers = {.m_g = 0.25, .m_l = 3.5};
  s.normaliser_approximate = true;
  s.normaliser_stale = false;
  s.normaliser_anchors = 64;
  s.backend.prefilter_items = 1000;
  s.backend.pending_items = 234;
  s.backend.prefilter_builds = 3;
  s.context_radii = 777;
  s.context_pending_writes = 12;
  s.context_recomputing = true;
  s.context_recomputations = 4;
  s.context_last_recompute_seconds = 61.5;
  s.backend.last_build_seconds = 0.75;
  s.backend.store.log_bytes = 4096;
  s.backend.store.last_sequence = 17;
  s.backend.store.generation = 5;
  s.backend.store.snapshot_bytes = 8192;
  s.backend.store.compactions = 2;
  s.backend.store.recovery.snapshot_loaded = true;
  s.backend.store.recovery.batches_replayed = 9;
  s.backend.store.recovery.tail_dropped_bytes = 13;

  const std::map<std::string, double> got = Flatten(IndexMetricFamilies(s));
  const std::map<std::string, double> want = {
      {"radish_index_descriptors", 1234},
      {"radish_index_memory_bytes", 99'000},
      {"radish_index_normaliser{component=global}", 0.25},
      {"radish_index_normaliser{component=local}", 3.5},
      {"radish_index_normaliser_approximate", 1},
      {"radish_index_normaliser_stale", 0},
      {"radish_index_normaliser_anchors", 64},
      {"radish_index_prefilter_items", 1000},
      {"radish_index_prefilter_pending_items", 234},
      {"radish_index_prefilter_builds_total", 3},
      {"radish_index_context_radii", 777},
      {"radish_index_context_pending_writes", 12},
      {"radish_index_context_recomputing", 1},
      {"radish_index_context_recomputations_total", 4},
      {"radish_index_context_last_recompute_seconds", 61.5},
      {"radish_index_prefilter_last_build_seconds", 0.75},
      {"radish_index_wal_bytes", 4096},
      {"radish_index_wal_last_sequence", 17},
      {"radish_index_wal_generation", 5},
      {"radish_index_snapshot_bytes", 8192},
      {"radish_index_compactions_total", 2},
      {"radish_index_recovery_snapshot_loaded", 1},
      {"radish_index_recovery_batches_replayed", 9},
      {"radish_index_recovery_tail_dropped_bytes", 13},
  };
  EXPECT_EQ(got, want);
}

TEST(IndexMetrics, CountersAreTypedAsCounters) {
  for (const prometheus::MetricFamily& f :
       IndexMetricFamilies(index::IndexStats{})) {
    const bool total = f.name.ends_with("_total");
    EXPECT_EQ(f.type == prometheus::MetricType::Counter, total) << f.name;
    EXPECT_FALSE(f.help.empty()) << f.name;
  }
}

}  // namespace
}  // namespace radish
