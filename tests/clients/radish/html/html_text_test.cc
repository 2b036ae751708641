#include "clients/radish/html/html_text.h"

#include <string>

#include "gtest/gtest.h"

namespace radish::cli {
namespace {

TEST(HtmlEscape, EscapesWhatMarkupAndAttributesTreatSpecially) {
  EXPECT_EQ(HtmlEscape("a<b>&\"c\"'d'"),
            "a&lt;b&gt;&amp;&quot;c&quot;&#39;d&#39;");
  EXPECT_EQ(HtmlEscape("plain/id_01"), "plain/id_01");
  EXPECT_EQ(HtmlEscape(""), "");
}

// RFC 4648 section 10's test vectors.
TEST(Base64Encode, MatchesTheRfcVectors) {
  EXPECT_EQ(Base64Encode(""), "");
  EXPECT_EQ(Base64Encode("f"), "Zg==");
  EXPECT_EQ(Base64Encode("fo"), "Zm8=");
  EXPECT_EQ(Base64Encode("foo"), "Zm9v");
  EXPECT_EQ(Base64Encode("foob"), "Zm9vYg==");
  EXPECT_EQ(Base64Encode("fooba"), "Zm9vYmE=");
  EXPECT_EQ(Base64Encode("foobar"), "Zm9vYmFy");
}

TEST(Base64Encode, KeepsEveryByteValue) {
  std::string all;
  for (int i = 0; i < 256; ++i) all += static_cast<char>(i);
  const std::string encoded = Base64Encode(all);
  EXPECT_EQ(encoded.size(), 344u);  // ceil(256 / 3) * 4
  EXPECT_EQ(encoded.substr(0, 8), "AAECAwQF");
  EXPECT_EQ(encoded.substr(encoded.size() - 8), "/P3+/w==");
}

TEST(DataUri, NamesTheMediaType) {
  EXPECT_EQ(PngDataUri("foo"), "data:image/png;base64,Zm9v");
  EXPECT_EQ(SvgDataUri("<svg/>"), "data:image/svg+xml;base64,PHN2Zy8+");
}

}  // namespace
}  // namespace radish::cli
