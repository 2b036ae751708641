// index_bench: radish's pre-filtered search against its exact scan and
// against FAISS IndexHNSWFlat (METRIC_L1), on descriptors built from the
// dev set's real ones.
//
//   index_bench --n N [--k 10] [--threads T] [--queries Q] [--json]
//               [--dev DIR] [--prefilter SPEC] [--candidate_factor C]
//               [--checks X] [--sweep C:F,...] [--store memory|log]
//               [--faiss] [--faiss_m 16,32,48] [--profile radish|paper]
//               [--weight_local W] [--context_k K]
//               [--faiss_ef_search 16,32,...] [--faiss_ef_construction 100,200]
//
// Data. The 300 meshes of DIR/meshes are described with the descriptor
// library (CPU renderer, default DescriptorParams) and cached in
// /tmp/radish-index-bench/ under a key of the parameters and the mesh files'
// names, sizes and times, so later runs skip the extraction. Items are
// generated in order, item j from an RNG seeded with (seed, j):
//   j < 300: real descriptor j itself;
//   j >= 300: a perturbed copy of a parent p drawn uniformly from the items
//     0 .. min(j, N) - 1 (real or already perturbed), of class c (its real
//     ancestor's class in shapes-dev.cla):
//       sigma_j ~ U(0.02, 0.15) and t_j ~ U(-1, 1) drawn per copy,
//       delta_c,i ~ N(0, 1) per class and component (from (seed, c)),
//       x_i = max(0, p_i * (1 + sigma_j * z_i) * (1 + 0.05 * t_j * delta_c,i))
//     with z_i ~ N(0, 1) per component: multiplicative noise of a per-copy
//     strength plus a small drift shared by the class. Copies of copies make
//     families of varying density around each real shape (copies of one real
//     descriptor only would be near-equidistant from a query, a degenerate
//     nearest-neighbour problem).
// Queries are items N .. N+Q-1: perturbed copies of inserted items that are
// never inserted themselves (held out). Deterministic for a given --seed.
//
// Build. The records are written to the store first (NewMemoryStore(), or a
// LogStore in a temporary directory with --store log), then Index::Create
// loads them, computes the normalisers and builds the pre-filter once:
// "build time" is that call. Resident memory is the growth of
// /proc/self/statm's resident pages (after malloc_trim) around filling the
// store (MemoryStore keeps records in RAM; LogStore keeps only their
// locations and reads them back from its files) and around
// Index::Create (the index's rows, ids, maps and pre-filter), each divided
// by n; bytes_per_descriptor is the index alone, total_bytes_per_descriptor
// adds the store.
//
// Search. Ground truth is the index's exact scan (SearchOptions::exact).
// Latency (p50, p99) is measured one query at a time on one thread; qps with
// --threads searchers sharing the index, over the query list repeated until
// about a second has passed. FAISS gets the same vectors in the scaled L1
// space [G / (72 M_g), L / (468 M_l)] with the index's normalisers, where L1
// is the hybrid distance; it is searched with one OpenMP thread per
// searcher. One IndexHNSWFlat is built for each --faiss_m and
// --faiss_ef_construction (build time and resident growth each), and each is
// measured at every --faiss_ef_search. With a pose group a query is searched
// in all its poses in one call and the results merged by their smallest
// distance: the pose minimum, the same ranking as radish's plain search
// (exact where each per-pose search is). The comparison (versus_faiss) takes,
// for recall@k 0.95 and 0.99, the most queries per second of radish's plain
// rows (the default and --sweep) and of every FAISS setting that reach it.
// This machine's speed moves by a third within minutes and a FAISS build
// takes ten, so right before and right after each FAISS curve radish's
// plain rows are measured again ("radish before", "radish after"), and
// versus_faiss_paired compares each FAISS index with the slower of the two
// measurements of each row, taken within minutes of it rather than an hour.
// Whether IndexIVFFlat takes METRIC_L1 is probed and reported (ivf_l1).
//
// Profile. The documented default unless told otherwise: --profile radish,
// the default record (1,246 floats) with its pose group
// (IndexOptions::pose_permutations), every search a minimum over the 48 cube
// poses, each held-out query given in a random pose of the group
// (--posed_queries, seeded by --seed), and the profile's ranking (w 0.6,
// contextual over k = 20: the radii of every item are computed, which takes
// minutes at 100k); --weight_local and --context_k override it. --profile
// paper: spec's 540 floats, w 0.5, no context. --faiss adds the FAISS peer
// of the plain search (contextual ranking has none: use --context_k 0).
//
// With --json the last line is one JSON object (fields in PrintJson).
#include <malloc.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <optional>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/container/flat_hash_set.h"
#include "absl/flags/flag.h"
#include "absl/flags/parse.h"
#include "absl/flags/usage.h"
#include "absl/strings/numbers.h"
#include "absl/strings/str_cat.h"
#include "absl/strings/str_format.h"
#include "absl/strings/str_join.h"
#include "absl/strings/str_split.h"
#include "index/index.h"
#include "index/index_testing.h"
#include "index/search/huge_page_array.h"
#include "index/search/search_allocator.h"
#include "index/search/spare_threads.h"
#include "index/storage/log_store.h"
#include "index/storage/memory_store.h"
#include "services/extractor/descriptor/describe.h"
#include "services/extractor/descriptor/mesh/reader.h"
#include "services/extractor/descriptor/record/poses.h"
#include "tests/bench/bench_util.h"
#include "tests/bench/default_record.h"

#if RADISH_BENCH_HAVE_FAISS
#include <omp.h>

#include "faiss/IndexFlat.h"
#include "faiss/IndexHNSW.h"
#include "faiss/IndexIVFFlat.h"
#include "faiss/impl/FaissException.h"
#endif

ABSL_FLAG(int64_t, n, 10000, "descriptors in the index");
ABSL_FLAG(int, k, 10, "results per query");
ABSL_FLAG(int, threads, 2, "concurrent searchers for the qps figures");
ABSL_FLAG(int, queries, 200, "held-out queries");
ABSL_FLAG(bool, json, false, "print one JSON object as the last line");
ABSL_FLAG(std::string, dev, "", "shapes-dev folder (default: find it)");
ABSL_FLAG(std::string, prefilter, "",
          "pre-filter spec (default: IndexOptions)");
ABSL_FLAG(int, candidate_factor, 0, "k * this are re-ranked (0: default)");
ABSL_FLAG(int, checks, 0, "pre-filter effort override (0: the spec's)");
ABSL_FLAG(std::string, sweep, "",
          "extra checks:candidate_factor pairs measured on the same build "
          "(e.g. 32:2,64:3); with context, contextual searches against the "
          "exact contextual ranking; checks:cf:nolend measures that row "
          "without lending a spare thread to single searches");
ABSL_FLAG(std::string, store, "memory", "memory or log (a temporary dir)");
ABSL_FLAG(bool, huge_pages, true,
          "rows in transparent huge pages where the kernel gives them (as "
          "radish-index --huge_pages)");
ABSL_FLAG(uint64_t, seed, 1, "generator seed");
ABSL_FLAG(std::string, faiss_m, "16,32,48",
          "FAISS HNSW M values: one index is built for each M and each "
          "--faiss_ef_construction");
ABSL_FLAG(std::string, faiss_ef_construction, "100,200",
          "FAISS HNSW efConstruction values");
ABSL_FLAG(std::string, faiss_ef_search, "16,32,64,128,256,512",
          "FAISS HNSW efSearch values measured on each index");
ABSL_FLAG(bool, faiss, false,
          "run the FAISS HNSW comparison (when built with it): every "
          "--faiss_m x --faiss_ef_construction index, each with its "
          "--faiss_ef_search curve, against radish's plain search (the "
          "default and the --sweep rows); with a pose group each query is "
          "searched in all its poses and merged, the pose minimum. "
          "Contextual ranking has no FAISS peer: use --context_k 0");
