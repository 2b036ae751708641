#include "index/index.h"

#include <utility>

#include "index/bulk_load.h"
#include "index/index_impl.h"
#include "index/index_testing.h"
#include "index/storage/log_store.h"

namespace radish::index {

Index::Index(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

Index::~Index() = default;

absl::StatusOr<std::unique_ptr<Index>> Index::Open(
    const std::string& dir, const IndexOptions& options) {
  absl::StatusOr<std::unique_ptr<LogStore>> store =
      LogStore::Open(dir, options.store);
  if (!store.ok()) return store.status();
  return Create(*std::move(store), options);
}

absl::StatusOr<std::unique_ptr<Index>> Index::Create(
    std::unique_ptr<DescriptorStore> store, const IndexOptions& options) {
  absl::StatusOr<std::unique_ptr<Impl>> impl =
      Impl::Create(std::move(store), options);
  if (!impl.ok()) return impl.status();
  return std::unique_ptr<Index>(new Index(*std::move(impl)));
}

absl::StatusOr<std::unique_ptr<Index>> Index::CreateWithBackend(
    std::unique_ptr<VectorBackend> backend, const IndexOptions& options) {
  absl::StatusOr<std::unique_ptr<Impl>> impl =
      Impl::CreateWithBackend(std::move(backend), options);
  if (!impl.ok()) return impl.status();
  return std::unique_ptr<Index>(new Index(*std::move(impl)));
}

absl::Status Index::Upsert(std::vector<DescriptorRecord> batch) {
  return impl_->Upsert(std::move(batch));
}

absl::Status Index::Delete(std::vector<std::string> ids) {
  return impl_->Delete(std::move(ids));
}

absl::StatusOr<DescriptorRecord> Index::Get(absl::string_view id) const {
  return impl_->Get(id);
}

absl::StatusOr<std::vector<DescriptorRecord>> Index::List(
    absl::string_view after, size_t limit) const {
  return impl_->List(after, limit);
}

absl::StatusOr<std::vector<SearchResult>> Index::Search(
    const Descriptor& query, const SearchOptions& options) const {
  return impl_->Search(absl::MakeConstSpan(&query, 1), options);
}

absl::StatusOr<std::vector<SearchResult>> Index::Search(
    const std::vector<Descriptor>& poses, const SearchOptions& options) const {
  if (poses.empty()) {
    return absl::InvalidArgumentError(
        "the query has no poses; give at least one descriptor");
  }
  return impl_->Search(poses, options);
}

absl::StatusOr<std::vector<SearchResult>> Index::SearchById(
    absl::string_view id, const SearchOptions& options) const {
  return impl_->SearchById(id, options);
}

absl::Status Index::SetProfile(const IndexProfile& profile) {
  return impl_->SetProfile(profile);
}

absl::StatusOr<std::unique_ptr<BulkLoad>> Index::StartBulkLoad(
    const BulkLoadOptions& options) {
  if (absl::Status s = impl_->StartBulkLoad(); !s.ok()) return s;
  return std::unique_ptr<BulkLoad>(new BulkLoad(impl_.get(), options));
}

absl::Status Index::RecomputeNormalisers() {
  return impl_->RecomputeNormalisers();
}

absl::Status Index::Compact() { return impl_->Compact(); }

IndexStats Index::Stats() const { return impl_->Stats(); }

std::optional<IndexProfile> Index::Profile() const {
  return impl_->ProfileCopy();
}

void IndexTesting::WaitForPrefilter(const Index& index) {
  index.impl_->backend_->WaitForIdleForTesting();
}

void IndexTesting::WaitForContext(const Index& index) {
  index.impl_->context_->WaitForIdleForTesting();
}

SearchOptions WithDefaultEffort(SearchOptions o, const IndexOptions& index) {
  const bool contextual = o.context_k > 0;
  if (o.candidate_factor == 0) {
    o.candidate_factor =
        contextual ? index.contextual_candidate_factor : index.candidate_factor;
  }
  if (o.checks == 0 && contextual) o.checks = index.contextual_checks;
  return o;
}

}  // namespace radish::index
