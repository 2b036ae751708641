#include "index/storage/memory_store.h"

#include "absl/base/thread_annotations.h"
#include "absl/strings/string_view.h"
#include "index/storage/store_content.h"
#include "index/sync.h"

namespace radish::index {
namespace {

class MemoryStore final : public DescriptorStore {
 public:
  absl::Status Write(WriteBatch batch) override {
    MutexLock l(&mu_);
    if (absl::Status s = content_.Validate(batch); !s.ok()) return s;
    content_.Apply(std::move(batch.puts), batch.deletes, std::move(batch.meta));
    ++seq_;
    return absl::OkStatus();
  }

  absl::StatusOr<DescriptorRecord> Get(absl::string_view id) const override {
    ReaderMutexLock l(&mu_);
    return content_.Get(id);
  }

  absl::Status ScanAfter(
      absl::string_view after,
      absl::FunctionRef<absl::Status(const DescriptorRecord&)> fn)
      const override {
    ReaderMutexLock l(&mu_);
    const auto& records = content_.records();
    for (auto it = records.upper_bound(after); it != records.end(); ++it) {
      if (absl::Status s = fn(content_.Materialise(*it->second)); !s.ok()) {
        return s;
      }
    }
    return absl::OkStatus();
  }

  uint64_t Count() const override {
    ReaderMutexLock l(&mu_);
    return content_.records().size();
  }

  std::optional<DescriptorIdentity> Identity() const override {
    ReaderMutexLock l(&mu_);
    return content_.identity();
  }

  std::optional<std::string> GetMeta(absl::string_view key) const override {
    ReaderMutexLock l(&mu_);
    auto it = content_.meta().find(key);
    if (it == content_.meta().end()) return std::nullopt;
    return it->second;
  }

  StoreStats Stats() const override {
    ReaderMutexLock l(&mu_);
    StoreStats s;
    s.kind = "memory";
    s.count = content_.records().size();
    s.last_sequence = seq_;
    if (content_.identity()) {
      s.cached_descriptor_bytes =
          s.count *
          (content_.identity()->g_size + content_.identity()->l_size) *
          sizeof(float);
    }
    return s;
  }

  absl::Status Compact() override { return absl::OkStatus(); }

 private:
  mutable Mutex mu_;
  StoreContent content_ ABSL_GUARDED_BY(mu_);
  uint64_t seq_ ABSL_GUARDED_BY(mu_) = 0;
};

}  // namespace

std::unique_ptr<DescriptorStore> NewMemoryStore() {
  return std::make_unique<MemoryStore>();
}

}  // namespace radish::index
