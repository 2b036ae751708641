// TagIndex: filters match on metadata values (one key: any of its values;
// several keys: all), follow upserts and deletes, load from an index, and
// refuse malformed filters and the unindexed path.
#include "services/index/tag_index.h"

#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::HasSubstr;
using ::testing::UnorderedElementsAre;

google::protobuf::Map<std::string, std::string> Meta(
    std::initializer_list<std::pair<const std::string, std::string>> kv) {
  google::protobuf::Map<std::string, std::string> m;
  for (const auto& [k, v] : kv) m[k] = v;
  return m;
}

google::protobuf::RepeatedPtrField<v1::Filter> Filters(
    std::initializer_list<std::pair<std::string, std::vector<std::string>>>
        fs) {
  google::protobuf::RepeatedPtrField<v1::Filter> out;
  for (const auto& [key, values] : fs) {
    v1::Filter* f = out.Add();
    f->set_key(key);
    for (const std::string& v : values) f->add_values(v);
  }
  return out;
}

std::vector<std::string> Ids(
    const TagIndex& tags,
    const google::protobuf::RepeatedPtrField<v1::Filter>& f) {
  absl::StatusOr<std::shared_ptr<const TagIndex::IdSet>> m = tags.Matching(f);
  EXPECT_TRUE(m.ok()) << m.status();
  if (!m.ok()) return {};
  return std::vector<std::string>((*m)->begin(), (*m)->end());
}

TEST(TagIndex, OneKeyIsAnyOfItsValuesAndKeysAreAll) {
  TagIndex tags;
  tags.Put("a", Meta({{"class", "chair"}, {"source", "sn"}, {"path", "/a"}}));
  tags.Put("b", Meta({{"class", "table"}, {"source", "sn"}}));
  tags.Put("c", Meta({{"class", "chair"}, {"source", "psb"}}));
  tags.Put("d", Meta({}));
  EXPECT_THAT(Ids(tags, Filters({{"class", {"chair"}}})),
              UnorderedElementsAre("a", "c"));
  EXPECT_THAT(Ids(tags, Filters({{"class", {"chair", "table"}}})),
              UnorderedElementsAre("a", "b", "c"));
  EXPECT_THAT(
      Ids(tags, Filters({{"class", {"chair", "table"}}, {"source", {"sn"}}})),
      UnorderedElementsAre("a", "b"));
  EXPECT_THAT(Ids(tags, Filters({{"class", {"sofa"}}})), ::testing::IsEmpty());
  EXPECT_THAT(Ids(tags, Filters({{"colour", {"red"}}})), ::testing::IsEmpty());
}

TEST(TagIndex, FollowsUpsertsAndDeletes) {
  TagIndex tags;
  tags.Put("a", Meta({{"class", "chair"}}));
  tags.Put("a", Meta({{"class", "table"}}));  // replaced, not added
  EXPECT_THAT(Ids(tags, Filters({{"class", {"chair"}}})), ::testing::IsEmpty());
  EXPECT_THAT(Ids(tags, Filters({{"class", {"table"}}})),
              UnorderedElementsAre("a"));
  tags.Remove("a");
  tags.Remove("never-stored");
  EXPECT_THAT(Ids(tags, Filters({{"class", {"table"}}})), ::testing::IsEmpty());
}

TEST(TagIndex, RefusesMalformedFiltersAndThePath) {
  TagIndex tags;
  EXPECT_THAT(tags.Matching(Filters({{"", {"x"}}})).status().message(),
              HasSubstr("filter 0 needs a key"));
  EXPECT_THAT(tags.Matching(Filters({{"class", {"a"}}, {"source", {}}}))
                  .status()
                  .message(),
              HasSubstr("filter 1 needs a key and at least one value"));
  EXPECT_THAT(tags.Matching(Filters({{"path", {"/a"}}})).status().message(),
              HasSubstr("'path'"));
}

}  // namespace
}  // namespace radish