ABSL_FLAG(int, context_k, -1,
          "also time contextual ranking over this many neighbours: the "
          "radii of every item (computed by the first contextual search) "
          "and contextual searches; 0: skip; -1: the profile's (radish: 20)");
ABSL_FLAG(int, context_checks, 0,
          "effort of each context radius's neighbour search "
          "(IndexOptions::context_checks; 0: the index's default)");
ABSL_FLAG(int, context_candidate_factor, 0,
          "(k + 1) * this neighbours proposed per radius "
          "(IndexOptions::context_candidate_factor; 0: the index's default)");
ABSL_FLAG(std::string, context_reference, "",
          "checks:candidate_factor,...: for each, also build an index whose "
          "radii search this hard (checks 0: the pre-filter's own), and "
          "report their time and the overlap of its contextual top k with "
          "the main index's");
ABSL_FLAG(int64_t, context_updates, 0,
          "N > 0: also build an index over the first n - N items with the "
          "radii updated in the background, insert the last N items, and "
          "report the time to reflect them and the overlap of its contextual "
          "top k with the main index's (radii computed whole over all n)");
ABSL_FLAG(int, context_update_batch, 100,
          "items per Upsert in the --context_updates run");
ABSL_FLAG(double, weight_local, -1,
          "local weight w of every search; -1: the profile's (radish: 0.6, "
          "paper: 0.5)");
ABSL_FLAG(std::string, filter_fractions, "",
          "comma list of fractions (e.g. 0.01,0.5): for each, searches "
          "restricted to that random share of the stored ids "
          "(SearchOptions::only_ids), recall against the exact filtered "
          "ranking");
ABSL_FLAG(bool, posed_queries, true,
          "with a pose group (--profile radish): each held-out query in a "
          "random pose of the group");
ABSL_FLAG(std::string, profile, "radish",
          "the record and ranking: radish (the documented default: 1,246 "
          "floats compared over the 48 cube poses, w 0.6, context k 20) or "
          "paper (spec's 540 floats, w 0.5, no context)");

namespace radish {

// The record of --profile (the documented default unless told paper).
DescriptorParams BenchParams() {
  return absl::GetFlag(FLAGS_profile) == "paper" ? DescriptorParams{}
                                                 : bench::DefaultRecordParams();
}

// --profile's ranking, with --weight_local and --context_k where given.
Ranking BenchRanking() {
  absl::StatusOr<Profile> profile = ProfileNamed(absl::GetFlag(FLAGS_profile));
  Ranking r = profile.ok() ? profile->ranking : Ranking{};
  if (absl::GetFlag(FLAGS_weight_local) >= 0) {
    r.weight_local = absl::GetFlag(FLAGS_weight_local);
  }
  if (absl::GetFlag(FLAGS_context_k) >= 0) {
    r.context_k = absl::GetFlag(FLAGS_context_k);
  }
  return r;
}
namespace {

using bench::CpuModel;
using bench::Percentile;

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using index::Index;

double Seconds(Clock::time_point since) {
  return std::chrono::duration<double>(Clock::now() - since).count();
}

// Resident bytes, after returning free heap pages to the system.
int64_t ResidentBytes() {
  malloc_trim(0);
  std::ifstream in("/proc/self/statm");
  int64_t size = 0, resident = 0;
  in >> size >> resident;
  return resident * sysconf(_SC_PAGESIZE);
}

// Bytes of the process's memory in transparent huge pages (0 when
// unreadable).
int64_t HugePageBytes() {
  std::ifstream in("/proc/self/smaps_rollup");
  std::string line;
  while (std::getline(in, line)) {
    if (line.rfind("AnonHugePages:", 0) == 0) {
      return std::atoll(line.c_str() + 14) * 1024;
    }
  }
  return 0;
}

// Stable across runs and builds (absl::Hash is seeded per process).
uint64_t Mix(uint64_t x) {  // splitmix64's finaliser
  x += 0x9e3779b97f4a7c15ull;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ull;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebull;
  return x ^ (x >> 31);
}
uint64_t Fnv1a(absl::string_view s) {
  uint64_t h = 0xcbf29ce484222325ull;
  for (unsigned char c : s) h = (h ^ c) * 0x100000001b3ull;
  return h;
}

// ---- Real descriptors, described once and cached ----

struct Real {
  std::string name;
  int cls = 0;
  std::vector<float> g, l;
};

std::optional<std::string> FindDev() {
  if (!absl::GetFlag(FLAGS_dev).empty()) return absl::GetFlag(FLAGS_dev);
  if (const char* env = std::getenv("RADISH_SHARED_DATA")) return env;
  for (fs::path p = fs::current_path(); !p.empty(); p = p.parent_path()) {
    fs::path c = p / "shared" / "data" / "shapes-dev";
    if (fs::is_directory(c / "meshes")) return c.string();
    if (p == p.parent_path()) break;
  }
  return std::nullopt;
}

// Class index of each model id, from the PSB .cla file.
std::map<std::string, int> ReadClasses(const std::string& dev) {
  std::map<std::string, int> out;
  std::ifstream in(dev + "/shapes-dev.cla");
  std::string line;
  int cls = -1, left = 0;
  std::getline(in, line);  // "PSB 1"
  std::getline(in, line);  // classes, models
  while (std::getline(in, line)) {
    std::vector<std::string> f = absl::StrSplit(line, ' ', absl::SkipEmpty());
    if (f.empty()) continue;
    if (left == 0 && f.size() == 3) {
      ++cls;
      (void)absl::SimpleAtoi(f[2], &left);
      continue;
    }
    if (left > 0) {
      out[f[0]] = cls;
      --left;
    }
  }
  return out;
}

absl::StatusOr<std::vector<Real>> LoadReal(const std::string& dev) {
  std::vector<fs::path> files;
  for (const auto& e : fs::directory_iterator(dev + "/meshes")) {
    if (e.is_regular_file()) files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) return absl::NotFoundError("no meshes in " + dev);
  const DescriptorParams params = BenchParams();
  std::string key = ParamsKey(params);
  for (const fs::path& f : files) {
    absl::StrAppend(&key, "|", f.filename().string(), ":", fs::file_size(f),
                    ":", fs::last_write_time(f).time_since_epoch().count());
  }
  const fs::path cache_dir = "/tmp/radish-index-bench";
  const fs::path cache =
      cache_dir / absl::StrFormat("dev-%016x.bin", Fnv1a(key));
  const std::map<std::string, int> classes = ReadClasses(dev);
  std::vector<Real> real(files.size());
  for (size_t i = 0; i < files.size(); ++i) {
    real[i].name = files[i].stem().string();
    auto it = classes.find(real[i].name);
    real[i].cls = it == classes.end() ? 0 : it->second;
  }
  const size_t gs = params.global_size(), ls = params.local_size();
  if (std::ifstream in(cache, std::ios::binary); in) {
    for (Real& r : real) {
      r.g.resize(gs);
      r.l.resize(ls);
      in.read(reinterpret_cast<char*>(r.g.data()), gs * sizeof(float));
      in.read(reinterpret_cast<char*>(r.l.data()), ls * sizeof(float));
    }
    if (in) return real;
  }
  std::fprintf(stderr, "describing %zu meshes (cached in %s)\n", files.size(),
               cache.c_str());
  std::atomic<size_t> next{0};
  std::atomic<bool> failed{false};
  std::string error;
  std::mutex mu;
  auto worker = [&] {
    auto describer = Describer::Create(RendererKind::kCpu);
    if (!describer.ok()) {
      std::lock_guard<std::mutex> l(mu);
      error = describer.status().ToString();
      failed = true;
      return;
    }
    for (size_t i; (i = next.fetch_add(1)) < files.size();) {
      absl::StatusOr<Mesh> mesh = ReadMeshFile(files[i].string());
      absl::StatusOr<radish::Descriptor> d =
          mesh.ok() ? (*describer)->Describe(*std::move(mesh), params)
                    : absl::StatusOr<radish::Descriptor>(mesh.status());
      if (!d.ok()) {
        std::lock_guard<std::mutex> l(mu);
        error = absl::StrCat(files[i].string(), ": ", d.status().ToString());
        failed = true;
        return;
      }
      real[i].g = std::move(d->global);
      real[i].l = std::move(d->local);
    }
  };
  std::vector<std::thread> threads;
  for (unsigned t = 0; t < std::max(1u, std::thread::hardware_concurrency());
       ++t) {
    threads.emplace_back(worker);
  }
  for (auto& t : threads) t.join();
  if (failed) return absl::InternalError(error);
  fs::create_directories(cache_dir);
  const std::string tmp = cache.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary);
    for (const Real& r : real) {
      out.write(reinterpret_cast<const char*>(r.g.data()), gs * sizeof(float));
      out.write(reinterpret_cast<const char*>(r.l.data()), ls * sizeof(float));
    }
  }
  fs::rename(tmp, cache);
  return real;
}

