// The index service through its real gRPC path, in process, on a free
// loopback port, over a real data directory.
#include "services/index/index_service.h"

#include <grpcpp/grpcpp.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <random>
#include <set>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "tests/services/index/index_test_util.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using testing::InsertOf;
using testing::RandomDescriptor;

constexpr int kMaxK = 1000;

class IndexServiceTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = std::filesystem::path(::testing::TempDir()) /
           (std::string("index_service_") + info->name());
    std::filesystem::remove_all(dir_);
    index::IndexOptions options;
    options.max_k = kMaxK;
    auto index = index::Index::Open(dir_.string(), options);
    ASSERT_TRUE(index.ok()) << index.status();
    index_ = *std::move(index);
    StartService();
  }

  // A service over index_ (a new one replaces the old), serving stub_.
  void StartService() {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    if (service_) service_->Shutdown();
    IndexServiceOptions service_options;
    service_options.data_dir = dir_.string();
    service_options.max_k = kMaxK;
    service_options.workers = 2;
    service_ = std::make_unique<IndexService>(index_.get(), service_options);
    grpc::ServerBuilder builder;
    int port = 0;
    builder.AddListeningPort("127.0.0.1:0", grpc::InsecureServerCredentials(),
                             &port);
    builder.RegisterService(service_.get());
    server_ = builder.BuildAndStart();
    ASSERT_NE(server_, nullptr);
    ASSERT_GT(port, 0);
    stub_ = v1::Index::NewStub(grpc::CreateChannel(
        absl::StrCat("127.0.0.1:", port), grpc::InsecureChannelCredentials()));
  }

  void TearDown() override {
    if (server_) server_->Shutdown(std::chrono::system_clock::now());
    if (service_) service_->Shutdown();
    server_.reset();
    service_.reset();
    index_.reset();
    std::filesystem::remove_all(dir_);
  }

  // Inserts n random items "m0".."m{n-1}"; expects every ack OK, in order.
  std::map<std::string, v1::Descriptor> InsertRandom(int n, uint32_t seed) {
    std::mt19937 rng(seed);
    std::vector<v1::InsertRequest> requests;
    std::map<std::string, v1::Descriptor> items;
    for (int i = 0; i < n; ++i) {
      const std::string id = absl::StrCat("m", i);
      items[id] = RandomDescriptor(rng);
      requests.push_back(InsertOf(id, items[id]));
    }
    std::vector<v1::InsertResponse> responses;
    grpc::Status s = testing::InsertStream(stub_.get(), requests, &responses);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(responses.size(), requests.size());
    for (size_t i = 0; i < responses.size() && i < requests.size(); ++i) {
      EXPECT_EQ(responses[i].id(), requests[i].id());
      EXPECT_FALSE(responses[i].has_error()) << responses[i].error().message();
    }
    return items;
  }

  uint64_t Count() {
    grpc::ClientContext ctx;
    v1::StatsResponse stats;
    EXPECT_TRUE(stub_->Stats(&ctx, {}, &stats).ok());
    return stats.count();
  }

  grpc::Status Search(const v1::SearchRequest& request,
                      std::vector<v1::SearchResult>* results,
                      int* messages = nullptr) {
    std::vector<v1::SearchResponse> chunks;
    grpc::Status s = testing::SearchStream(stub_.get(), request, &chunks);
    for (const auto& c : chunks) {
      results->insert(results->end(), c.results().begin(), c.results().end());
    }
    if (messages != nullptr) *messages = static_cast<int>(chunks.size());
    return s;
  }

  std::filesystem::path dir_;
  std::unique_ptr<index::Index> index_;
  std::unique_ptr<IndexService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::Index::Stub> stub_;
};

// spec §1.7 computed independently: mean absolute differences in double.
struct Pair {
  double d_g, d_l;
};
Pair Distances(const v1::Descriptor& a, const v1::Descriptor& b) {
  double g = 0, l = 0;
  for (int i = 0; i < a.global_size(); ++i) {
    g += std::abs(double{a.global(i)} - b.global(i));
  }
  for (int i = 0; i < a.local_size(); ++i) {
    l += std::abs(double{a.local(i)} - b.local(i));
  }
  return {g / a.global_size(), l / a.local_size()};
}

struct Ranked {
  std::string id;
  double d;
};

// Brute force: every stored item scored against q under `component` and
// `normalisation`, ascending, ties by id.
std::vector<Ranked> BruteForce(
    const std::map<std::string, v1::Descriptor>& items, const v1::Descriptor& q,
    v1::Component component, v1::Normalisation normalisation) {
  double m_g = 0, m_l = 0;
  if (normalisation == v1::NORMALISATION_PER_QUERY) {
    for (const auto& [id, d] : items) {
      Pair p = Distances(q, d);
      m_g = std::max(m_g, p.d_g);
      m_l = std::max(m_l, p.d_l);
    }
  } else {
    for (auto a = items.begin(); a != items.end(); ++a) {
      for (auto b = std::next(a); b != items.end(); ++b) {
        Pair p = Distances(a->second, b->second);
        m_g = std::max(m_g, p.d_g);
        m_l = std::max(m_l, p.d_l);
      }
    }
  }
  std::vector<Ranked> out;
  for (const auto& [id, d] : items) {
    Pair p = Distances(q, d);
    double score = p.d_g / m_g + p.d_l / m_l;
    if (component == v1::COMPONENT_GLOBAL) score = p.d_g;
    if (component == v1::COMPONENT_LOCAL) score = p.d_l;
    out.push_back({id, score});
  }
  std::sort(out.begin(), out.end(), [](const Ranked& a, const Ranked& b) {
    return a.d != b.d ? a.d < b.d : a.id < b.id;
  });
  return out;
}

