// services/index/convert: the message <-> library conversions the service
// relies on for exact round trips.
#include "services/index/convert.h"

#include "absl/strings/str_cat.h"
#include "gmock/gmock.h"
#include "gtest/gtest.h"
#include "services/common/descriptor_convert.h"

namespace radish {
namespace {

using ::testing::HasSubstr;

// A stored key of several frames and sqrt values, as Stats and Get show it
// (ParseParamsKey itself: record/descriptor_test.cc).
TEST(ParamsToProto, ShowsTheFramesAndSqrtValuesOfAStoredKey) {
  const std::string key =
      "bin=30,grid=2,offset=0.25,width=256,align=none+cpca,values=sqrt,"
      "views=13";
  absl::StatusOr<DescriptorParams> p = ParseParamsKey(key);
  ASSERT_TRUE(p.ok()) << p.status();
  EXPECT_EQ(p->frame_count(), 2);
  EXPECT_EQ(p->align, Alignment::kNone);
  EXPECT_TRUE(p->sqrt_values);
  EXPECT_EQ(p->global_size(), 144);
  EXPECT_EQ(ParamsKey(*p), key);
  // Stats and Get show the parameters of such an index in full.
  v1::DescriptorParams proto;
  ParamsToProto(*p, &proto);
  EXPECT_EQ(proto.frames_size(), 2);
  EXPECT_EQ(proto.frames(1), v1::ALIGNMENT_CPCA);
  EXPECT_EQ(proto.values(), v1::VALUES_SQRT);
}

TEST(ItemExtras, RoundTripFactsAndMetadata) {
  v1::MeshFacts facts;
  facts.set_vertices(12);
  facts.set_triangles(20);
  facts.set_total_area(3.5);
  facts.mutable_bounding_ball()->set_center_y(-1.25);
  facts.mutable_bounding_ball()->set_radius(2);
  google::protobuf::Map<std::string, std::string> meta;
  meta["b"] = "2";
  meta["a"] = std::string("\0x", 2);
  const std::string bytes = EncodeItemExtras(facts, meta);
  v1::MeshFacts facts_back;
  google::protobuf::Map<std::string, std::string> meta_back;
  ASSERT_TRUE(DecodeItemExtras(bytes, &facts_back, &meta_back).ok());
  EXPECT_EQ(facts_back.SerializeAsString(), facts.SerializeAsString());
  EXPECT_EQ(meta_back.size(), 2u);
  EXPECT_EQ(meta_back.at("a"), std::string("\0x", 2));
  EXPECT_EQ(meta_back.at("b"), "2");
}

TEST(ItemExtras, EncodingIgnoresMapOrder) {
  google::protobuf::Map<std::string, std::string> one, two;
  for (int i = 0; i < 50; ++i)
    one.insert({absl::StrCat("k", i), std::string(3, 'v')});
  for (int i = 49; i >= 0; --i)
    two.insert({absl::StrCat("k", i), std::string(3, 'v')});
  EXPECT_EQ(EncodeItemExtras({}, one), EncodeItemExtras({}, two));
}

TEST(ItemExtras, TruncatedBytesAreDataLoss) {
  google::protobuf::Map<std::string, std::string> meta;
  meta["key"] = "value";
  const std::string bytes = EncodeItemExtras({}, meta);
  for (size_t n : {size_t{0}, size_t{1}, size_t{30}, bytes.size() - 1}) {
    v1::MeshFacts f;
    google::protobuf::Map<std::string, std::string> m;
    EXPECT_EQ(DecodeItemExtras(bytes.substr(0, n), &f, &m).code(),
              absl::StatusCode::kDataLoss)
        << n;
  }
}

TEST(SearchOptionsFromProto, NamesTheLimitForBadK) {
  v1::SearchRequest r;
  absl::StatusOr<index::SearchOptions> o =
      SearchOptionsFromProto(r, 500, std::nullopt);
  EXPECT_EQ(o.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(o.status().message(), HasSubstr("1..500"));
  r.set_k(501);
  EXPECT_EQ(SearchOptionsFromProto(r, 500, std::nullopt).status().code(),
            absl::StatusCode::kInvalidArgument);
  r.set_k(7);
  r.set_normalisation(v1::NORMALISATION_PER_QUERY);
  r.set_component(v1::COMPONENT_LOCAL);
  r.set_exact(true);
  o = SearchOptionsFromProto(r, 500, std::nullopt);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->k, 7);
  EXPECT_EQ(o->normalisation, index::Normalisation::kPerQuery);
  EXPECT_EQ(o->component, index::Component::kLocal);
  EXPECT_TRUE(o->exact);
  EXPECT_EQ(o->candidate_factor, index::SearchOptions{}.candidate_factor);
}

TEST(SearchOptionsFromProto, WeightLocalZeroMeansTheDefault) {
  v1::SearchRequest r;
  r.set_k(3);
  absl::StatusOr<index::SearchOptions> o =
      SearchOptionsFromProto(r, 500, std::nullopt);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->weight_local, 0.5);
  r.set_weight_local(0.8);
  o = SearchOptionsFromProto(r, 500, std::nullopt);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->weight_local, 0.8);
  // Out-of-range values pass through for the library to name.
  r.set_weight_local(-2);
  o = SearchOptionsFromProto(r, 500, std::nullopt);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->weight_local, -2);
}