// ---- The generator (file comment) ----

// Items 0..count-1 as rows [G | L] (file comment), generated in order: an
// item depends on its parent, an earlier item below n.
std::vector<float> Generate(const std::vector<Real>& real, uint64_t seed,
                            size_t n, size_t count) {
  const size_t gs = real[0].g.size(), dim = gs + real[0].l.size();
  int classes = 0;
  for (const Real& r : real) classes = std::max(classes, r.cls + 1);
  std::vector<std::vector<float>> drift(classes, std::vector<float>(dim));
  for (int c = 0; c < classes; ++c) {
    std::mt19937_64 rng(Mix(Mix(seed) ^ (uint64_t{0xc1a55} << 32) ^ c));
    std::normal_distribution<float> n01;
    for (float& v : drift[c]) v = n01(rng);
  }
  std::vector<float> rows(count * dim);
  // The class of each item (its real ancestor's).
  std::vector<int> cls(count);
  std::normal_distribution<float> n01;
  for (size_t j = 0; j < count; ++j) {
    float* out = rows.data() + j * dim;
    if (j < real.size()) {
      std::copy(real[j].g.begin(), real[j].g.end(), out);
      std::copy(real[j].l.begin(), real[j].l.end(), out + gs);
      cls[j] = real[j].cls;
      continue;
    }
    std::mt19937_64 rng(Mix(Mix(seed) ^ j));
    const size_t parent =
        std::uniform_int_distribution<size_t>(0, std::min(j, n) - 1)(rng);
    const float sigma =
        std::uniform_real_distribution<float>(0.02f, 0.15f)(rng);
    const float t = std::uniform_real_distribution<float>(-1, 1)(rng);
    cls[j] = cls[parent];
    const std::vector<float>& d = drift[cls[j]];
    const float* p = rows.data() + parent * dim;
    for (size_t i = 0; i < dim; ++i) {
      out[i] = std::max(0.0f,
                        p[i] * (1 + sigma * n01(rng)) * (1 + 0.05f * t * d[i]));
    }
  }
  return rows;
}

index::Descriptor DescriptorOf(const float* row, size_t gs, size_t ls) {
  return {kDescriptorVersion, ParamsKey(BenchParams()),
          std::vector<float>(row, row + gs),
          std::vector<float>(row + gs, row + gs + ls)};
}

std::string IdOf(uint64_t j) { return absl::StrFormat("b%08d", j); }

// ---- Measurement ----

struct Figures {
  double recall = 0;
  double p50_ms = 0, p99_ms = 0, qps = 0;
};

// Runs `search(q)` (returning ids) for every query: latency one at a time,
// then qps with `threads` threads.
template <typename SearchFn>
Figures Measure(const std::vector<index::Descriptor>& queries,
                const std::vector<std::set<std::string>>* truth, int threads,
                double min_seconds, SearchFn search,
                std::vector<std::vector<std::string>>* results = nullptr) {
  Figures f;
  std::vector<double> lat;
  double hits = 0, wanted = 0;
  for (size_t i = 0; i < queries.size(); ++i) {
    const auto start = Clock::now();
    std::vector<std::string> ids = search(queries[i]);
    lat.push_back(Seconds(start) * 1e3);
    if (truth != nullptr) {
      for (const std::string& id : ids) hits += (*truth)[i].count(id);
      wanted += (*truth)[i].size();
    }
    if (results != nullptr) results->push_back(std::move(ids));
  }
  f.recall = wanted > 0 ? hits / wanted : 1;
  f.p50_ms = Percentile(lat, 0.5);
  f.p99_ms = Percentile(lat, 0.99);
  // Enough passes for about min_seconds of wall time.
  const double pass_s = Percentile(lat, 0.5) * 1e-3 * queries.size() / threads;
  const size_t total =
      queries.size() *
      std::max<size_t>(
          1, static_cast<size_t>(min_seconds / std::max(pass_s, 1e-9)));
  std::atomic<size_t> next{0};
  const auto start = Clock::now();
  std::vector<std::thread> pool;
  for (int t = 0; t < threads; ++t) {
    pool.emplace_back([&] {
      for (size_t i; (i = next.fetch_add(1)) < total;) {
        search(queries[i % queries.size()]);
      }
    });
  }
  for (auto& t : pool) t.join();
  f.qps = total / Seconds(start);
  return f;
}

std::vector<std::string> Ids(
    const absl::StatusOr<std::vector<index::SearchResult>>& r) {
  std::vector<std::string> ids;
  if (!r.ok()) {
    std::fprintf(stderr, "index_bench: search failed: %s\n",
                 r.status().ToString().c_str());
    std::exit(1);
  }
  for (const auto& x : *r) ids.push_back(x.id);
  return ids;
}

// One radish setting on the plain search's recall-qps curve.
struct CurvePoint {
  std::string setting;
  Figures f;
};

// One FAISS HNSW index: its build and its efSearch curve.
struct FaissIndexFigures {
  struct Row {
    int ef_search;
    Figures f;
  };
  int m = 0, ef_construction = 0;
  double build_s = 0, bytes_per_descriptor = 0;
  std::vector<Row> rows;
  // radish's plain rows measured again right before and right after this
  // curve, and of each row the slower: the comparison meets the phase of a
  // machine whose speed moves within minutes, and is not flattered by it.
  std::vector<CurvePoint> radish_before, radish_after, radish_paired;
};

// "16,32,48" -> {16, 32, 48}; nullopt for anything but positive integers.
std::optional<std::vector<int>> PositiveInts(absl::string_view list) {
  std::vector<int> out;
  for (absl::string_view part : absl::StrSplit(list, ',')) {
    int v = 0;
    if (!absl::SimpleAtoi(part, &v) || v <= 0) return std::nullopt;
    out.push_back(v);
  }
  return out;
}

// The k smallest (distance, label) pairs of several searches' results, each
// label once at its smallest distance, as ids.
std::vector<std::string> MergedByMinimum(const std::vector<float>& dist,
                                         const std::vector<int64_t>& labels,
                                         size_t k) {
  std::map<int64_t, float> best;
  for (size_t i = 0; i < labels.size(); ++i) {
    if (labels[i] < 0) continue;
    auto [it, inserted] = best.emplace(labels[i], dist[i]);
    if (!inserted) it->second = std::min(it->second, dist[i]);
  }
  std::vector<std::pair<float, int64_t>> order;
  for (const auto& [label, d] : best) order.push_back({d, label});
  std::sort(order.begin(), order.end());
  std::vector<std::string> ids;
  for (size_t i = 0; i < order.size() && i < k; ++i) {
    ids.push_back(IdOf(static_cast<uint64_t>(order[i].second)));
  }
  return ids;
}

// The FAISS settings as points of one curve, named by M, efC and efSearch.
std::vector<CurvePoint> FaissCurve(
    const std::vector<FaissIndexFigures>& indexes) {
  std::vector<CurvePoint> out;
  for (const FaissIndexFigures& x : indexes) {
    for (const FaissIndexFigures::Row& r : x.rows) {
      out.push_back({absl::StrFormat("M=%d efC=%d efSearch=%d", x.m,
                                     x.ef_construction, r.ef_search),
                     r.f});
    }
  }
  return out;
}

