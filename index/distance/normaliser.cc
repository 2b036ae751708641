#include "index/distance/normaliser.h"

#include <algorithm>
#include <cstring>

#include "absl/strings/str_cat.h"
#include "absl/strings/string_view.h"

namespace radish::index {
namespace {

constexpr absl::string_view kMaximaMagic = "RDNM1";
constexpr absl::string_view kAnchorsMagic = "RDNA1";

template <typename T>
void Put(std::string* out, const T& v) {
  out->append(reinterpret_cast<const char*>(&v), sizeof(T));
}
template <typename T>
bool Take(absl::string_view* in, T* v) {
  if (in->size() < sizeof(T)) return false;
  std::memcpy(v, in->data(), sizeof(T));
  in->remove_prefix(sizeof(T));
  return true;
}

}  // namespace

GlobalNormaliser::GlobalNormaliser(const GlobalNormaliserOptions& options,
                                   size_t g_size, size_t l_size,
                                   DistanceMetric metric)
    : options_(options), g_size_(g_size), l_size_(l_size), metric_(metric) {}

namespace {

double DistanceUnder(DistanceMetric metric, const float* a, const float* b,
                     size_t n) {
  return metric == DistanceMetric::kL2 ? L2Norm(a, b, n) : MeanL1(a, b, n);
}

}  // namespace

double GlobalNormaliser::BuildChain(const RowSet& rows, size_t offset,
                                    size_t len,
                                    std::vector<Anchor>* chain) const {
  chain->clear();
  const size_t n = rows.size();
  if (n == 0) return 0;
  size_t cur = 0;
  for (size_t j = 1; j < n; ++j) {
    if (rows.id(j) < rows.id(cur)) cur = j;
  }
  double best_all = 0;
  std::vector<size_t> picked;
  std::vector<float> scratch(g_size_ + l_size_);
  for (int k = 0; k < std::max(1, options_.anchors); ++k) {
    picked.push_back(cur);
    chain->push_back(
        {std::string(rows.id(cur)), RowCopy(rows, cur, g_size_ + l_size_)});
    const float* a = chain->back().row.data() + offset;
    double best = -1;
    size_t arg = cur;
    for (size_t j = 0; j < n; ++j) {
      const double d =
          DistanceUnder(metric_, a, rows.row(j, scratch.data()) + offset, len);
      if (d > best || (d == best && rows.id(j) < rows.id(arg))) {
        best = d;
        arg = j;
      }
    }
    best_all = std::max(best_all, best);
    // Returning to an earlier anchor: further steps would repeat the chain.
    if (std::find(picked.begin(), picked.end(), arg) != picked.end()) break;
    cur = arg;
  }
  return best_all;
}

void GlobalNormaliser::Recompute(const RowSet& rows) {
  const size_t n = rows.size();
  stale_ = false;
  m_g_ = m_l_ = 0;
  anchors_g_.clear();
  anchors_l_.clear();
  ++anchors_generation_;
  if (n <= options_.exact_limit) {
    approximate_ = false;
    std::vector<float> scratch_i(g_size_ + l_size_),
        scratch_j(scratch_i.size());
    for (size_t i = 0; i < n; ++i) {
      const float* a = rows.row(i, scratch_i.data());
      for (size_t j = i + 1; j < n; ++j) {
        ComponentDistances d = RowDistances(a, rows.row(j, scratch_j.data()),
                                            g_size_, l_size_, metric_);
        m_g_ = std::max(m_g_, d.d_g);
        m_l_ = std::max(m_l_, d.d_l);
      }
    }
    return;
  }
  approximate_ = true;
  chains_built_at_ = n;
  m_g_ = BuildChain(rows, 0, g_size_, &anchors_g_);
  m_l_ = BuildChain(rows, g_size_, l_size_, &anchors_l_);
}

void GlobalNormaliser::Add(const RowSet& existing, const RowSet& added) {
  if (added.size() == 0) return;
  const size_t total = existing.size() + added.size();
  if ((!approximate_ && total > options_.exact_limit) ||
      (approximate_ && total >= 2 * chains_built_at_)) {
    // Switching modes, or the set doubled: anchors over the union. Earlier
    // maxima are distances between rows seen (or, when stale, upper bounds),
    // so keeping them keeps both sides of the bound.
    const double old_g = m_g_, old_l = m_l_;
    const bool stale = stale_;
    Recompute(ConcatRowSet(existing, added));
    m_g_ = std::max(m_g_, old_g);
    m_l_ = std::max(m_l_, old_l);
    stale_ = stale;
    return;
  }
  std::vector<float> scratch_x(g_size_ + l_size_), scratch_y(scratch_x.size());
  for (size_t i = 0; i < added.size(); ++i) {
    const float* x = added.row(i, scratch_x.data());
    if (approximate_) {
      for (const Anchor& a : anchors_g_) {
        m_g_ = std::max(m_g_, DistanceUnder(metric_, a.row.data(), x, g_size_));
      }
      for (const Anchor& a : anchors_l_) {
        m_l_ = std::max(m_l_, DistanceUnder(metric_, a.row.data() + g_size_,
                                            x + g_size_, l_size_));
      }
      continue;
    }
    auto against = [&](const float* y) {
      ComponentDistances d = RowDistances(x, y, g_size_, l_size_, metric_);
      m_g_ = std::max(m_g_, d.d_g);
      m_l_ = std::max(m_l_, d.d_l);
    };
    for (size_t j = 0; j < existing.size(); ++j) {
      against(existing.row(j, scratch_y.data()));
    }
    for (size_t j = i + 1; j < added.size(); ++j) {
      against(added.row(j, scratch_y.data()));
    }
  }
}

std::string GlobalNormaliser::EncodeMaxima() const {
  std::string out(kMaximaMagic);
  Put<uint8_t>(&out, approximate_ ? 1 : 0);
  Put<uint8_t>(&out, stale_ ? 1 : 0);
  Put(&out, m_g_);
  Put(&out, m_l_);
  Put(&out, chains_built_at_);
  return out;
}

std::string GlobalNormaliser::EncodeAnchors() const {
  std::string out(kAnchorsMagic);
  for (const auto* chain : {&anchors_g_, &anchors_l_}) {
    Put<uint32_t>(&out, static_cast<uint32_t>(chain->size()));
    for (const Anchor& a : *chain) {
      Put<uint32_t>(&out, static_cast<uint32_t>(a.id.size()));
      out.append(a.id);
      out.append(reinterpret_cast<const char*>(a.row.data()),
                 a.row.size() * sizeof(float));
    }
  }
  return out;
}

absl::Status GlobalNormaliser::Decode(absl::string_view maxima,
                                      absl::string_view anchors) {
  auto bad = [](absl::string_view what) {
    return absl::DataLossError(
        absl::StrCat("stored normaliser state is damaged (", what, ")"));
  };
  if (maxima.substr(0, kMaximaMagic.size()) != kMaximaMagic)
    return bad("maxima");
  maxima.remove_prefix(kMaximaMagic.size());
  uint8_t approx, stale;
  double mg, ml;
  uint64_t built_at;
  if (!Take(&maxima, &approx) || !Take(&maxima, &stale) ||
      !Take(&maxima, &mg) || !Take(&maxima, &ml) || !Take(&maxima, &built_at) ||
      !maxima.empty()) {
    return bad("maxima");
  }
  std::vector<Anchor> chains[2];
  if (approx) {
    if (anchors.substr(0, kAnchorsMagic.size()) != kAnchorsMagic) {
      return bad("anchors");
    }
    anchors.remove_prefix(kAnchorsMagic.size());
    const size_t row_bytes = (g_size_ + l_size_) * sizeof(float);
    for (auto& chain : chains) {
      uint32_t n, len;
      if (!Take(&anchors, &n) || n > 1024) return bad("anchors");
      chain.resize(n);
      for (Anchor& a : chain) {
        if (!Take(&anchors, &len) || anchors.size() < len + row_bytes) {
          return bad("anchors");
        }
        a.id.assign(anchors.data(), len);
        anchors.remove_prefix(len);
        a.row.resize(g_size_ + l_size_);
        std::memcpy(a.row.data(), anchors.data(), row_bytes);
        anchors.remove_prefix(row_bytes);
      }
    }
  }
  approximate_ = approx != 0;
  stale_ = stale != 0;
  m_g_ = mg;
  m_l_ = ml;
  chains_built_at_ = built_at;
  anchors_g_ = std::move(chains[0]);
  anchors_l_ = std::move(chains[1]);
  return absl::OkStatus();
}

PerQueryResult PerQueryScan(const float* q, const RowSet& rows, size_t g_size,
                            size_t l_size, DistanceMetric metric) {
  PerQueryResult r;
  r.distances.resize(rows.size());
  r.normalisers = {0, 0};
  std::vector<float> scratch(g_size + l_size);
  for (size_t i = 0; i < rows.size(); ++i) {
    r.distances[i] =
        RowDistances(q, rows.row(i, scratch.data()), g_size, l_size, metric);
    r.normalisers.m_g = std::max(r.normalisers.m_g, r.distances[i].d_g);
    r.normalisers.m_l = std::max(r.normalisers.m_l, r.distances[i].d_l);
  }
  return r;
}

}  // namespace radish::index
