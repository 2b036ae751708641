// Import (index.proto) through the real gRPC path, in process: the same
// index as inserting the items, refused items named while the rest load,
// searches and a second import UNAVAILABLE while a load runs, and a
// cancelled import keeping what it stored while the service keeps serving.
#include <grpcpp/grpcpp.h>

#include <chrono>
#include <filesystem>
#include <limits>
#include <memory>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "index/index.h"
#include "services/index/index_service.h"
#include "tests/services/index/index_test_util.h"
#include "tests/testing/loopback_server.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using testing::InsertOf;
using testing::RandomDescriptor;

// One server over one data directory; two of them compare Import with
// Insert.
class Served {
 public:
  explicit Served(const std::string& name, size_t import_batch = 64) {
    dir_ =
        std::filesystem::path(::testing::TempDir()) / ("index_import_" + name);
    std::filesystem::remove_all(dir_);
    auto index = index::Index::Open(dir_.string(), {});
    EXPECT_TRUE(index.ok()) << index.status();
    index_ = *std::move(index);
    IndexServiceOptions o;
    o.data_dir = dir_.string();
    o.workers = 2;
    o.import_batch = import_batch;
    service_ = std::make_unique<IndexService>(index_.get(), o);
    std::string address;
    server_ = testing::ServeOnLoopback(service_.get(), &address);
    stub_ = v1::Index::NewStub(
        grpc::CreateChannel(address, grpc::InsecureChannelCredentials()));
  }
  ~Served() {
    server_->Shutdown(std::chrono::system_clock::now());
    service_->Shutdown();
    server_.reset();
    service_.reset();
    index_.reset();
    std::filesystem::remove_all(dir_);
  }

  v1::Index::Stub* stub() { return stub_.get(); }

  v1::StatsResponse Stats() {
    grpc::ClientContext ctx;
    v1::StatsResponse stats;
    EXPECT_TRUE(stub_->Stats(&ctx, {}, &stats).ok());
    return stats;
  }

  // Sends `items` `per_message` a message on one Import; its status.
  grpc::Status Import(const std::vector<v1::InsertRequest>& items,
                      size_t per_message, v1::ImportResponse* response,
                      bool upsert = false) {
    grpc::ClientContext ctx;
    auto writer = stub_->Import(&ctx, response);
    for (size_t i = 0; i < items.size(); i += per_message) {
      v1::ImportRequest request;
      request.set_upsert(upsert);
      for (size_t j = i; j < std::min(items.size(), i + per_message); ++j) {
        *request.add_items() = items[j];
      }
      if (!writer->Write(request)) break;
    }
    writer->WritesDone();
    return writer->Finish();
  }

  grpc::Status Search(const v1::SearchRequest& request,
                      std::vector<v1::SearchResult>* results) {
    std::vector<v1::SearchResponse> chunks;
    grpc::Status s = testing::SearchStream(stub_.get(), request, &chunks);
    for (const auto& c : chunks) {
      results->insert(results->end(), c.results().begin(), c.results().end());
    }
    return s;
  }

 private:
  std::filesystem::path dir_;
  std::unique_ptr<index::Index> index_;
  std::unique_ptr<IndexService> service_;
  std::unique_ptr<grpc::Server> server_;
  std::unique_ptr<v1::Index::Stub> stub_;
};

std::vector<v1::InsertRequest> Items(int first, int n, uint32_t seed) {
  std::mt19937 rng(seed);
  std::vector<v1::InsertRequest> items;
  for (int i = first; i < first + n; ++i) {
    v1::InsertRequest r = InsertOf(absl::StrCat("m", i), RandomDescriptor(rng));
    (*r.mutable_metadata())["class"] = i % 4 == 0 ? "chair" : "table";
    items.push_back(r);
  }
  return items;
}

// Polls until `done` holds (the server works on its own threads).
template <typename F>
bool Eventually(F done) {
  for (int i = 0; i < 500; ++i) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  return false;
}

std::vector<std::string> Ids(const std::vector<v1::SearchResult>& results) {
  std::vector<std::string> ids;
  for (const v1::SearchResult& r : results) ids.push_back(r.id());
  return ids;
}