// The point with the most queries per second among those whose recall
// reaches `target`.
std::optional<CurvePoint> Fastest(const std::vector<CurvePoint>& curve,
                                  double target) {
  std::optional<CurvePoint> out;
  for (const CurvePoint& c : curve) {
    if (c.f.recall >= target && (!out || c.f.qps > out->f.qps)) out = c;
  }
  return out;
}

// "radish <point>, FAISS <point>: <ratio>x FAISS" at one recall target.
std::string Versus(const std::optional<CurvePoint>& ours,
                   const std::optional<CurvePoint>& theirs) {
  auto point = [](const std::optional<CurvePoint>& c) {
    return c ? absl::StrFormat("%.1f qps (%s, recall %.4f)", c->f.qps,
                               c->setting, c->f.recall)
             : std::string("not reached");
  };
  std::string out =
      absl::StrCat("radish ", point(ours), ", FAISS ", point(theirs));
  if (ours && theirs) {
    absl::StrAppendFormat(&out, ": %.2fx FAISS", ours->f.qps / theirs->f.qps);
  }
  return out;
}

std::string FastestJson(const std::optional<CurvePoint>& c) {
  if (!c) return "null";
  return absl::StrFormat(
      "{\"setting\": \"%s\", \"recall_at_k\": %.4f, \"qps\": %.1f, "
      "\"p50_ms\": %.4f}",
      c->setting, c->f.recall, c->f.qps, c->f.p50_ms);
}

#if RADISH_BENCH_HAVE_FAISS
// Whether this FAISS's IndexIVFFlat ranks by L1 (1.7.3 refuses it when a
// search asks for its list scanner, which is asked for here, outside the
// OpenMP region a search would throw from).
std::string FaissIvfL1Support(int dim) {
  try {
    faiss::IndexFlat quantizer(dim, faiss::METRIC_L1);
    faiss::IndexIVFFlat ivf(&quantizer, dim, 1, faiss::METRIC_L1);
    std::unique_ptr<faiss::InvertedListScanner> scanner(
        ivf.get_InvertedListScanner(false, nullptr));
    return "supported (not measured by this bench)";
  } catch (const faiss::FaissException& e) {
    return absl::StrCat("unsupported (", e.what(), ")");
  }
}
#endif

