// EglRenderer's life cycle and threading contract (egl_renderer.h).
#include "services/extractor/descriptor/render/egl_renderer.h"

#include <dirent.h>

#include <fstream>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "absl/status/status.h"
#include "gtest/gtest.h"
#include "services/extractor/descriptor/record/views.h"
#include "tests/services/extractor/descriptor/render/render_test_util.h"
#include "tests/testing/mesh_factory.h"

namespace radish {
namespace {

// Entries of a /proc/self folder: open files or threads.
int CountEntries(const char* dir) {
  DIR* d = opendir(dir);
  if (d == nullptr) return -1;
  int n = 0;
  while (readdir(d) != nullptr) ++n;
  closedir(d);
  return n;
}

class EglRendererTest : public ::testing::Test {
 protected:
  void SetUp() override {
    absl::StatusOr<std::unique_ptr<EglRenderer>> probe = EglRenderer::Create();
    if (!probe.ok()) GTEST_SKIP() << "EGL unavailable: " << probe.status();
    mesh_ = testing::AsymmetricBlob(2);
    testing::FitInBall(mesh_);
    gray_ = testing::VaryingGray(mesh_);
  }

  // 13 views at 64 x 64, or a failed test.
  std::vector<float> RenderWith(EglRenderer& renderer) {
    std::vector<float> images;
    const absl::Status s =
        renderer.Render(mesh_, gray_, 64, StandardViews(), &images);
    EXPECT_TRUE(s.ok()) << s;
    return images;
  }

  Mesh mesh_;
  std::vector<float> gray_;
};

TEST_F(EglRendererTest, NameNamesTheGlRenderer) {
  absl::StatusOr<std::unique_ptr<EglRenderer>> r = EglRenderer::Create();
  ASSERT_TRUE(r.ok()) << r.status();
  EXPECT_FALSE((*r)->gl_renderer().empty());
  EXPECT_EQ((*r)->Name(), "egl (" + (*r)->gl_renderer() + ")");
  EXPECT_FALSE((*r)->display_source().empty());
}

TEST_F(EglRendererTest, CreateAndDestroyTwentyTimesLeaksNothing) {
  std::vector<float> reference;
  {
    // The first one loads the driver, which keeps some state for good.
    absl::StatusOr<std::unique_ptr<EglRenderer>> r = EglRenderer::Create();
    ASSERT_TRUE(r.ok()) << r.status();
    reference = RenderWith(**r);
  }
  const int files = CountEntries("/proc/self/fd");
  const int threads = CountEntries("/proc/self/task");
  for (int i = 0; i < 20; ++i) {
    absl::StatusOr<std::unique_ptr<EglRenderer>> r = EglRenderer::Create();
    ASSERT_TRUE(r.ok()) << "creation " << i << ": " << r.status();
    ASSERT_EQ(RenderWith(**r), reference) << "creation " << i;
  }
  // Destroying the last renderer of a display terminates it, so driver
  // threads and device files go too.
  EXPECT_EQ(CountEntries("/proc/self/fd"), files);
  EXPECT_EQ(CountEntries("/proc/self/task"), threads);
}

TEST_F(EglRendererTest, AnotherThreadIsRefusedWhileTheCreatorHoldsIt) {
  absl::StatusOr<std::unique_ptr<EglRenderer>> r = EglRenderer::Create();
  ASSERT_TRUE(r.ok()) << r.status();
  const std::vector<float> reference = RenderWith(**r);
  absl::Status from_other;
  std::thread other([&] {
    std::vector<float> images;
    from_other = (*r)->Render(mesh_, gray_, 64, StandardViews(), &images);
  });
  other.join();
  EXPECT_EQ(from_other.code(), absl::StatusCode::kFailedPrecondition)
      << from_other;
  // The creating thread still has it.
  EXPECT_EQ(RenderWith(**r), reference);
}

TEST_F(EglRendererTest, ReleaseCurrentHandsTheRendererToAnotherThread) {
  absl::StatusOr<std::unique_ptr<EglRenderer>> r = EglRenderer::Create();
  ASSERT_TRUE(r.ok()) << r.status();
  const std::vector<float> reference = RenderWith(**r);
  ASSERT_TRUE((*r)->ReleaseCurrent().ok());
  std::vector<float> from_other;
  absl::Status render, release;
  std::thread other([&] {
    render = (*r)->Render(mesh_, gray_, 64, StandardViews(), &from_other);
    release = (*r)->ReleaseCurrent();
  });
  other.join();
  ASSERT_TRUE(render.ok()) << render;
  ASSERT_TRUE(release.ok()) << release;
  EXPECT_EQ(from_other, reference);
  EXPECT_EQ(RenderWith(**r), reference);  // and back
}

TEST_F(EglRendererTest, RenderersOnTwoThreadsRunConcurrentlyAlike) {
  std::vector<float> reference;
  {
    absl::StatusOr<std::unique_ptr<EglRenderer>> r = EglRenderer::Create();
    ASSERT_TRUE(r.ok()) << r.status();
    reference = RenderWith(**r);
  }
  std::vector<float> results[2];
  absl::Status statuses[2];
  auto work = [&](int k) {
    absl::StatusOr<std::unique_ptr<EglRenderer>> r = EglRenderer::Create();
    if (!r.ok()) {
      statuses[k] = r.status();
      return;
    }
    for (int i = 0; i < 5 && statuses[k].ok(); ++i) {
      statuses[k] =
          (*r)->Render(mesh_, gray_, 64, StandardViews(), &results[k]);
    }
  };
  std::thread a(work, 0), b(work, 1);
  a.join();
  b.join();
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(statuses[k].ok()) << statuses[k];
    EXPECT_EQ(results[k], reference) << "thread " << k;
  }
}

TEST_F(EglRendererTest, TwoRenderersTakeTurnsOnOneThread) {
  absl::StatusOr<std::unique_ptr<EglRenderer>> first = EglRenderer::Create();
  absl::StatusOr<std::unique_ptr<EglRenderer>> second = EglRenderer::Create();
  ASSERT_TRUE(first.ok() && second.ok());
  const std::vector<float> reference = RenderWith(**first);
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(RenderWith(**second), reference);
    EXPECT_EQ(RenderWith(**first), reference);
  }
  second->reset();  // destroying one leaves the other working
  EXPECT_EQ(RenderWith(**first), reference);
}

}  // namespace
}  // namespace radish
