#include "services/common/idle_watch.h"

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

void WaitFor(const std::function<bool()>& done) {
  for (int i = 0; i < 500 && !done(); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
}

TEST(IdleWatch, AnEntryUntouchedForTheTimeoutGoesToItsCallback) {
  IdleWatch watch(absl::Milliseconds(40));
  std::atomic<int> calls{0};
  std::shared_ptr<IdleWatch::Entry> e = watch.Add([&] { ++calls; });
  EXPECT_EQ(watch.watched(), 1u);
  WaitFor([&] { return calls.load() >= 2; });
  EXPECT_GE(calls.load(), 2);  // again each timeout while untouched
  watch.Remove(e);
  EXPECT_EQ(watch.watched(), 0u);
  const int after = calls.load();
  std::this_thread::sleep_for(std::chrono::milliseconds(150));
  EXPECT_EQ(calls.load(), after);
}

TEST(IdleWatch, TouchingKeepsAnEntryQuiet) {
  IdleWatch watch(absl::Milliseconds(100));
  std::atomic<int> calls{0};
  std::shared_ptr<IdleWatch::Entry> e = watch.Add([&] { ++calls; });
  for (int i = 0; i < 40; ++i) {
    e->Touch();
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  EXPECT_EQ(calls.load(), 0);
  watch.Remove(e);
}

TEST(IdleWatch, TheCallbackMayRemoveItsOwnEntry) {
  IdleWatch watch(absl::Milliseconds(20));
  std::atomic<int> calls{0};
  auto holder = std::make_shared<std::shared_ptr<IdleWatch::Entry>>();
  *holder = watch.Add([&, holder] {
    ++calls;
    watch.Remove(*holder);  // as a call's OnDone may, inline
  });
  WaitFor([&] { return watch.watched() == 0; });
  std::this_thread::sleep_for(std::chrono::milliseconds(100));
  EXPECT_EQ(calls.load(), 1);
  holder->reset();
}

TEST(IdleWatch, RemoveWaitsForARunningCallback) {
  IdleWatch watch(absl::Milliseconds(20));
  std::atomic<bool> started{false}, finished{false};
  std::shared_ptr<IdleWatch::Entry> e = watch.Add([&] {
    started = true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    finished = true;
  });
  WaitFor([&] { return started.load(); });
  ASSERT_TRUE(started.load());
  watch.Remove(e);  // the call may be deleted right after this returns
  EXPECT_TRUE(finished.load());
}

TEST(IdleWatch, RemovingNullIsFine) {
  IdleWatch watch(absl::Seconds(1));
  watch.Remove(nullptr);
}

TEST(StreamIdleError, IsDeadlineExceededNamingTheFlag) {
  absl::Status s = StreamIdleError(absl::Seconds(60));
  EXPECT_EQ(s.code(), absl::StatusCode::kDeadlineExceeded);
  EXPECT_THAT(s.message(), HasSubstr("--stream_idle_timeout 1m"));
}

}  // namespace
}  // namespace radish
