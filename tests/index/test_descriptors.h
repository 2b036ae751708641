// Random descriptors for the index tests: uniform, or clustered (centres
// plus noise, the shape real collections have), with radish-rd/1's sizes.
#ifndef RADISH_TESTS_INDEX_TEST_DESCRIPTORS_H_
#define RADISH_TESTS_INDEX_TEST_DESCRIPTORS_H_

#include <algorithm>
#include <random>
#include <string>
#include <vector>

#include "absl/strings/str_format.h"
#include "index/descriptor_record.h"
#include "index/distance/metric.h"

namespace radish::index::testing {

inline constexpr char kVersion[] = "radish-rd/1";
inline constexpr char kParams[] =
    "bin=30,grid=3,offset=0,width=256,align=none,views=13";
inline constexpr size_t kG = 72;
inline constexpr size_t kL = 468;

inline std::string IdOf(size_t i) { return absl::StrFormat("m%07d", i); }

class DescriptorGenerator {
 public:
  // clusters == 0: uniform; else each descriptor is a random centre plus
  // noise of scale `spread`.
  explicit DescriptorGenerator(uint64_t seed, int clusters = 0,
                               float spread = 0.05f)
      : rng_(seed), spread_(spread) {
    for (int c = 0; c < clusters; ++c) centres_.push_back(Uniform());
  }

  Descriptor Next() {
    if (centres_.empty()) return Uniform();
    Descriptor d = centres_[std::uniform_int_distribution<size_t>(
        0, centres_.size() - 1)(rng_)];
    std::normal_distribution<float> noise(0, spread_);
    for (float& v : d.g) v = std::max(0.0f, v + noise(rng_));
    for (float& v : d.l) v = std::max(0.0f, v + noise(rng_) * 0.2f);
    return d;
  }

  DescriptorRecord Record(size_t i) {
    return {IdOf(i), Next(), absl::StrFormat("meta-%d", i)};
  }

  std::vector<DescriptorRecord> Records(size_t first, size_t n) {
    std::vector<DescriptorRecord> out;
    for (size_t i = first; i < first + n; ++i) out.push_back(Record(i));
    return out;
  }

 private:
  Descriptor Uniform() {
    Descriptor d{kVersion, kParams, std::vector<float>(kG),
                 std::vector<float>(kL)};
    std::uniform_real_distribution<float> u01(0, 1);
    for (float& v : d.g) v = u01(rng_);
    // Zernike magnitudes are small and skewed.
    for (float& v : d.l) v = 0.2f * u01(rng_) * u01(rng_);
    return d;
  }

  std::mt19937_64 rng_;
  float spread_;
  std::vector<Descriptor> centres_;
};

inline std::vector<float> RowOf(const Descriptor& d) {
  std::vector<float> row(d.g);
  row.insert(row.end(), d.l.begin(), d.l.end());
  return row;
}

}  // namespace radish::index::testing

#endif  // RADISH_TESTS_INDEX_TEST_DESCRIPTORS_H_
