// What a store holds, read through Scan, and a field-by-field comparison:
// the storage tests' way to say "the same items survived".
#ifndef RADISH_TESTS_INDEX_STORAGE_STORE_CONTENTS_H_
#define RADISH_TESTS_INDEX_STORAGE_STORE_CONTENTS_H_

#include <map>
#include <string>

#include "absl/status/status.h"
#include "gtest/gtest.h"
#include "index/storage/store.h"

namespace radish::index::testing {

using Content = std::map<std::string, DescriptorRecord>;

inline Content ContentOf(const DescriptorStore& store) {
  Content c;
  EXPECT_TRUE(store
                  .Scan([&](const DescriptorRecord& r) {
                    c[r.id] = r;
                    return absl::OkStatus();
                  })
                  .ok());
  return c;
}

// Same ids, and for each the same G, L, version, params and metadata.
inline void ExpectSame(const Content& got, const Content& want) {
  ASSERT_EQ(got.size(), want.size());
  for (const auto& [id, w] : want) {
    auto it = got.find(id);
    ASSERT_NE(it, got.end()) << id;
    EXPECT_EQ(it->second.descriptor.g, w.descriptor.g) << id;
    EXPECT_EQ(it->second.descriptor.l, w.descriptor.l) << id;
    EXPECT_EQ(it->second.descriptor.version, w.descriptor.version) << id;
    EXPECT_EQ(it->second.descriptor.params, w.descriptor.params) << id;
    EXPECT_EQ(it->second.metadata, w.metadata) << id;
  }
}

}  // namespace radish::index::testing

#endif  // RADISH_TESTS_INDEX_STORAGE_STORE_CONTENTS_H_