TEST_F(IndexServiceTest, AcknowledgesEveryItemInOrder) {
  InsertRandom(300, 1);
  EXPECT_EQ(Count(), 300u);
  // Group commit: never more groups than items.
  EXPECT_LE(service_->committer().groups_committed(), 300u);
  EXPECT_GE(service_->committer().groups_committed(), 1u);
}

TEST_F(IndexServiceTest, ExactSearchEqualsBruteForce) {
  const auto items = InsertRandom(200, 2);
  std::mt19937 rng(99);
  const v1::Descriptor q = RandomDescriptor(rng);
  for (v1::Component component :
       {v1::COMPONENT_HYBRID, v1::COMPONENT_GLOBAL, v1::COMPONENT_LOCAL}) {
    for (v1::Normalisation normalisation :
         {v1::NORMALISATION_GLOBAL, v1::NORMALISATION_PER_QUERY}) {
      SCOPED_TRACE(v1::Component_Name(component) + " " +
                   v1::Normalisation_Name(normalisation));
      const std::vector<Ranked> want =
          BruteForce(items, q, component, normalisation);
      v1::SearchRequest request;
      *request.mutable_record() = q;
      request.set_k(50);
      request.set_exact(true);
      request.set_component(component);
      request.set_normalisation(normalisation);
      std::vector<v1::SearchResult> got;
      grpc::Status s = Search(request, &got);
      ASSERT_TRUE(s.ok()) << s.error_message();
      ASSERT_EQ(got.size(), 50u);
      for (size_t i = 0; i < got.size(); ++i) {
        EXPECT_EQ(got[i].id(), want[i].id) << "rank " << i + 1;
        EXPECT_EQ(got[i].rank(), i + 1);
        EXPECT_NEAR(got[i].distance(), want[i].d, 1e-5 * want[i].d + 1e-9);
        Pair p = Distances(q, items.at(got[i].id()));
        EXPECT_NEAR(got[i].d_global(), p.d_g, 1e-6);
        EXPECT_NEAR(got[i].d_local(), p.d_l, 1e-6);
      }
    }
  }
}

TEST_F(IndexServiceTest, SearchByIdRanksItselfFirstAtDistanceZero) {
  InsertRandom(100, 3);
  for (const std::string id : {"m0", "m42", "m99"}) {
    v1::SearchRequest request;
    request.set_id(id);
    request.set_k(5);
    std::vector<v1::SearchResult> got;
    grpc::Status s = Search(request, &got);
    ASSERT_TRUE(s.ok()) << s.error_message();
    ASSERT_EQ(got.size(), 5u);
    EXPECT_EQ(got[0].id(), id);
    EXPECT_EQ(got[0].distance(), 0.0);
    EXPECT_EQ(got[0].d_global(), 0.0);
    EXPECT_EQ(got[0].d_local(), 0.0);
    EXPECT_GT(got[1].distance(), 0.0);
  }
}

TEST_F(IndexServiceTest, LargeKStreamsInRankOrderOverSeveralMessages) {
  InsertRandom(700, 4);
  v1::SearchRequest request;
  request.set_id("m7");
  request.set_k(kMaxK);  // more than stored: every item, once
  std::vector<v1::SearchResult> got;
  int messages = 0;
  grpc::Status s = Search(request, &got, &messages);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(got.size(), 700u);
  EXPECT_EQ(messages, 3);  // 256 + 256 + 188
  std::set<std::string> ids;
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].rank(), i + 1);
    if (i > 0) {
      EXPECT_LE(got[i - 1].distance(), got[i].distance());
    }
    ids.insert(got[i].id());
  }
  EXPECT_EQ(ids.size(), 700u);
}