int Run() {
  if (!ProfileNamed(absl::GetFlag(FLAGS_profile)).ok()) {
    std::fprintf(stderr, "index_bench: --profile is radish or paper\n");
    return 2;
  }
  const int64_t n = absl::GetFlag(FLAGS_n);
  const int k = absl::GetFlag(FLAGS_k);
  const int threads = std::max(1, absl::GetFlag(FLAGS_threads));
  const int nq = std::max(1, absl::GetFlag(FLAGS_queries));
  std::optional<std::string> dev = FindDev();
  if (!dev) {
    std::fprintf(stderr, "index_bench: shapes-dev not found; pass --dev\n");
    return 2;
  }
  const auto t_describe = Clock::now();
  absl::StatusOr<std::vector<Real>> real = LoadReal(*dev);
  if (!real.ok()) {
    std::fprintf(stderr, "index_bench: %s\n", real.status().ToString().c_str());
    return 1;
  }
  std::fprintf(stderr, "%zu real descriptors in %.1f s\n", real->size(),
               Seconds(t_describe));
  const auto t_gen = Clock::now();
  const size_t gs = real->front().g.size(), ls = real->front().l.size();
  const size_t dim = gs + ls;
  std::vector<float> data =
      Generate(*real, absl::GetFlag(FLAGS_seed), n, n + nq);
  std::fprintf(stderr, "generated %lld + %d items in %.1f s\n",
               static_cast<long long>(n), nq, Seconds(t_gen));
  auto item = [&](size_t j) {
    return DescriptorOf(data.data() + j * dim, gs, ls);
  };

  index::IndexOptions options;
  if (!absl::GetFlag(FLAGS_prefilter).empty()) {
    options.backend.prefilter = absl::GetFlag(FLAGS_prefilter);
  }
  options.backend.background_rebuild =
      false;  // Create builds once, synchronously
  // The index service's pose groups (services/index/record_poses.h).
  options.pose_permutations = [](const index::DescriptorIdentity&) {
    return RecordPosePermutations(BenchParams());
  };
  options.max_batch = 1 << 20;
  options.store.compact_log_bytes = 0;
  if (absl::GetFlag(FLAGS_context_checks) > 0) {
    options.context_checks = absl::GetFlag(FLAGS_context_checks);
  }
  if (absl::GetFlag(FLAGS_context_candidate_factor) > 0) {
    options.context_candidate_factor =
        absl::GetFlag(FLAGS_context_candidate_factor);
  }
  index::SearchOptions so;
  so.k = k;
  if (absl::GetFlag(FLAGS_candidate_factor) > 0) {
    so.candidate_factor = absl::GetFlag(FLAGS_candidate_factor);
  }
  so.checks = absl::GetFlag(FLAGS_checks);
  const Ranking ranking = BenchRanking();
  so.weight_local = ranking.weight_local;

  // Fill the store.
  const std::string store_kind = absl::GetFlag(FLAGS_store);
  std::string store_dir;
  // A store holding items 0 .. count - 1 (a LogStore in `dir` with --store
  // log).
  auto fill_store = [&](int64_t count, const std::string& dir)
      -> absl::StatusOr<std::unique_ptr<index::DescriptorStore>> {
    std::unique_ptr<index::DescriptorStore> out;
    if (store_kind == "log") {
      fs::remove_all(dir);
      auto s = index::LogStore::Open(dir, options.store);
      if (!s.ok()) return s.status();
      out = *std::move(s);
    } else {
      out = index::NewMemoryStore();
    }
    constexpr int64_t kBatch = 20000;
    std::vector<index::DescriptorRecord> batch;
    for (int64_t b = 0; b < count; b += kBatch) {
      batch.resize(std::min(kBatch, count - b));
      std::vector<std::thread> gens;
      for (int t = 0; t < 2; ++t) {
        gens.emplace_back([&, t] {
          for (size_t i = t; i < batch.size(); i += 2) {
            batch[i] = {IdOf(b + i), item(b + i), ""};
          }
        });
      }
      for (auto& t : gens) t.join();
      if (absl::Status s = out->Put(std::move(batch)); !s.ok()) return s;
      batch.clear();
    }
    return out;
  };
  const int64_t rss0 = ResidentBytes();
  const auto t_fill = Clock::now();
  if (store_kind == "log") {
    store_dir = absl::StrFormat("/tmp/radish-index-bench/store-%d", getpid());
  }
  std::unique_ptr<index::DescriptorStore> store;
  {
    auto filled = fill_store(n, store_dir);
    if (!filled.ok()) {
      std::fprintf(stderr, "index_bench: %s\n",
                   filled.status().ToString().c_str());
      return 1;
    }
    store = *std::move(filled);
  }
  const double fill_s = Seconds(t_fill);
  const int64_t rss1 = ResidentBytes();

  const auto t_build = Clock::now();
  absl::StatusOr<std::unique_ptr<Index>> created =
      Index::Create(std::move(store), options);
  if (!created.ok()) {
    std::fprintf(stderr, "index_bench: %s\n",
                 created.status().ToString().c_str());
    return 1;
  }
  std::unique_ptr<Index> idx = *std::move(created);
  const double build_s = Seconds(t_build);
  const int64_t rss2 = ResidentBytes();
  const index::IndexStats stats = idx->Stats();
  const double store_bpd = double(rss1 - rss0) / n;
  const double index_bpd = double(rss2 - rss1) / n;
  const double raw_bpd = dim * sizeof(float);
  std::printf(
      "n %lld, dim %zu, store %s; fill %.1f s, index build %.1f s "
      "(pre-filter %.1f s)\n",
      static_cast<long long>(n), dim, store_kind.c_str(), fill_s, build_s,
      stats.backend.last_build_seconds);
  std::printf(
      "resident per descriptor: index %.0f B (%.2fx raw %.0f B), store %.0f "
      "B, total %.0f B (%.2fx); Stats().memory_bytes/n %.0f B\n",
      index_bpd, index_bpd / raw_bpd, raw_bpd, store_bpd, index_bpd + store_bpd,
      (index_bpd + store_bpd) / raw_bpd,
      double(stats.backend.memory_bytes) / n);
  const int64_t huge_page_bytes = HugePageBytes();
  std::printf("huge pages %s; %.2f GB of the process in them\n",
              index::HugePageAdvice() ? "asked for" : "not asked for",
              huge_page_bytes / 1e9);

  // With a pose group each query comes in a random pose of it, as a mesh
  // aligned by PCA may: the index must find its neighbours in any pose.
  std::vector<index::Descriptor> queries;
  const std::vector<RecordPermutation> poses =
      absl::GetFlag(FLAGS_posed_queries) ? RecordPosePermutations(BenchParams())
                                         : std::vector<RecordPermutation>{};
  std::mt19937_64 pose_rng(absl::GetFlag(FLAGS_seed) + 17);
  for (int i = 0; i < nq; ++i) {
    if (poses.empty()) {
      queries.push_back(item(n + i));
      continue;
    }
    const float* row = data.data() + (n + i) * dim;
    const RecordPermutation& pose = poses[pose_rng() % poses.size()];
    std::vector<float> posed(dim);
    for (size_t j = 0; j < dim; ++j) posed[j] = row[pose[j]];
    queries.push_back(DescriptorOf(posed.data(), gs, ls));
  }

  // Exact: the ground truth.
  index::SearchOptions exact = so;
  exact.exact = true;
  std::vector<std::vector<std::string>> truth_ids;
  const Figures ex = Measure(
      queries, nullptr, threads, 1.0,
      [&](const index::Descriptor& q) { return Ids(idx->Search(q, exact)); },
      &truth_ids);
  std::vector<std::set<std::string>> truth;
  for (auto& ids : truth_ids) truth.emplace_back(ids.begin(), ids.end());
  const Figures pf = Measure(
      queries, &truth, threads, 1.0,
      [&](const index::Descriptor& q) { return Ids(idx->Search(q, so)); });
  std::printf("%-44s %8s %8s %8s %9s\n", "method", "recall", "p50_ms", "p99_ms",
              "qps");
  std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n", "exact", 1.0, ex.p50_ms,
              ex.p99_ms, ex.qps);
  // Labelled with the effort the index gives what `so` leaves at 0.
  const index::SearchOptions plain_effort =
      index::WithDefaultEffort(so, options);
  const std::string pf_name = absl::StrCat(
      stats.backend.prefilter, " cf=", plain_effort.candidate_factor,
      plain_effort.checks > 0 ? absl::StrCat(" checks=", plain_effort.checks)
                              : "");
  std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n", pf_name.c_str(), pf.recall,
              pf.p50_ms, pf.p99_ms, pf.qps);
  // Contextual ranking: the first search computes every item's radius
  // (background_rebuild is off, so inside the call); recall is against the
  // exact contextual ranking, and the overlap with the plain top k says how
  // much context changes.
  std::string context_json = "null";
  // The main index's contextual top k per query, and its options.
  std::vector<std::vector<std::string>> main_ctx_ids;
  // The exact contextual ranking's top k per query.
  std::vector<std::set<std::string>> ctx_truth;
  index::SearchOptions cs = so;
  cs.context_k = ranking.context_k;
  const int64_t context_updates = absl::GetFlag(FLAGS_context_updates);
  if (const int context_k = ranking.context_k; context_k > 0) {
    const auto t_radii = Clock::now();
    if (auto first = idx->Search(queries.front(), cs); !first.ok()) {
      std::fprintf(stderr, "index_bench: %s\n",
                   first.status().ToString().c_str());
      return 1;
    }
    const double radii_s = Seconds(t_radii);
    // Its own ground truth: the exact contextual ranking (every item).
    index::SearchOptions cs_exact = cs;
    cs_exact.exact = true;
    std::vector<std::vector<std::string>> ctx_truth_ids;
    const Figures cx = Measure(
        queries, nullptr, threads, 1.0,
        [&](const index::Descriptor& q) {
          return Ids(idx->Search(q, cs_exact));
        },
        &ctx_truth_ids);
    for (auto& ids : ctx_truth_ids)
      ctx_truth.emplace_back(ids.begin(), ids.end());
    std::vector<std::vector<std::string>> ctx_ids;
    const Figures cf = Measure(
        queries, &ctx_truth, threads, 1.0,
        [&](const index::Descriptor& q) { return Ids(idx->Search(q, cs)); },
        &ctx_ids);
    main_ctx_ids = ctx_ids;
    // How far contextual ranking moves the plain top k.
    double overlap = 0;
    for (size_t i = 0; i < ctx_ids.size(); ++i) {
      for (const std::string& id : ctx_ids[i]) overlap += truth[i].count(id);
    }
    overlap /= std::max<double>(1, double(ctx_ids.size()) * k);
    std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n",
                absl::StrCat("exact context_k=", context_k).c_str(), 1.0,
                cx.p50_ms, cx.p99_ms, cx.qps);
    const index::SearchOptions ctx_effort =
        index::WithDefaultEffort(cs, options);
    std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n",
                absl::StrCat(stats.backend.prefilter,
                             " cf=", ctx_effort.candidate_factor, " checks=",
                             ctx_effort.checks, " context_k=", context_k)
                    .c_str(),
                cf.recall, cf.p50_ms, cf.p99_ms, cf.qps);
    std::printf(
        "context radii of %lld items: %.2f s (one search each, checks %d, "
        "cf %d); top %d "
        "overlap with the plain ranking %.4f\n",
        static_cast<long long>(n), radii_s, options.context_checks,
        options.context_candidate_factor, k, overlap);
    context_json = absl::StrFormat(
        "{\"context_k\": %d, \"checks\": %d, \"candidate_factor\": %d, "
        "\"radii_s\": %.3f, \"radii_checks\": %d, "
        "\"radii_candidate_factor\": %d, \"radii_threads\": %u, "
        "\"recall_at_k\": %.4f, "
        "\"overlap_with_plain_at_k\": %.4f, \"p50_ms\": %.4f, "
        "\"p99_ms\": %.4f, \"qps\": %.1f, \"exact_p50_ms\": %.4f}",
        context_k, ctx_effort.checks, ctx_effort.candidate_factor, radii_s,
        options.context_checks, options.context_candidate_factor,
        options.context_threads > 0
            ? static_cast<unsigned>(options.context_threads)
            : std::thread::hardware_concurrency(),
        cf.recall, overlap, cf.p50_ms, cf.p99_ms, cf.qps, cx.p50_ms);
  }
  // Filtered searches: a random share of the ids, its own exact truth.
  std::vector<std::string> filter_json;
  for (absl::string_view part : absl::StrSplit(
           absl::GetFlag(FLAGS_filter_fractions), ',', absl::SkipEmpty())) {
    double fraction = 0;
    if (!absl::SimpleAtod(part, &fraction) || fraction <= 0 || fraction > 1) {
      std::fprintf(stderr, "index_bench: --filter_fractions: bad '%s'\n",
                   std::string(part).c_str());
      return 2;
    }
    std::mt19937_64 pick(absl::GetFlag(FLAGS_seed) + 7);
    std::bernoulli_distribution in(fraction);
    auto only = std::make_shared<absl::flat_hash_set<std::string>>();
    for (int64_t j = 0; j < n; ++j) {
      if (in(pick)) only->insert(IdOf(j));
    }
    index::SearchOptions fs = so, fs_exact = exact;
    fs.only_ids = fs_exact.only_ids = only;
    std::vector<std::vector<std::string>> ftruth_ids;
    const Figures fx = Measure(
        queries, nullptr, threads, 1.0,
        [&](const index::Descriptor& q) {
          return Ids(idx->Search(q, fs_exact));
        },
        &ftruth_ids);
    std::vector<std::set<std::string>> ftruth;
    for (auto& ids : ftruth_ids) ftruth.emplace_back(ids.begin(), ids.end());
    const Figures ff = Measure(
        queries, &ftruth, threads, 1.0,
        [&](const index::Descriptor& q) { return Ids(idx->Search(q, fs)); });
    const std::string name = absl::StrFormat("%s filter %g (%zu ids)", pf_name,
                                             fraction, only->size());
    std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n",
                absl::StrFormat("exact filter %g", fraction).c_str(), 1.0,
                fx.p50_ms, fx.p99_ms, fx.qps);
    std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n", name.c_str(), ff.recall,
                ff.p50_ms, ff.p99_ms, ff.qps);
    filter_json.push_back(absl::StrFormat(
        "{\"fraction\": %g, \"ids\": %zu, \"recall_at_k\": %.4f, "
        "\"p50_ms\": %.4f, \"p99_ms\": %.4f, \"qps\": %.1f, "
        "\"exact_p50_ms\": %.4f}",
        fraction, only->size(), ff.recall, ff.p50_ms, ff.p99_ms, ff.qps,
        fx.p50_ms));
  }
  // Further effort settings on the same structure: one run gives a curve.
  // The plain ones, with the default, are what FAISS is compared with.
  std::vector<CurvePoint> radish_curve = {
      {plain_effort.checks > 0
           ? absl::StrFormat("default, checks=%d cf=%d", plain_effort.checks,
                             plain_effort.candidate_factor)
           : absl::StrFormat("default, cf=%d", plain_effort.candidate_factor),
       pf}};
  // The options of each radish_curve point (and whether it lends), to
  // measure them again beside each FAISS curve.
  std::vector<std::pair<index::SearchOptions, bool>> radish_settings = {
      {so, true}};
  std::vector<std::string> sweep_json;
  for (absl::string_view pair :
       absl::StrSplit(absl::GetFlag(FLAGS_sweep), ',', absl::SkipEmpty())) {
    const std::vector<std::string> parts = absl::StrSplit(pair, ':');
    index::SearchOptions sw = so;
    const bool lend = parts.size() != 3;
    if (parts.size() < 2 || parts.size() > 3 ||
        (!lend && parts[2] != "nolend") ||
        !absl::SimpleAtoi(parts[0], &sw.checks) ||
        !absl::SimpleAtoi(parts[1], &sw.candidate_factor) || sw.checks <= 0 ||
        sw.candidate_factor <= 0) {
      std::fprintf(stderr,
                   "bad --sweep entry '%s' (want checks:cf or "
                   "checks:cf:nolend)\n",
                   std::string(pair).c_str());
      return 2;
    }
    index::SpareThreads::SetLending(lend);
    // With context, the default ranking against its exact ranking.
    const bool contextual = !ctx_truth.empty();
    if (contextual) sw.context_k = cs.context_k;
    const Figures f = Measure(
        queries, contextual ? &ctx_truth : &truth, threads, 1.0,
        [&](const index::Descriptor& q) { return Ids(idx->Search(q, sw)); });
    index::SpareThreads::SetLending(true);
    std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n",
                absl::StrCat(
                    stats.backend.prefilter, " cf=", sw.candidate_factor,
                    " checks=", sw.checks,
                    contextual ? absl::StrCat(" context_k=", sw.context_k) : "",
                    lend ? "" : " nolend")
                    .c_str(),
                f.recall, f.p50_ms, f.p99_ms, f.qps);
    if (!contextual) {
      radish_curve.push_back(
          {absl::StrFormat("checks=%d cf=%d", sw.checks, sw.candidate_factor),
           f});
      radish_settings.push_back({sw, lend});
    }
    sweep_json.push_back(absl::StrFormat(
        "{\"checks\": %d, \"candidate_factor\": %d, \"context_k\": %d, "
        "\"lend\": %s, \"recall_at_k\": %.4f, "
        "\"p50_ms\": %.4f, \"p99_ms\": %.4f, \"qps\": %.1f}",
        sw.checks, sw.candidate_factor, sw.context_k, lend ? "true" : "false",
        f.recall, f.p50_ms, f.p99_ms, f.qps));
  }

  // FAISS HNSW over the same scaled vectors: one index per M and
  // efConstruction, each measured at every efSearch.
  const index::Normalisers m = stats.normalisers;
  auto scaled = [&](const index::Descriptor& d, float* out) {
    const float wg = m.m_g > 0 ? float(1 / (m.m_g * gs)) : 0.f;
    const float wl = m.m_l > 0 ? float(1 / (m.m_l * ls)) : 0.f;
    for (size_t i = 0; i < gs; ++i) out[i] = d.g[i] * wg;
    for (size_t i = 0; i < ls; ++i) out[gs + i] = d.l[i] * wl;
  };
  std::vector<FaissIndexFigures> faiss_indexes;
  std::string faiss_ivf_l1 = "not probed";
  bool faiss_ran = false;