// Unset weight_local and context_k take the index profile's; context_k only
// where the search can rank contextually; set values win, 0 included.
TEST(SearchOptionsFromProto, UnsetRankingTakesTheIndexProfiles) {
  const std::optional<index::IndexProfile> profile =
      index::IndexProfile{.name = "radish",
                          .version = "v",
                          .params = "p",
                          .weight_local = 0.6,
                          .context_k = 20};
  v1::SearchRequest r;
  r.set_k(3);
  absl::StatusOr<index::SearchOptions> o =
      SearchOptionsFromProto(r, 500, profile);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->weight_local, 0.6);
  EXPECT_EQ(o->context_k, 20);
  r.set_context_k(0);  // off, asked for
  r.set_weight_local(0.5);
  o = SearchOptionsFromProto(r, 500, profile);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->weight_local, 0.5);
  EXPECT_EQ(o->context_k, 0);
  r.clear_context_k();
  for (auto [component, normalisation] :
       {std::pair{v1::COMPONENT_GLOBAL, v1::NORMALISATION_GLOBAL},
        std::pair{v1::COMPONENT_LOCAL, v1::NORMALISATION_GLOBAL},
        std::pair{v1::COMPONENT_HYBRID, v1::NORMALISATION_PER_QUERY}}) {
    r.set_component(component);
    r.set_normalisation(normalisation);
    o = SearchOptionsFromProto(r, 500, profile);
    ASSERT_TRUE(o.ok());
    EXPECT_EQ(o->context_k, 0) << component << " " << normalisation;
  }
  // Asked for where it cannot be: passed on for the library to refuse.
  r.set_context_k(5);
  o = SearchOptionsFromProto(r, 500, profile);
  ASSERT_TRUE(o.ok());
  EXPECT_EQ(o->context_k, 5);
}

TEST(RankingToProto, SaysWhatRanked) {
  index::SearchOptions o;
  o.component = index::Component::kHybrid;
  o.weight_local = 0.6;
  o.context_k = 20;
  v1::Ranking r;
  RankingToProto(o, &r);
  EXPECT_EQ(r.component(), v1::COMPONENT_HYBRID);
  EXPECT_EQ(r.normalisation(), v1::NORMALISATION_GLOBAL);
  EXPECT_EQ(r.weight_local(), 0.6);
  EXPECT_EQ(r.context_k(), 20u);
  o.normalisation = index::Normalisation::kPerQuery;
  o.component = index::Component::kLocal;
  RankingToProto(o, &r);
  EXPECT_EQ(r.component(), v1::COMPONENT_LOCAL);
  EXPECT_EQ(r.normalisation(), v1::NORMALISATION_PER_QUERY);
}

}  // namespace
}  // namespace radish