// A client that leaves in the middle of a long result stream ends its call
// with CANCELLED (or, if the last message was already in flight, OK), and the
// server keeps answering others.
TEST_F(IndexServiceTest, CancellingASearchMidStreamLeavesTheServerServing) {
  InsertRandom(700, 9);
  for (int round = 0; round < 5; ++round) {
    grpc::ClientContext ctx;
    v1::SearchRequest request;
    request.set_id("m1");
    request.set_k(kMaxK);
    auto reader = stub_->Search(&ctx, request);
    v1::SearchResponse first;
    ASSERT_TRUE(reader->Read(&first));
    EXPECT_EQ(first.results_size(), 256);
    ctx.TryCancel();
    v1::SearchResponse rest;
    int more = 0;
    while (reader->Read(&rest)) ++more;
    EXPECT_LE(more, 2);  // never more than the two messages left
    const grpc::Status s = reader->Finish();
    EXPECT_TRUE(s.error_code() == grpc::StatusCode::CANCELLED || s.ok())
        << s.error_message();
  }
  // An expired deadline is refused before any work.
  {
    grpc::ClientContext ctx;
    ctx.set_deadline(std::chrono::system_clock::now() -
                     std::chrono::milliseconds(1));
    v1::SearchRequest request;
    request.set_id("m1");
    request.set_k(10);
    auto reader = stub_->Search(&ctx, request);
    v1::SearchResponse r;
    EXPECT_FALSE(reader->Read(&r));
    EXPECT_EQ(reader->Finish().error_code(),
              grpc::StatusCode::DEADLINE_EXCEEDED);
  }
  EXPECT_EQ(Count(), 700u);
  v1::SearchRequest request;
  request.set_id("m2");
  request.set_k(10);
  std::vector<v1::SearchResult> got;
  int messages = 0;
  ASSERT_TRUE(Search(request, &got, &messages).ok());
  EXPECT_EQ(got.size(), 10u);
  EXPECT_EQ(got[0].id(), "m2");
}

TEST_F(IndexServiceTest, GetReturnsTheExactRecord) {
  std::mt19937 rng(5);
  v1::InsertRequest request = InsertOf("chair_3", RandomDescriptor(rng));
  // Values whose bits a lossy path would change.
  request.mutable_record()->set_global(0, std::numeric_limits<float>::min());
  request.mutable_record()->set_global(1, 0.1f);
  request.mutable_record()->set_local(0, -0.0f);
  request.mutable_record()->set_local(1, std::nextafter(1.0f, 2.0f));
  request.mutable_record()->mutable_facts()->set_vertices(642);
  request.mutable_record()->mutable_facts()->set_total_area(12.5);
  request.mutable_record()
      ->mutable_facts()
      ->mutable_bounding_ball()
      ->set_radius(1.75);
  (*request.mutable_metadata())["class"] = "chair";
  (*request.mutable_metadata())["source"] = "psb/m3.off";
  std::vector<v1::InsertResponse> responses;
  ASSERT_TRUE(testing::InsertStream(stub_.get(), {request}, &responses).ok());
  ASSERT_EQ(responses.size(), 1u);
  ASSERT_FALSE(responses[0].has_error()) << responses[0].error().message();

  grpc::ClientContext ctx;
  v1::GetRequest get;
  get.set_id("chair_3");
  v1::GetResponse got;
  grpc::Status s = stub_->Get(&ctx, get, &got);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(got.id(), "chair_3");
  EXPECT_EQ(got.record().version(), "radish-rd/1");
  EXPECT_TRUE(
      testing::SameBits(got.record().global(), request.record().global()));
  EXPECT_TRUE(
      testing::SameBits(got.record().local(), request.record().local()));
  EXPECT_EQ(got.record().params().SerializeAsString(),
            request.record().params().SerializeAsString());
  EXPECT_EQ(got.record().facts().SerializeAsString(),
            request.record().facts().SerializeAsString());
  EXPECT_EQ(got.metadata().size(), 2u);
  EXPECT_EQ(got.metadata().at("class"), "chair");
  EXPECT_EQ(got.metadata().at("source"), "psb/m3.off");
}

