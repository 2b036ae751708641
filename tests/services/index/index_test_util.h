// Helpers shared by the index service tests: random-but-valid descriptor
// messages, an in-process server, a blocking Insert stream and a collected
// Search stream.
#ifndef RADISH_TESTS_SERVICES_INDEX_INDEX_TEST_UTIL_H_
#define RADISH_TESTS_SERVICES_INDEX_INDEX_TEST_UTIL_H_

#include <grpcpp/grpcpp.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "radish/v1/index.grpc.pb.h"
#include "services/common/descriptor_convert.h"
#include "services/extractor/descriptor/record/descriptor.h"
#include "tests/testing/loopback_server.h"

namespace radish::testing {

// A descriptor message with default parameters and uniform random values:
// 72 G values in [0, 0.1) (histogram-like) and 468 L values in [0, 1).
inline v1::Descriptor RandomDescriptor(std::mt19937& rng,
                                       const DescriptorParams& params = {}) {
  v1::Descriptor d;
  d.set_version(kDescriptorVersion);
  ParamsToProto(params, d.mutable_params());
  std::uniform_real_distribution<float> g(0.0f, 0.1f), l(0.0f, 1.0f);
  for (int i = 0; i < params.global_size(); ++i) d.add_global(g(rng));
  for (int i = 0; i < params.local_size(); ++i) d.add_local(l(rng));
  return d;
}

// A descriptor of another identity than RandomDescriptor's defaults (grid 4
// for 3) with the same vector sizes: what an index of the defaults refuses
// with IDENTITY_MISMATCH.
inline v1::Descriptor OtherParamsDescriptor(std::mt19937& rng) {
  DescriptorParams other;
  other.grid = 4;
  return RandomDescriptor(rng, other);
}

inline v1::InsertRequest InsertOf(const std::string& id,
                                  const v1::Descriptor& d,
                                  bool upsert = false) {
  v1::InsertRequest r;
  r.set_id(id);
  *r.mutable_record() = d;
  r.set_upsert(upsert);
  return r;
}

// Bit-for-bit equality of two float sequences (NaN-safe, -0 != +0).
template <typename A, typename B>
bool SameBits(const A& a, const B& b) {
  if (a.size() != b.size()) return false;
  for (int i = 0; i < static_cast<int>(a.size()); ++i) {
    if (std::memcmp(&a[i], &b[i], sizeof(float)) != 0) return false;
  }
  return true;
}

// Streams `requests` on one Insert call (a writer thread, so server
// backpressure cannot deadlock the test) and collects the responses.
inline grpc::Status InsertStream(v1::Index::Stub* stub,
                                 const std::vector<v1::InsertRequest>& requests,
                                 std::vector<v1::InsertResponse>* responses) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto stream = stub->Insert(&ctx);
  std::thread writer([&] {
    for (const v1::InsertRequest& r : requests) {
      if (!stream->Write(r)) break;
    }
    stream->WritesDone();
  });
  v1::InsertResponse response;
  while (stream->Read(&response)) responses->push_back(response);
  writer.join();
  return stream->Finish();
}

inline grpc::Status SearchStream(v1::Index::Stub* stub,
                                 const v1::SearchRequest& request,
                                 std::vector<v1::SearchResponse>* messages) {
  grpc::ClientContext ctx;
  ctx.set_deadline(std::chrono::system_clock::now() + std::chrono::seconds(60));
  auto reader = stub->Search(&ctx, request);
  v1::SearchResponse m;
  while (reader->Read(&m)) messages->push_back(m);
  return reader->Finish();
}

}  // namespace radish::testing

#endif  // RADISH_TESTS_SERVICES_INDEX_INDEX_TEST_UTIL_H_
