#include "services/common/worker_pool.h"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

// Holds a pool's only worker until Release().
class Blocker {
 public:
  std::function<void()> Task() {
    return [this] {
      std::unique_lock<std::mutex> lock(mu_);
      running_ = true;
      cv_.notify_all();
      cv_.wait(lock, [this] { return released_; });
    };
  }
  void WaitRunning() {
    std::unique_lock<std::mutex> lock(mu_);
    cv_.wait(lock, [this] { return running_; });
  }
  void Release() {
    std::lock_guard<std::mutex> lock(mu_);
    released_ = true;
    cv_.notify_all();
  }

 private:
  std::mutex mu_;
  std::condition_variable cv_;
  bool running_ = false;
  bool released_ = false;
};

TEST(WorkerPool, TasksPastTheLimitNeverFillTheQueueForOthers) {
  auto pool = WorkerPool::Create(
      {.threads = 1, .queue_depth = 2, .queue_name = "test queue (--q)"});
  ASSERT_TRUE(pool.ok());
  Blocker blocker;
  ASSERT_TRUE((*pool)->Submit(blocker.Task()).ok());
  blocker.WaitRunning();
  std::atomic<int> ran{0};
  for (int i = 0; i < 50; ++i) {
    ASSERT_TRUE((*pool)->Submit([&] { ++ran; }, /*bypass_limit=*/true).ok());
  }
  EXPECT_FALSE((*pool)->full());
  EXPECT_TRUE((*pool)->Submit([&] { ++ran; }).ok());
  EXPECT_TRUE((*pool)->Submit([&] { ++ran; }).ok());
  EXPECT_TRUE((*pool)->full());
  absl::Status refused = (*pool)->Submit([&] { ++ran; });
  EXPECT_EQ(refused.code(), absl::StatusCode::kResourceExhausted);
  EXPECT_THAT(refused.message(), HasSubstr("test queue (--q) full"));
  blocker.Release();
  (*pool)->Shutdown();  // runs what is queued
  EXPECT_EQ(ran.load(), 52);
}

TEST(WorkerPool, WhileBothQueuesWaitTheWorkersTakeFromEachInTurn) {
  auto pool = WorkerPool::Create({.threads = 1, .queue_depth = 4});
  ASSERT_TRUE(pool.ok());
  Blocker blocker;
  ASSERT_TRUE((*pool)->Submit(blocker.Task()).ok());
  blocker.WaitRunning();
  std::mutex mu;
  std::string order;
  auto note = [&](char c) {
    return [&, c] {
      std::lock_guard<std::mutex> lock(mu);
      order.push_back(c);
    };
  };
  for (int i = 0; i < 6; ++i)
    ASSERT_TRUE((*pool)->Submit(note('s'), true).ok());
  ASSERT_TRUE((*pool)->Submit(note('u')).ok());
  ASSERT_TRUE((*pool)->Submit(note('u')).ok());
  blocker.Release();
  (*pool)->Shutdown();
  // The blocker came from the limited queue, so the other goes first; the
  // limited queue's tasks do not wait behind all six others.
  EXPECT_EQ(order, "susussss");
}

}  // namespace
}  // namespace radish