#if RADISH_BENCH_HAVE_FAISS
  if (absl::GetFlag(FLAGS_faiss)) {
    const std::optional<std::vector<int>> ms =
        PositiveInts(absl::GetFlag(FLAGS_faiss_m));
    const std::optional<std::vector<int>> efcs =
        PositiveInts(absl::GetFlag(FLAGS_faiss_ef_construction));
    const std::optional<std::vector<int>> efs =
        PositiveInts(absl::GetFlag(FLAGS_faiss_ef_search));
    if (!ms || !efcs || !efs) {
      std::fprintf(stderr,
                   "index_bench: --faiss_m, --faiss_ef_construction and "
                   "--faiss_ef_search take comma lists of positive integers\n");
      return 2;
    }
    if (ranking.context_k > 0) {
      std::fprintf(stderr,
                   "index_bench: FAISS is compared with the plain search "
                   "(contextual ranking has no FAISS peer); the contextual "
                   "rows above are not part of the comparison\n");
    }
    faiss_ran = true;
    faiss_ivf_l1 = FaissIvfL1Support(static_cast<int>(dim));
    std::printf("faiss IndexIVFFlat with METRIC_L1: %s\n",
                faiss_ivf_l1.c_str());
    // The pose minimum as FAISS can give it: every pose of the query
    // searched, the results merged by their smallest distance. An item of
    // the pose-minimum top k is in the top k of its best pose, so with exact
    // per-pose searches the merge is exact.
    const std::vector<RecordPermutation> group =
        RecordPosePermutations(BenchParams());
    const size_t pose_count = std::max<size_t>(1, group.size());
    // radish's plain rows measured again, labelled `label`.
    auto radish_rows = [&](absl::string_view label) {
      std::vector<CurvePoint> out;
      for (size_t i = 0; i < radish_settings.size(); ++i) {
        const auto& [options_i, lend] = radish_settings[i];
        index::SpareThreads::SetLending(lend);
        const Figures f = Measure(queries, &truth, threads, 1.0,
                                  [&](const index::Descriptor& q) {
                                    return Ids(idx->Search(q, options_i));
                                  });
        index::SpareThreads::SetLending(true);
        out.push_back({radish_curve[i].setting, f});
        std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n",
                    absl::StrCat(label, ": ", radish_curve[i].setting).c_str(),
                    f.recall, f.p50_ms, f.p99_ms, f.qps);
      }
      return out;
    };
    for (int faiss_m : *ms) {
      for (int ef_construction : *efcs) {
        FaissIndexFigures fig;
        fig.m = faiss_m;
        fig.ef_construction = ef_construction;
        malloc_trim(0);
        const int64_t frss0 = ResidentBytes();
        const auto t_faiss = Clock::now();
        faiss::IndexHNSWFlat hnsw(static_cast<int>(dim), faiss_m,
                                  faiss::METRIC_L1);
        hnsw.hnsw.efConstruction = ef_construction;
        omp_set_num_threads(
            static_cast<int>(std::thread::hardware_concurrency()));
        constexpr int64_t kBatch = 50000;
        std::vector<float> buf;
        for (int64_t b = 0; b < n; b += kBatch) {
          const int64_t cnt = std::min(kBatch, n - b);
          buf.resize(cnt * dim);
          for (int64_t i = 0; i < cnt; ++i) {
            scaled(item(b + i), buf.data() + i * dim);
          }
          hnsw.add(cnt, buf.data());
        }
        buf.clear();
        buf.shrink_to_fit();
        fig.build_s = Seconds(t_faiss);
        fig.bytes_per_descriptor = double(ResidentBytes() - frss0) / n;
        fig.radish_before = radish_rows("radish before");
        for (int ef : *efs) {
          // Set on the index: the searches below only read it.
          hnsw.hnsw.efSearch = ef;
          const Figures f = Measure(
              queries, &truth, threads, 1.0, [&](const index::Descriptor& q) {
                omp_set_num_threads(1);  // one thread per searcher
                std::vector<float> base(dim), posed(pose_count * dim);
                scaled(q, base.data());
                for (size_t p = 0; p < pose_count; ++p) {
                  for (size_t j = 0; j < dim; ++j) {
                    posed[p * dim + j] =
                        group.empty() ? base[j] : base[group[p][j]];
                  }
                }
                std::vector<float> dist(pose_count * k);
                std::vector<faiss::Index::idx_t> labels(pose_count * k);
                hnsw.search(static_cast<faiss::Index::idx_t>(pose_count),
                            posed.data(), k, dist.data(), labels.data());
                return MergedByMinimum(dist, labels, k);
              });
          fig.rows.push_back({ef, f});
          std::printf("%-44s %8.4f %8.3f %8.3f %9.1f\n",
                      absl::StrFormat("faiss-hnsw M=%d efC=%d efSearch=%d",
                                      faiss_m, ef_construction, ef)
                          .c_str(),
                      f.recall, f.p50_ms, f.p99_ms, f.qps);
        }
        std::printf(
            "faiss M=%d efC=%d: build %.1f s, resident %.0f B per "
            "descriptor\n",
            faiss_m, ef_construction, fig.build_s, fig.bytes_per_descriptor);
        fig.radish_after = radish_rows("radish after");
        // Either side: the slower of the two measurements of each row.
        fig.radish_paired = fig.radish_after;
        for (size_t i = 0; i < fig.radish_paired.size(); ++i) {
          if (fig.radish_before[i].f.qps < fig.radish_paired[i].f.qps) {
            fig.radish_paired[i] = fig.radish_before[i];
          }
        }
        faiss_indexes.push_back(std::move(fig));
      }
    }
  }