TEST(IndexImport, GivesTheIndexThatInsertingGives) {
  const std::vector<v1::InsertRequest> items = Items(0, 300, 5);
  Served inserted("inserted"), imported("imported");
  std::vector<v1::InsertResponse> acks;
  ASSERT_TRUE(testing::InsertStream(inserted.stub(), items, &acks).ok());
  v1::ImportResponse response;
  grpc::Status s = imported.Import(items, 50, &response);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(response.stored(), 300u);
  EXPECT_EQ(response.refused(), 0u);

  const v1::StatsResponse a = inserted.Stats(), b = imported.Stats();
  EXPECT_EQ(b.count(), 300u);
  EXPECT_FALSE(b.bulk_loading());
  EXPECT_EQ(b.max_global(), a.max_global());
  EXPECT_EQ(b.max_local(), a.max_local());
  EXPECT_EQ(b.profile().params_key(), a.profile().params_key());
  for (const char* query : {"m3", "m150", "m299"}) {
    v1::SearchRequest request;
    request.set_id(query);
    request.set_k(20);
    std::vector<v1::SearchResult> x, y;
    ASSERT_TRUE(inserted.Search(request, &x).ok());
    ASSERT_TRUE(imported.Search(request, &y).ok());
    EXPECT_EQ(Ids(x), Ids(y));
    // Filters see the imported metadata.
    v1::Filter* f = request.add_filters();
    f->set_key("class");
    f->add_values("chair");
    x.clear();
    y.clear();
    ASSERT_TRUE(inserted.Search(request, &x).ok());
    ASSERT_TRUE(imported.Search(request, &y).ok());
    EXPECT_EQ(Ids(x), Ids(y));
    EXPECT_EQ(y.size(), 20u);
  }
}

TEST(IndexImport, RefusedItemsAreNamedAndTheRestLoad) {
  Served served("refused");
  std::vector<v1::InsertResponse> acks;
  ASSERT_TRUE(testing::InsertStream(served.stub(), Items(0, 3, 1), &acks).ok());
  std::vector<v1::InsertRequest> items = Items(3, 100, 2);
  items[10].mutable_record()->set_global(
      0, std::numeric_limits<float>::quiet_NaN());
  std::mt19937 rng(3);
  *items[20].mutable_record() = testing::OtherParamsDescriptor(rng);
  items[30].set_id("m1");  // already stored
  items[40].set_id("");
  v1::ImportResponse response;
  ASSERT_TRUE(served.Import(items, 25, &response).ok());
  EXPECT_EQ(response.stored(), 96u);
  EXPECT_EQ(response.refused(), 4u);
  ASSERT_EQ(response.errors_size(), 4);
  std::vector<std::string> refused;
  for (const v1::InsertResponse& e : response.errors()) {
    refused.push_back(e.id());
    EXPECT_FALSE(e.error().message().empty());
  }
  EXPECT_THAT(refused, ::testing::UnorderedElementsAre("m13", "m23", "m1", ""));
  for (const v1::InsertResponse& e : response.errors()) {
    if (e.id() == "m23") {
      EXPECT_EQ(e.error().reason(), v1::IDENTITY_MISMATCH);
    }
    if (e.id() == "m1") {
      EXPECT_EQ(e.error().code(), grpc::ALREADY_EXISTS);
    }
  }
  EXPECT_EQ(served.Stats().count(), 99u);
  // Again with upsert: the stored ones are replaced, nothing is added twice.
  v1::ImportResponse again;
  ASSERT_TRUE(served.Import(Items(3, 100, 2), 100, &again, true).ok());
  EXPECT_EQ(again.stored(), 100u);
  EXPECT_EQ(served.Stats().count(), 103u);
}

TEST(IndexImport, SearchesWaitForTheCommitAndACancelKeepsWhatWasStored) {
  Served served("cancel", /*import_batch=*/64);
  grpc::ClientContext ctx;
  v1::ImportResponse response;
  auto writer = served.stub()->Import(&ctx, &response);
  v1::ImportRequest request;
  for (const v1::InsertRequest& item : Items(0, 100, 4)) {
    *request.add_items() = item;
  }
  ASSERT_TRUE(writer->Write(request));
  // One batch of 100 is stored; the server then waits for more.
  ASSERT_TRUE(Eventually([&] { return served.Stats().bulk_loaded() == 100; }));
  EXPECT_TRUE(served.Stats().bulk_loading());
  v1::SearchRequest search;
  search.set_id("m1");
  search.set_k(5);
  std::vector<v1::SearchResult> results;
  grpc::Status refused = served.Search(search, &results);
  EXPECT_EQ(refused.error_code(), grpc::UNAVAILABLE);
  EXPECT_THAT(refused.error_message(), HasSubstr("bulk load"));
  v1::ImportResponse second;
  grpc::Status other = served.Import(Items(200, 5, 5), 5, &second);
  EXPECT_EQ(other.error_code(), grpc::UNAVAILABLE);
  std::vector<v1::InsertResponse> acks;
  ASSERT_TRUE(
      testing::InsertStream(served.stub(), Items(300, 1, 6), &acks).ok());
  ASSERT_EQ(acks.size(), 1u);
  EXPECT_EQ(acks[0].error().code(), grpc::UNAVAILABLE);

  ctx.TryCancel();
  EXPECT_EQ(writer->Finish().error_code(), grpc::CANCELLED);
  ASSERT_TRUE(Eventually([&] { return !served.Stats().bulk_loading(); }));
  EXPECT_EQ(served.Stats().count(), 100u);
  results.clear();
  grpc::Status s = served.Search(search, &results);
  ASSERT_TRUE(s.ok()) << s.error_message();
  EXPECT_EQ(results.size(), 5u);
  EXPECT_EQ(results[0].id(), "m1");
}

}  // namespace
}  // namespace radish
