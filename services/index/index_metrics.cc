#include "services/index/index_metrics.h"

#include <string>
#include <utility>

namespace radish {
std::vector<prometheus::MetricFamily> IndexMetricFamilies(
    const index::IndexStats& s) {
  const index::StoreStats& store = s.backend.store;
  const index::RecoveryReport& rec = store.recovery;
  std::vector<prometheus::MetricFamily> f;
  f.push_back(GaugeFamily("radish_index_descriptors", "descriptors stored",
                          static_cast<double>(s.count)));
  f.push_back(GaugeFamily("radish_index_memory_bytes",
                          "estimated memory of rows, ids, maps and pre-filter",
                          static_cast<double>(s.backend.memory_bytes)));

  prometheus::MetricFamily norm;
  norm.name = "radish_index_normaliser";
  norm.help = "the global normalisers: M_g (component=global), M_l (local)";
  norm.type = prometheus::MetricType::Gauge;
  for (const auto& [component, value] :
       {std::pair<const char*, double>{"global", s.normalisers.m_g},
        std::pair<const char*, double>{"local", s.normalisers.m_l}}) {
    prometheus::ClientMetric m;
    m.label.push_back({"component", component});
    m.gauge.value = value;
    norm.metric.push_back(std::move(m));
  }
  f.push_back(std::move(norm));
  f.push_back(GaugeFamily("radish_index_normaliser_approximate",
                          "1 when the normalisers are estimated from anchors",
                          s.normaliser_approximate ? 1 : 0));
  f.push_back(GaugeFamily("radish_index_normaliser_stale",
                          "1 when deletes may have left the normalisers stale",
                          s.normaliser_stale ? 1 : 0));
  f.push_back(GaugeFamily("radish_index_normaliser_anchors",
                          "anchor items the normaliser estimate uses",
                          static_cast<double>(s.normaliser_anchors)));

  f.push_back(GaugeFamily("radish_index_prefilter_items",
                          "descriptors in the current pre-filter",
                          static_cast<double>(s.backend.prefilter_items)));
  f.push_back(GaugeFamily("radish_index_prefilter_pending_items",
                          "descriptors written since the pre-filter was built, "
                          "scanned exactly",
                          static_cast<double>(s.backend.pending_items)));
  f.push_back(GaugeFamily("radish_index_context_radii",
                          "descriptors with a cached contextual-ranking radius",
                          static_cast<double>(s.context_radii)));
  f.push_back(GaugeFamily("radish_index_context_pending_writes",
                          "writes not yet reflected in the context radii",
                          static_cast<double>(s.context_pending_writes)));
  f.push_back(GaugeFamily("radish_index_context_recomputing",
                          "1 while the context radii are recomputed whole",
                          s.context_recomputing ? 1.0 : 0.0));
  f.push_back(CounterFamily("radish_index_context_recomputations_total",
                            "whole recomputations of the context radii",
                            static_cast<double>(s.context_recomputations)));
  f.push_back(GaugeFamily("radish_index_context_last_recompute_seconds",
                          "time the latest whole recomputation took",
                          s.context_last_recompute_seconds));
  f.push_back(CounterFamily("radish_index_prefilter_builds_total",
                            "pre-filter builds since the index opened",
                            static_cast<double>(s.backend.prefilter_builds)));
  f.push_back(GaugeFamily("radish_index_prefilter_last_build_seconds",
                          "time the latest pre-filter build took",
                          s.backend.last_build_seconds));

  f.push_back(GaugeFamily("radish_index_wal_bytes",
                          "bytes in the current write-ahead log file",
                          static_cast<double>(store.log_bytes)));
  f.push_back(GaugeFamily("radish_index_wal_last_sequence",
                          "sequence number of the last durable batch (one "
                          "write-ahead log record each)",
                          static_cast<double>(store.last_sequence)));
  f.push_back(GaugeFamily("radish_index_wal_generation",
                          "generation number of the current log file",
                          static_cast<double>(store.generation)));
  f.push_back(GaugeFamily("radish_index_snapshot_bytes",
                          "bytes in the newest snapshot (0: none)",
                          static_cast<double>(store.snapshot_bytes)));
  f.push_back(CounterFamily("radish_index_compactions_total",
                            "compactions completed since the index opened",
                            static_cast<double>(store.compactions)));

  f.push_back(GaugeFamily("radish_index_recovery_snapshot_loaded",
                          "1 when the last open started from a snapshot",
                          rec.snapshot_loaded ? 1 : 0));
  f.push_back(GaugeFamily("radish_index_recovery_batches_replayed",
                          "log batches the last open replayed",
                          static_cast<double>(rec.batches_replayed)));
  f.push_back(GaugeFamily("radish_index_recovery_tail_dropped_bytes",
                          "bytes of torn log tail the last open dropped",
                          static_cast<double>(rec.tail_dropped_bytes)));
  return f;
}

void AddIndexMetrics(const index::Index* index, Metrics& metrics) {
  metrics.AddScrapeTimeCollector(
      [index] { return IndexMetricFamilies(index->Stats()); });
}

}  // namespace radish