TEST_F(IndexServiceTest, BadItemsGetTheirOwnErrorsAndChangeNothing) {
  InsertRandom(10, 6);
  ASSERT_EQ(Count(), 10u);
  grpc::ClientContext get_ctx;
  v1::GetRequest get;
  get.set_id("m3");
  v1::GetResponse m3_before;
  ASSERT_TRUE(stub_->Get(&get_ctx, get, &m3_before).ok());

  std::mt19937 rng(7);
  std::vector<v1::InsertRequest> requests;
  requests.push_back(InsertOf("good_1", RandomDescriptor(rng)));
  requests.push_back(InsertOf("", RandomDescriptor(rng)));  // empty id
  v1::InsertRequest short_g = InsertOf("short", RandomDescriptor(rng));
  short_g.mutable_record()->mutable_global()->RemoveLast();
  requests.push_back(short_g);
  v1::InsertRequest nan = InsertOf("nan", RandomDescriptor(rng));
  nan.mutable_record()->set_local(17, std::nanf(""));
  requests.push_back(nan);
  requests.push_back(InsertOf("good_1", RandomDescriptor(rng)));  // repeated
  DescriptorParams other;
  other.grid = 4;  // another identity, same vector sizes
  requests.push_back(InsertOf("other", RandomDescriptor(rng, other)));
  requests.push_back(InsertOf("m3", RandomDescriptor(rng)));  // no upsert
  v1::InsertRequest inf = InsertOf("inf", RandomDescriptor(rng));
  inf.mutable_record()->set_global(0, std::numeric_limits<float>::infinity());
  requests.push_back(inf);
  v1::InsertRequest no_record;
  no_record.set_id("no_record");
  requests.push_back(no_record);
  requests.push_back(InsertOf("good_2", RandomDescriptor(rng)));

  std::vector<v1::InsertResponse> responses;
  grpc::Status s = testing::InsertStream(stub_.get(), requests, &responses);
  ASSERT_TRUE(s.ok()) << s.error_message();
  ASSERT_EQ(responses.size(), requests.size());
  auto code = [&](size_t i) {
    EXPECT_EQ(responses[i].id(), requests[i].id());
    return responses[i].has_error() ? responses[i].error().code() : 0;
  };
  EXPECT_EQ(code(0), 0);
  EXPECT_EQ(code(1), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(responses[1].error().message(), HasSubstr("empty id"));
  EXPECT_EQ(code(2), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(responses[2].error().message(), HasSubstr("71 global"));
  EXPECT_EQ(code(3), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(responses[3].error().message(), HasSubstr("L[17]"));
  EXPECT_EQ(code(4), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(responses[4].error().message(), HasSubstr("already sent"));
  EXPECT_EQ(code(5), grpc::StatusCode::FAILED_PRECONDITION);
  // Both identities are named.
  EXPECT_THAT(responses[5].error().message(), HasSubstr("grid=4"));
  EXPECT_THAT(responses[5].error().message(), HasSubstr("grid=3"));
  EXPECT_EQ(code(6), grpc::StatusCode::ALREADY_EXISTS);
  EXPECT_THAT(responses[6].error().message(), HasSubstr("upsert"));
  EXPECT_EQ(code(7), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(code(8), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_EQ(code(9), 0);

  EXPECT_EQ(Count(), 12u);  // the two good ones only
  grpc::ClientContext ctx;
  v1::GetResponse m3_after;
  ASSERT_TRUE(stub_->Get(&ctx, get, &m3_after).ok());
  EXPECT_TRUE(
      testing::SameBits(m3_after.record().local(), m3_before.record().local()));
}

TEST_F(IndexServiceTest, UpsertReplacesAndARefusedIdMayBeRetried) {
  InsertRandom(5, 8);
  std::mt19937 rng(9);
  const v1::Descriptor replacement = RandomDescriptor(rng);
  // Refused without upsert; once that answer is in, the same stream may
  // send the id again, with upsert. (Sent before the answer, it would be a
  // duplicate on the stream.)
  {
    grpc::ClientContext ctx;
    auto stream = stub_->Insert(&ctx);
    v1::InsertResponse first, second;
    ASSERT_TRUE(stream->Write(InsertOf("m1", replacement)));
    ASSERT_TRUE(stream->Read(&first));
    EXPECT_EQ(first.error().code(), grpc::StatusCode::ALREADY_EXISTS);
    ASSERT_TRUE(stream->Write(InsertOf("m1", replacement, /*upsert=*/true)));
    ASSERT_TRUE(stream->Read(&second));
    EXPECT_FALSE(second.has_error()) << second.error().message();
    stream->WritesDone();
    EXPECT_FALSE(stream->Read(&second));
    EXPECT_TRUE(stream->Finish().ok());
  }
  grpc::ClientContext ctx;
  v1::GetRequest get;
  get.set_id("m1");
  v1::GetResponse got;
  ASSERT_TRUE(stub_->Get(&ctx, get, &got).ok());
  EXPECT_TRUE(testing::SameBits(got.record().global(), replacement.global()));
  EXPECT_EQ(Count(), 5u);
}

TEST_F(IndexServiceTest, BadSearchesGetPreciseStatuses) {
  InsertRandom(20, 10);
  std::mt19937 rng(11);
  auto status_of = [&](const v1::SearchRequest& r) {
    std::vector<v1::SearchResult> got;
    return Search(r, &got);
  };
  v1::SearchRequest base;
  base.set_k(5);
  *base.mutable_record() = RandomDescriptor(rng);

  v1::SearchRequest r = base;
  r.set_k(0);
  grpc::Status s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("1..1000"));
  r.set_k(kMaxK + 1);
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("1..1000"));
  r.set_k(4'000'000'000u);
  EXPECT_EQ(status_of(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  r = base;
  r.set_id("nobody");
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
  EXPECT_THAT(s.error_message(), HasSubstr("nobody"));

  r = base;
  r.mutable_record()->add_local(0.5f);
  EXPECT_EQ(status_of(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  r = base;
  r.mutable_record()->set_global(3, std::nanf(""));
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("G[3]"));

  r = base;
  DescriptorParams other;
  other.image_size = 128;
  *r.mutable_record() = RandomDescriptor(rng, other);
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::FAILED_PRECONDITION);
  EXPECT_THAT(s.error_message(), HasSubstr("width=128"));
  EXPECT_THAT(s.error_message(), HasSubstr("width=256"));

  r = base;
  r.clear_record();
  EXPECT_EQ(status_of(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  r = base;
  r.set_component(static_cast<v1::Component>(42));
  EXPECT_EQ(status_of(r).error_code(), grpc::StatusCode::INVALID_ARGUMENT);

  r = base;
  r.set_candidate_factor(1'000'000);
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("candidate_factor"));

  // The service still serves, and nothing changed.
  EXPECT_TRUE(status_of(base).ok());
  EXPECT_EQ(Count(), 20u);
}

TEST_F(IndexServiceTest, GetAndDeleteOfUnknownIdsAreNotFound) {
  InsertRandom(5, 12);
  {
    grpc::ClientContext ctx;
    v1::GetRequest get;
    get.set_id("ghost");
    v1::GetResponse got;
    grpc::Status s = stub_->Get(&ctx, get, &got);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_THAT(s.error_message(), HasSubstr("ghost"));
  }
  {
    grpc::ClientContext ctx;
    v1::GetResponse got;
    EXPECT_EQ(stub_->Get(&ctx, {}, &got).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  {
    // All or nothing: m1 stays because ghost is unknown.
    grpc::ClientContext ctx;
    v1::DeleteRequest del;
    del.add_ids("m1");
    del.add_ids("ghost");
    v1::DeleteResponse response;
    grpc::Status s = stub_->Delete(&ctx, del, &response);
    EXPECT_EQ(s.error_code(), grpc::StatusCode::NOT_FOUND);
    EXPECT_THAT(s.error_message(), HasSubstr("ghost"));
  }
  {
    grpc::ClientContext ctx;
    v1::DeleteResponse response;
    EXPECT_EQ(stub_->Delete(&ctx, {}, &response).error_code(),
              grpc::StatusCode::INVALID_ARGUMENT);
  }
  EXPECT_EQ(Count(), 5u);
}

TEST_F(IndexServiceTest, DeleteRemovesItemsFromGetAndSearch) {
  InsertRandom(30, 13);
  grpc::ClientContext ctx;
  v1::DeleteRequest del;
  del.add_ids("m4");
  del.add_ids("m5");
  v1::DeleteResponse response;
  grpc::Status s = stub_->Delete(&ctx, del, &response);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(response.deleted(), 2u);
  EXPECT_EQ(Count(), 28u);
  grpc::ClientContext get_ctx;
  v1::GetRequest get;
  get.set_id("m4");
  v1::GetResponse got;
  EXPECT_EQ(stub_->Get(&get_ctx, get, &got).error_code(),
            grpc::StatusCode::NOT_FOUND);
  v1::SearchRequest request;
  request.set_id("m0");
  request.set_k(100);
  std::vector<v1::SearchResult> results;
  ASSERT_TRUE(Search(request, &results).ok());
  EXPECT_EQ(results.size(), 28u);
  for (const auto& r : results) {
    EXPECT_NE(r.id(), "m4");
    EXPECT_NE(r.id(), "m5");
  }
}

TEST_F(IndexServiceTest, StatsDescribeTheIndex) {
  {
    grpc::ClientContext ctx;
    v1::StatsResponse empty;
    ASSERT_TRUE(stub_->Stats(&ctx, {}, &empty).ok());
    EXPECT_EQ(empty.count(), 0u);
    EXPECT_EQ(empty.descriptor_version(), "");
    EXPECT_EQ(empty.max_global(), 0.0);
  }
  const auto items = InsertRandom(50, 14);
  grpc::ClientContext ctx;
  v1::StatsResponse stats;
  ASSERT_TRUE(stub_->Stats(&ctx, {}, &stats).ok());
  EXPECT_EQ(stats.count(), 50u);
  EXPECT_EQ(stats.descriptor_version(), "radish-rd/1");
  EXPECT_EQ(stats.params_key(), ParamsKey(DescriptorParams{}));
  EXPECT_EQ(stats.params().grid(), 3u);
  EXPECT_EQ(stats.params().views(), 13u);
  EXPECT_EQ(stats.params().align(), v1::ALIGNMENT_NONE);
  EXPECT_EQ(stats.data_dir(), dir_.string());
  // The spec as built: pivot_bits auto resolved (8: no pose group here).
  EXPECT_EQ(stats.prefilter(),
            "flann-hc:branching=32,trees=4,leaf=100,checks=1024,walks=1,"
            "pivot_bits=8");
  EXPECT_EQ(stats.max_k(), static_cast<uint32_t>(kMaxK));
  EXPECT_GT(stats.memory_bytes(), 50u * 540 * sizeof(float));
  EXPECT_GT(stats.log_bytes(), 50u * 540 * sizeof(float));
  EXPECT_FALSE(stats.normalisers_approximate());
  // Exact below 2048 items: the largest pairwise distances.
  double m_g = 0, m_l = 0;
  for (auto a = items.begin(); a != items.end(); ++a) {
    for (auto b = std::next(a); b != items.end(); ++b) {
      Pair p = Distances(a->second, b->second);
      m_g = std::max(m_g, p.d_g);
      m_l = std::max(m_l, p.d_l);
    }
  }
  EXPECT_NEAR(stats.max_global(), m_g, 1e-6);
  EXPECT_NEAR(stats.max_local(), m_l, 1e-6);
}

TEST_F(IndexServiceTest, ConcurrentStreamsAndSearches) {
  constexpr int kStreams = 4, kPerStream = 150;
  std::atomic<int> errors{0}, contested_ok{0};
  std::atomic<bool> inserting{true};
  std::vector<std::thread> threads;
  for (int t = 0; t < kStreams; ++t) {
    threads.emplace_back([&, t] {
      std::mt19937 rng(100 + t);
      std::vector<v1::InsertRequest> requests;
      for (int i = 0; i < kPerStream; ++i) {
        requests.push_back(
            InsertOf(absl::StrCat("s", t, "_", i), RandomDescriptor(rng)));
      }
      // Every stream also races for the same id, without upsert.
      requests.push_back(InsertOf("contested", RandomDescriptor(rng)));
      std::vector<v1::InsertResponse> responses;
      if (!testing::InsertStream(stub_.get(), requests, &responses).ok() ||
          responses.size() != requests.size()) {
        ++errors;
        return;
      }
      for (int i = 0; i < kPerStream; ++i) {
        if (responses[i].has_error()) ++errors;
      }
      const v1::InsertResponse& last = responses.back();
      if (!last.has_error()) {
        ++contested_ok;
      } else if (last.error().code() != grpc::StatusCode::ALREADY_EXISTS) {
        ++errors;
      }
    });
  }
  std::thread searcher([&] {
    std::mt19937 rng(7);
    while (inserting) {
      v1::SearchRequest request;
      *request.mutable_record() = RandomDescriptor(rng);
      request.set_k(10);
      std::vector<v1::SearchResult> results;
      if (!Search(request, &results).ok()) ++errors;
    }
  });
  for (auto& t : threads) t.join();
  inserting = false;
  searcher.join();
  EXPECT_EQ(errors.load(), 0);
  EXPECT_EQ(contested_ok.load(), 1);  // the others got ALREADY_EXISTS
  EXPECT_EQ(Count(), static_cast<uint64_t>(kStreams * kPerStream + 1));
}

// Pose-tolerant search: `record` is pose 0 and `poses` add more; each item's
// distance is the minimum of its single-pose distances, and a pose equal to
// a stored item finds it at 0.
TEST_F(IndexServiceTest, MultiPoseSearchTakesTheMinimumOverPoses) {
  const auto items = InsertRandom(60, 20);
  std::mt19937 rng(21);
  const v1::Descriptor q = RandomDescriptor(rng);
  const v1::Descriptor& target = items.at("m17");
  auto by_id = [&](v1::SearchRequest request) {
    request.set_k(60);
    request.set_exact(true);
    request.set_weight_local(0.8);
    std::vector<v1::SearchResult> got;
    grpc::Status s = Search(request, &got);
    EXPECT_TRUE(s.ok()) << s.error_message();
    EXPECT_EQ(got.size(), 60u);
    std::map<std::string, v1::SearchResult> out;
    for (const auto& r : got) out[r.id()] = r;
    return std::make_pair(got, out);
  };
  v1::SearchRequest alone;
  *alone.mutable_record() = q;
  v1::SearchRequest other;
  *other.mutable_poses()->Add() = target;  // poses alone, no record
  v1::SearchRequest both;
  *both.mutable_record() = q;
  *both.mutable_poses()->Add() = target;
  const auto [alone_ranked, a] = by_id(alone);
  const auto [other_ranked, b] = by_id(other);
  const auto [both_ranked, m] = by_id(both);
  ASSERT_FALSE(both_ranked.empty());
  EXPECT_EQ(both_ranked[0].id(), "m17");
  EXPECT_EQ(both_ranked[0].distance(), 0.0);
  EXPECT_EQ(other_ranked[0].id(), "m17");
  EXPECT_GT(a.at("m17").distance(), 0.0);
  for (const auto& [id, r] : m) {
    SCOPED_TRACE(id);
    const v1::SearchResult& from_q = a.at(id);
    const v1::SearchResult& from_t = b.at(id);
    const v1::SearchResult& best =
        from_t.distance() < from_q.distance() ? from_t : from_q;
    EXPECT_EQ(r.distance(), best.distance());
    EXPECT_EQ(r.d_global(), best.d_global());
    EXPECT_EQ(r.d_local(), best.d_local());
  }
}

TEST_F(IndexServiceTest,
       ContextualSearchRanksByTheContextAndStatsCountTheRadii) {
  InsertRandom(40, 31);
  auto stats = [&] {
    grpc::ClientContext ctx;
    v1::StatsResponse st;
    EXPECT_TRUE(stub_->Stats(&ctx, {}, &st).ok());
    return st;
  };
  EXPECT_EQ(stats().context_radii(), 0u);
  v1::SearchRequest r;
  r.set_id("m5");
  r.set_k(40);
  r.set_exact(true);
  std::vector<v1::SearchResult> plain, contextual;
  ASSERT_TRUE(Search(r, &plain).ok());
  r.set_context_k(5);
  ASSERT_TRUE(Search(r, &contextual).ok());
  EXPECT_EQ(stats().context_radii(), 40u);
  EXPECT_EQ(stats().context_recomputations(), 1u);
  EXPECT_EQ(stats().context_pending_writes(), 0u);
  EXPECT_FALSE(stats().context_recomputing());
  ASSERT_EQ(contextual.size(), 40u);
  EXPECT_EQ(contextual[0].id(), "m5");
  EXPECT_EQ(contextual[0].distance(), 0.0);
  // Same items, raw d_g and d_l unchanged, distances no longer the plain d.
  std::map<std::string, v1::SearchResult> by_id;
  for (const auto& x : plain) by_id[x.id()] = x;
  bool rescaled = false;
  for (size_t i = 1; i < contextual.size(); ++i) {
    const auto& x = contextual[i];
    ASSERT_TRUE(by_id.count(x.id())) << x.id();
    EXPECT_EQ(x.d_global(), by_id[x.id()].d_global());
    EXPECT_EQ(x.d_local(), by_id[x.id()].d_local());
    EXPECT_GE(x.distance(), contextual[i - 1].distance());
    rescaled |= x.distance() != by_id[x.id()].distance();
  }
  EXPECT_TRUE(rescaled);
  r.set_component(v1::COMPONENT_LOCAL);
  grpc::Status s = Search(r, &contextual);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("context_k"));
}

TEST_F(IndexServiceTest, BadPoseSearchesGetPreciseStatuses) {
  InsertRandom(20, 22);
  std::mt19937 rng(23);
  auto status_of = [&](const v1::SearchRequest& r) {
    std::vector<v1::SearchResult> got;
    return Search(r, &got);
  };
  v1::SearchRequest r;
  r.set_k(5);
  r.set_id("m3");
  *r.add_poses() = RandomDescriptor(rng);
  grpc::Status s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("poses need a descriptor query"));

  r.Clear();
  r.set_k(5);
  *r.mutable_record() = RandomDescriptor(rng);
  *r.add_poses() = RandomDescriptor(rng);
  r.mutable_poses(0)->add_global(0.5f);
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("query pose 1"));
  // The library's checks name the same pose.
  r.mutable_poses(0)->mutable_global()->RemoveLast();
  r.mutable_poses(0)->set_global(2, std::nanf(""));
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("query pose 1"));

  r.clear_poses();
  r.set_weight_local(1.5);
  s = status_of(r);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), HasSubstr("weight_local"));
  r.set_weight_local(1.0);
  EXPECT_TRUE(status_of(r).ok());
}

// Many queries in one SearchStream: one answer per query, in request order,
// each equal to what Search gives for it alone; a refused query is an item
// error and the stream goes on.
TEST_F(IndexServiceTest, ASearchStreamAnswersEveryQueryInOrderPastBadOnes) {
  std::map<std::string, v1::Descriptor> items = InsertRandom(60, 17);
  std::vector<v1::SearchStreamRequest> requests;
  for (int i = 0; i < 24; ++i) {
    v1::SearchStreamRequest r;
    r.set_tag(absl::StrCat("q", i));
    r.mutable_query()->set_k(5);
    if (i % 3 == 0) {
      *r.mutable_query()->mutable_record() = items[absl::StrCat("m", i)];
    } else {
      r.mutable_query()->set_id(absl::StrCat("m", i));
    }
    requests.push_back(r);
  }
  requests[4].mutable_query()->set_k(0);            // bad k
  requests[11].mutable_query()->set_id("no-such");  // unknown id
  requests[17].clear_query();                       // no query at all
  grpc::ClientContext ctx;
  auto stream = stub_->SearchStream(&ctx);
  for (const auto& r : requests) ASSERT_TRUE(stream->Write(r));
  stream->WritesDone();
  std::vector<v1::SearchStreamResponse> answers;
  v1::SearchStreamResponse answer;
  while (stream->Read(&answer)) answers.push_back(answer);
  ASSERT_TRUE(stream->Finish().ok());
  ASSERT_EQ(answers.size(), requests.size());
  for (size_t i = 0; i < answers.size(); ++i) {
    const v1::SearchStreamResponse& a = answers[i];
    EXPECT_EQ(a.tag(), requests[i].tag());
    if (i == 4 || i == 17) {
      EXPECT_EQ(a.error().code(), grpc::StatusCode::INVALID_ARGUMENT) << i;
      continue;
    }
    if (i == 11) {
      EXPECT_EQ(a.error().code(), grpc::StatusCode::NOT_FOUND);
      EXPECT_THAT(a.error().message(), ::testing::HasSubstr("no-such"));
      continue;
    }
    ASSERT_FALSE(a.has_error()) << i << ": " << a.error().message();
    std::vector<v1::SearchResult> alone;
    ASSERT_TRUE(Search(requests[i].query(), &alone).ok());
    ASSERT_EQ(a.results_size(), 5);
    ASSERT_EQ(alone.size(), 5u);
    for (int r = 0; r < 5; ++r) {
      EXPECT_EQ(a.results(r).id(), alone[r].id()) << i;
      EXPECT_EQ(a.results(r).distance(), alone[r].distance()) << i;
      EXPECT_EQ(a.results(r).rank(), static_cast<uint32_t>(r + 1));
    }
    EXPECT_EQ(a.results(0).id(), absl::StrCat("m", i));
    EXPECT_EQ(a.ranking().component(), v1::COMPONENT_HYBRID);
    EXPECT_EQ(a.ranking().weight_local(), 0.5);
  }
}

// List pages through every stored item once, in id order, with or without
// the descriptors; a bad limit is refused.
TEST_F(IndexServiceTest, ListPagesThroughEveryItemInIdOrder) {
  std::map<std::string, v1::Descriptor> items = InsertRandom(45, 23);
  std::vector<std::string> seen;
  std::string after;
  int pages = 0;
  do {
    grpc::ClientContext ctx;
    v1::ListRequest request;
    request.set_after(after);
    request.set_limit(7);
    request.set_with_descriptors(pages % 2 == 0);
    v1::ListResponse page;
    ASSERT_TRUE(stub_->List(&ctx, request, &page).ok());
    ASSERT_LE(page.items_size(), 7);
    for (const v1::GetResponse& item : page.items()) {
      seen.push_back(item.id());
      const v1::Descriptor& want = items.at(item.id());
      if (pages % 2 == 0) {
        EXPECT_TRUE(testing::SameBits(item.record().global(), want.global()));
        EXPECT_TRUE(testing::SameBits(item.record().local(), want.local()));
      } else {
        EXPECT_EQ(item.record().global_size(), 0);
        EXPECT_EQ(item.record().version(), want.version());
      }
    }
    after = page.next_after();
    ++pages;
  } while (!after.empty() && pages < 100);
  EXPECT_EQ(pages, 7);  // 6 full pages and the last 3 items
  std::vector<std::string> want;
  for (const auto& [id, d] : items) want.push_back(id);  // std::map: sorted
  EXPECT_EQ(seen, want);

  grpc::ClientContext ctx;
  v1::ListRequest bad;
  bad.set_limit(20000);
  v1::ListResponse page;
  grpc::Status s = stub_->List(&ctx, bad, &page);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), ::testing::HasSubstr("1..10000"));
}

// Filters restrict a search to items whose metadata match, exactly among
// them; with_payload returns each hit's metadata; the tags survive a new
// service over the same index (loaded at start) and follow deletes.
TEST_F(IndexServiceTest, FiltersAndPayloadsFollowTheStoredMetadata) {
  std::mt19937 rng(31);
  std::vector<v1::InsertRequest> requests;
  for (int i = 0; i < 40; ++i) {
    v1::InsertRequest r = InsertOf(absl::StrCat("m", i), RandomDescriptor(rng));
    (*r.mutable_metadata())["class"] = i % 4 == 0 ? "chair" : "table";
    (*r.mutable_metadata())["path"] = absl::StrCat("/m", i, ".obj");
    requests.push_back(r);
  }
  std::vector<v1::InsertResponse> responses;
  ASSERT_TRUE(testing::InsertStream(stub_.get(), requests, &responses).ok());
  v1::SearchRequest all;
  all.set_id("m3");
  all.set_k(40);
  all.set_exact(true);
  std::vector<v1::SearchResult> every;
  ASSERT_TRUE(Search(all, &every).ok());
  v1::SearchRequest chairs = all;
  chairs.set_k(5);
  chairs.set_exact(false);
  chairs.set_with_payload(true);
  v1::Filter* f = chairs.add_filters();
  f->set_key("class");
  f->add_values("chair");
  auto expect_chairs = [&](const std::set<std::string>& gone) {
    std::vector<v1::SearchResult> got;
    ASSERT_TRUE(Search(chairs, &got).ok());
    std::vector<std::string> want;  // brute force: the exact order, filtered
    for (const v1::SearchResult& r : every) {
      const int i = std::stoi(r.id().substr(1));
      if (i % 4 == 0 && !gone.count(r.id()) && want.size() < 5) {
        want.push_back(r.id());
      }
    }
    ASSERT_EQ(got.size(), want.size());
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].id(), want[i]);
      EXPECT_EQ(got[i].metadata().at("class"), "chair");
      EXPECT_EQ(got[i].metadata().at("path"), "/" + got[i].id() + ".obj");
    }
  };
  expect_chairs({});
  // A new service over the same index loads the tags.
  StartService();
  expect_chairs({});
  {
    grpc::ClientContext ctx;
    v1::DeleteRequest del;
    del.add_ids("m0");
    del.add_ids("m8");
    v1::DeleteResponse response;
    ASSERT_TRUE(stub_->Delete(&ctx, del, &response).ok());
  }
  expect_chairs({"m0", "m8"});
  // A filter on the path is refused, naming why.
  v1::SearchRequest by_path = all;
  v1::Filter* p = by_path.add_filters();
  p->set_key("path");
  p->add_values("/m1.obj");
  std::vector<v1::SearchResult> none;
  grpc::Status s = Search(by_path, &none);
  EXPECT_EQ(s.error_code(), grpc::StatusCode::INVALID_ARGUMENT);
  EXPECT_THAT(s.error_message(), ::testing::HasSubstr("'path'"));
}

}  // namespace
}  // namespace radish
