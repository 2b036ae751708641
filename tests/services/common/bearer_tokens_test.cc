#include "services/common/bearer_tokens.h"

#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <string>

#include "gmock/gmock.h"
#include "gtest/gtest.h"

namespace radish {
namespace {

using ::testing::ElementsAre;
using ::testing::HasSubstr;
using ::testing::IsEmpty;

using Metadata = std::multimap<grpc::string_ref, grpc::string_ref>;

TEST(ParseTokenFile, SkipsBlankLinesCommentsAndWhitespace) {
  EXPECT_THAT(ParseTokenFile("# ops tokens\n\n  alpha  \r\nbeta\n#gamma\n\t\n"),
              ElementsAre("alpha", "beta"));
  EXPECT_THAT(ParseTokenFile(""), IsEmpty());
  EXPECT_THAT(ParseTokenFile("# only a comment\n"), IsEmpty());
}

TEST(ParseTokenList, SplitsOnCommasAndDropsEmptyEntries) {
  EXPECT_THAT(ParseTokenList(" a, b ,,c,"), ElementsAre("a", "b", "c"));
  EXPECT_THAT(ParseTokenList(""), IsEmpty());
  EXPECT_THAT(ParseTokenList(" , "), IsEmpty());
}

TEST(LoadAuthTokens, JoinsTheFileAndTheEnvironment) {
  const std::string path = ::testing::TempDir() + "/tokens.txt";
  std::ofstream(path) << "# comment\nfile-token\n";
  absl::StatusOr<std::vector<std::string>> tokens =
      LoadAuthTokens(path, "env-a,env-b");
  ASSERT_TRUE(tokens.ok()) << tokens.status();
  EXPECT_THAT(*tokens, ElementsAre("env-a", "env-b", "file-token"));
}

TEST(LoadAuthTokens, AMissingOrEmptyFileIsAnErrorNamingTheFlag) {
  absl::StatusOr<std::vector<std::string>> missing =
      LoadAuthTokens("/nonexistent/tokens", std::nullopt);
  ASSERT_FALSE(missing.ok());
  EXPECT_THAT(missing.status().message(), HasSubstr("--auth_tokens_file"));
  EXPECT_THAT(missing.status().message(), HasSubstr("/nonexistent/tokens"));

  const std::string path = ::testing::TempDir() + "/empty-tokens.txt";
  std::ofstream(path) << "# nothing here\n\n";
  absl::StatusOr<std::vector<std::string>> empty =
      LoadAuthTokens(path, std::nullopt);
  ASSERT_FALSE(empty.ok());
  EXPECT_EQ(empty.status().code(), absl::StatusCode::kInvalidArgument);
  EXPECT_THAT(empty.status().message(), HasSubstr("holds no token"));
}

TEST(LoadAuthTokens, AVariableThatHoldsNoTokenIsAnErrorNamingIt) {
  for (const char* value : {"", ",", " , ", " ,, "}) {
    absl::StatusOr<std::vector<std::string>> tokens = LoadAuthTokens("", value);
    ASSERT_FALSE(tokens.ok()) << "'" << value << "'";
    EXPECT_EQ(tokens.status().code(), absl::StatusCode::kInvalidArgument);
    EXPECT_THAT(tokens.status().message(), HasSubstr("RADISH_AUTH_TOKENS"));
    EXPECT_THAT(tokens.status().message(), HasSubstr("no token"));
  }
  // Not set at all: no authentication.
  absl::StatusOr<std::vector<std::string>> none =
      LoadAuthTokens("", std::nullopt);
  ASSERT_TRUE(none.ok()) << none.status();
  EXPECT_THAT(*none, IsEmpty());
}

TEST(ConstantTimeEquals, ComparesLengthAndEveryByte) {
  EXPECT_TRUE(ConstantTimeEquals("secret", "secret"));
  EXPECT_TRUE(ConstantTimeEquals("", ""));
  EXPECT_FALSE(ConstantTimeEquals("secret", "secreT"));
  EXPECT_FALSE(ConstantTimeEquals("secret", "Secret"));
  EXPECT_FALSE(ConstantTimeEquals("secret", "secret2"));
  EXPECT_FALSE(ConstantTimeEquals("secret2", "secret"));
  EXPECT_FALSE(ConstantTimeEquals("secret", ""));
  EXPECT_FALSE(ConstantTimeEquals("", "x"));
  // A prefix padded with NULs must not pass for the token.
  EXPECT_FALSE(ConstantTimeEquals(std::string("ab\0", 3), "ab"));
}

TEST(BearerTokenChecker, WithoutTokensEveryCallPasses) {
  BearerTokenChecker checker({});
  EXPECT_FALSE(checker.enabled());
  EXPECT_TRUE(checker.Check(Metadata()).ok());
}

TEST(BearerTokenChecker, MissingWrongAndRightTokens) {
  BearerTokenChecker checker({"t1", "t2"});
  ASSERT_TRUE(checker.enabled());

  absl::Status missing = checker.Check(Metadata());
  EXPECT_EQ(missing.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_THAT(missing.message(), HasSubstr("authorization: Bearer"));

  const std::string wrong_scheme = "Basic dDE=";
  absl::Status basic = checker.Check(Metadata{{"authorization", wrong_scheme}});
  EXPECT_EQ(basic.code(), absl::StatusCode::kUnauthenticated);
  EXPECT_THAT(basic.message(), HasSubstr("'Bearer <token>'"));

  for (const std::string bad :
       {"Bearer t3", "Bearer t", "Bearer t1 ", "Bearer ", "Bearer t1t2"}) {
    absl::Status s = checker.Check(Metadata{{"authorization", bad}});
    EXPECT_EQ(s.code(), absl::StatusCode::kUnauthenticated) << bad;
    EXPECT_THAT(s.message(), HasSubstr("not one this server accepts")) << bad;
  }
  for (const std::string good : {"Bearer t1", "Bearer t2", "bearer t2"}) {
    EXPECT_TRUE(checker.Check(Metadata{{"authorization", good}}).ok()) << good;
  }
}

}  // namespace
}  // namespace radish