#endif
  // radish against the best FAISS setting at each recall target.
  std::vector<std::string> versus_json;
  const std::vector<CurvePoint> faiss_curve = FaissCurve(faiss_indexes);
  for (double target : {0.95, 0.99}) {
    const std::optional<CurvePoint> ours = Fastest(radish_curve, target);
    const std::optional<CurvePoint> theirs = Fastest(faiss_curve, target);
    if (faiss_ran) {
      std::printf("at recall >= %.2f: %s\n", target,
                  Versus(ours, theirs).c_str());
    }
    versus_json.push_back(absl::StrFormat(
        "{\"recall_at_least\": %.2f, \"radish\": %s, \"faiss\": %s}", target,
        FastestJson(ours), FastestJson(theirs)));
  }
  // Each FAISS index against radish's rows measured right after it.
  std::vector<std::string> paired_json;
  for (const FaissIndexFigures& x : faiss_indexes) {
    const std::vector<CurvePoint> theirs_curve = FaissCurve({x});
    for (double target : {0.95, 0.99}) {
      const std::optional<CurvePoint> ours = Fastest(x.radish_paired, target);
      const std::optional<CurvePoint> theirs = Fastest(theirs_curve, target);
      std::printf("paired, M=%d efC=%d, recall >= %.2f: %s\n", x.m,
                  x.ef_construction, target, Versus(ours, theirs).c_str());
      paired_json.push_back(absl::StrFormat(
          "{\"m\": %d, \"ef_construction\": %d, \"recall_at_least\": %.2f, "
          "\"radish\": %s, \"faiss\": %s}",
          x.m, x.ef_construction, target, FastestJson(ours),
          FastestJson(theirs)));
    }
  }
  if (!store_dir.empty()) {
    idx.reset();
    fs::remove_all(store_dir);
  }
  idx.reset();

  // Contextual results of another index against the main one's: the share
  // of the main top k it returns.
  auto overlap_with_main = [&](Index& other) -> absl::StatusOr<double> {
    double hits = 0;
    for (size_t i = 0; i < queries.size(); ++i) {
      absl::StatusOr<std::vector<index::SearchResult>> r =
          other.Search(queries[i], cs);
      if (!r.ok()) return r.status();
      std::set<std::string> want(main_ctx_ids[i].begin(),
                                 main_ctx_ids[i].end());
      for (const index::SearchResult& x : *r) hits += want.count(x.id);
    }
    return hits / std::max<double>(1, double(queries.size()) * k);
  };
  auto fail = [](const absl::Status& s) {
    std::fprintf(stderr, "index_bench: %s\n", s.ToString().c_str());
    return 1;
  };
  const std::string side_dir = store_dir.empty() ? "" : store_dir + "-side";
  std::vector<std::string> reference_json;
  for (absl::string_view ref : absl::StrSplit(
           absl::GetFlag(FLAGS_context_reference), ',', absl::SkipEmpty())) {
    if (main_ctx_ids.empty()) break;
    index::IndexOptions ro = options;
    const std::vector<std::string> parts = absl::StrSplit(ref, ':');
    if (parts.size() != 2 || !absl::SimpleAtoi(parts[0], &ro.context_checks) ||
        !absl::SimpleAtoi(parts[1], &ro.context_candidate_factor) ||
        ro.context_checks < 0 || ro.context_candidate_factor <= 0) {
      std::fprintf(stderr, "bad --context_reference '%s' (want checks:cf)\n",
                   std::string(ref).c_str());
      return 2;
    }
    auto filled = fill_store(n, side_dir);
    if (!filled.ok()) return fail(filled.status());
    auto other = Index::Create(*std::move(filled), ro);
    if (!other.ok()) return fail(other.status());
    const auto t_ref = Clock::now();
    if (auto first = (*other)->Search(queries.front(), cs); !first.ok()) {
      return fail(first.status());
    }
    const double ref_s = Seconds(t_ref);
    absl::StatusOr<double> overlap = overlap_with_main(**other);
    if (!overlap.ok()) return fail(overlap.status());
    std::printf(
        "radii with checks %d, cf %d over %lld items: %.2f s; contextual top "
        "%d against the main index's: overlap %.4f\n",
        ro.context_checks, ro.context_candidate_factor,
        static_cast<long long>(n), ref_s, k, *overlap);
    reference_json.push_back(absl::StrFormat(
        "{\"checks\": %d, \"candidate_factor\": %d, \"radii_s\": %.3f, "
        "\"overlap_at_k\": %.4f}",
        ro.context_checks, ro.context_candidate_factor, ref_s, *overlap));
    other->reset();
    if (!side_dir.empty()) fs::remove_all(side_dir);
  }
  std::string updates_json = "null";
  if (context_updates > 0 && context_updates < n && !main_ctx_ids.empty()) {
    // Radii kept current in the background, as the service runs.
    index::IndexOptions uo = options;
    uo.backend.background_rebuild = true;
    uo.context_sync_max_items = 0;
    auto filled = fill_store(n - context_updates, side_dir);
    if (!filled.ok()) return fail(filled.status());
    auto other = Index::Create(*std::move(filled), uo);
    if (!other.ok()) return fail(other.status());
    index::IndexTesting::WaitForPrefilter(**other);
    const auto t_whole = Clock::now();
    if (auto first = (*other)->Search(queries.front(), cs); !first.ok()) {
      return fail(first.status());
    }
    index::IndexTesting::WaitForContext(**other);
    const double whole_s = Seconds(t_whole);
    const int batch_size =
        std::max(1, absl::GetFlag(FLAGS_context_update_batch));
    const auto t_updates = Clock::now();
    for (int64_t b = n - context_updates; b < n; b += batch_size) {
      std::vector<index::DescriptorRecord> batch;
      for (int64_t j = b; j < std::min<int64_t>(n, b + batch_size); ++j) {
        batch.push_back({IdOf(j), item(j), ""});
      }
      if (absl::Status s = (*other)->Upsert(std::move(batch)); !s.ok()) {
        return fail(s);
      }
    }
    const double insert_s = Seconds(t_updates);
    index::IndexTesting::WaitForContext(**other);
    const double updates_s = Seconds(t_updates);
    const index::IndexStats us = (*other)->Stats();
    index::IndexTesting::WaitForPrefilter(**other);
    absl::StatusOr<double> overlap = overlap_with_main(**other);
    if (!overlap.ok()) return fail(overlap.status());
    std::printf(
        "updated radii: %lld items whole in %.2f s, then %lld inserted in "
        "batches of %d (%.2f s to insert, %.2f s until the radii reflect "
        "them: %.0f items/s; %llu whole recomputations, normalisers %s); "
        "contextual top %d against the main index's (radii whole over all "
        "%lld): overlap %.4f\n",
        static_cast<long long>(n - context_updates), whole_s,
        static_cast<long long>(context_updates), batch_size, insert_s,
        updates_s, context_updates / updates_s,
        static_cast<unsigned long long>(us.context_recomputations),
        us.context_normalisers_differ ? "changed" : "unchanged", k,
        static_cast<long long>(n), *overlap);
    updates_json = absl::StrFormat(
        "{\"items\": %lld, \"batch\": %d, \"whole_s\": %.3f, "
        "\"insert_s\": %.3f, \"reflected_s\": %.3f, "
        "\"items_per_s\": %.1f, \"recomputations\": %llu, "
        "\"overlap_at_k\": %.4f}",
        static_cast<long long>(context_updates), batch_size, whole_s, insert_s,
        updates_s, context_updates / updates_s,
        static_cast<unsigned long long>(us.context_recomputations), *overlap);
    other->reset();
    if (!side_dir.empty()) fs::remove_all(side_dir);
  }

  // How much of the searches a lent spare thread took (SpareThreads::Lease):
  // the latency figures of one search at a time use both cores.
  std::printf("halves handed to a lent spare thread: %zu\n",
              index::SpareThreads::split_handed());
  if (absl::GetFlag(FLAGS_json)) {
    const std::string faiss_json = absl::StrFormat(
        "{\"ivf_l1\": \"%s\", \"indexes\": [%s]}", faiss_ivf_l1,
        absl::StrJoin(
            faiss_indexes, ", ",
            [](std::string* out, const FaissIndexFigures& x) {
              absl::StrAppendFormat(
                  out,
                  "{\"m\": %d, \"ef_construction\": %d, \"build_s\": %.2f, "
                  "\"bytes_per_descriptor\": %.1f, \"rows\": [%s]}",
                  x.m, x.ef_construction, x.build_s, x.bytes_per_descriptor,
                  absl::StrJoin(
                      x.rows, ", ",
                      [](std::string* o, const FaissIndexFigures::Row& r) {
                        absl::StrAppendFormat(
                            o,
                            "{\"ef_search\": %d, \"recall_at_k\": "
                            "%.4f, \"p50_ms\": %.4f, \"p99_ms\": "
                            "%.4f, \"qps\": %.1f}",
                            r.ef_search, r.f.recall, r.f.p50_ms, r.f.p99_ms,
                            r.f.qps);
                      }));
            }));
    const std::string curve_json = absl::StrJoin(
        radish_curve, ", ", [](std::string* out, const CurvePoint& c) {
          absl::StrAppendFormat(
              out,
              "{\"setting\": \"%s\", \"recall_at_k\": %.4f, \"p50_ms\": "
              "%.4f, \"p99_ms\": %.4f, \"qps\": %.1f}",
              c.setting, c.f.recall, c.f.p50_ms, c.f.p99_ms, c.f.qps);
        });
    absl::PrintF(
        "{\"n\": %lld, \"dim\": %d, \"profile\": \"%s\", "
        "\"weight_local\": %.3f, \"context_k\": %d, \"k\": %d, "
        "\"queries\": %d, \"threads\": %d, "
        "\"prefilter\": \"%s\", \"candidate_factor\": %d, \"checks\": %d, "
        "\"store\": \"%s\", \"huge_pages\": %s, \"huge_page_bytes\": %lld, "
        "\"lent_halves\": %zu, \"recall_at_k\": %.4f, "
        "\"p50_ms\": %.4f, "
        "\"p99_ms\": %.4f, \"qps\": %.1f, \"exact_p50_ms\": %.4f, "
        "\"exact_p99_ms\": %.4f, \"exact_qps\": %.2f, \"speedup_vs_exact\": "
        "%.2f, \"build_s\": %.2f, \"prefilter_build_s\": %.2f, "
        "\"bytes_per_descriptor\": %.1f, \"store_bytes_per_descriptor\": %.1f, "
        "\"total_bytes_per_descriptor\": %.1f, \"raw_bytes_per_descriptor\": "
        "%.0f, \"faiss\": %s, \"radish_curve\": [%s], "
        "\"versus_faiss\": [%s], \"versus_faiss_paired\": [%s], "
        "\"sweep\": [%s], \"context\": %s, "
        "\"context_reference\": [%s], \"context_updates\": %s, "
        "\"filters\": [%s], "
        "\"machine\": {\"cpu\": \"%s\", \"cores\": %u}}\n",
        static_cast<long long>(n), static_cast<int>(dim),
        absl::GetFlag(FLAGS_profile), ranking.weight_local, ranking.context_k,
        k, nq, threads, stats.backend.prefilter, plain_effort.candidate_factor,
        plain_effort.checks, store_kind,
        index::HugePageAdvice() ? "true" : "false",
        static_cast<long long>(huge_page_bytes),
        index::SpareThreads::split_handed(), pf.recall, pf.p50_ms, pf.p99_ms,
        pf.qps, ex.p50_ms, ex.p99_ms, ex.qps, ex.p50_ms / pf.p50_ms, build_s,
        stats.backend.last_build_seconds, index_bpd, store_bpd,
        index_bpd + store_bpd, raw_bpd, faiss_json, curve_json,
        absl::StrJoin(versus_json, ", "), absl::StrJoin(paired_json, ", "),
        absl::StrJoin(sweep_json, ", "), context_json,
        absl::StrJoin(reference_json, ", "), updates_json,
        absl::StrJoin(filter_json, ", "), CpuModel(),
        std::thread::hardware_concurrency());
  } else if (!faiss_ran) {
    std::printf("(FAISS comparison not run)\n");
  }
  return 0;
}

}  // namespace
}  // namespace radish

int main(int argc, char** argv) {
  // As radish-index does, so that the searcher threads measure what it serves.
  radish::index::UseOneMallocArena();
  absl::SetProgramUsageMessage(
      "Benchmarks the index: pre-filtered search, exact scan, FAISS HNSW.\n"
      "Example: index_bench --n 100000 --threads 2 --json");
  absl::ParseCommandLine(argc, argv);
  radish::index::SetHugePageAdvice(absl::GetFlag(FLAGS_huge_pages));
  return radish::Run();
}
