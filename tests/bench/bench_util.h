// Helpers every benchmark shares: percentiles and the machine's description.
#ifndef RADISH_TESTS_BENCH_BENCH_UTIL_H_
#define RADISH_TESTS_BENCH_BENCH_UTIL_H_

#include <string>
#include <vector>

namespace radish::bench {

// Linear interpolation between closest ranks; 0 for an empty vector.
double Percentile(std::vector<double> values, double q);

// /proc/cpuinfo's "model name", or "unknown".
std::string CpuModel();

}  // namespace radish::bench

#endif  // RADISH_TESTS_BENCH_BENCH_UTIL_H_
