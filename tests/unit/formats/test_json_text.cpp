// Strict JSON text (engine/formats/json_text): what nlohmann::json accepts
// silently or reports without a place is refused naming its field path.
#include <gtest/gtest.h>

#include "engine/formats/json_text.hpp"

namespace strapgrav {
namespace {

/// field() of the InputError that parsing `text` throws, "no error" when none.
std::string field_of(const std::string& text) {
  try {
    (void)parse_json_text(text, "doc.json");
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("doc.json"), std::string::npos) << e.what();
    return e.field();
  }
  return "no error";
}

TEST(JsonText, ParsesWhatIsValidWithComments) {
  const auto j = parse_json_text("{\"a\": [1, {\"b\": \"x\"}], // note\n \"c\": {\"a\": 2} /* a again, elsewhere */}",
                                 "doc.json");
  EXPECT_EQ(j["a"][1]["b"], "x");
  EXPECT_EQ(j["c"]["a"], 2);
}

TEST(JsonText, RefusesADuplicateKeyNamingIt) {
  EXPECT_EQ(field_of(R"({"a":1,"a":2})"), "a");
  EXPECT_EQ(field_of(R"({"a":[{"x":1},{"y":1,"y":2}]})"), "a[1].y");
  EXPECT_EQ(field_of(R"({"a":{"b":1},"c":{"b":1}})"), "no error");
}

TEST(JsonText, RefusesNulInStringsAndKeys) {
  EXPECT_EQ(field_of(R"({"org":"orgA\u0000evil"})"), "org");
  EXPECT_EQ(field_of(R"({"list":["ok","x\u0000"]})"), "list[1]");
  EXPECT_EQ(field_of(R"({"k\u0000":1})"), "k\\u0000");  // written out: what() is a C string
}

TEST(JsonText, RefusesANumberBeyondDoubleRangeNamingIt) {
  EXPECT_EQ(field_of(R"({"lever_arm_m":[0,1e999,0]})"), "lever_arm_m[1]");
  EXPECT_EQ(field_of(R"({"a":{"g":-1e999}})"), "a.g");
  EXPECT_EQ(field_of("1e999"), "");  // the top level: the message names the document
  EXPECT_EQ(field_of(R"({"a":1e308})"), "no error");
}

TEST(JsonText, ASyntaxErrorNamesTheDocument) {
  EXPECT_EQ(field_of("{\"a\":\"\xff\"}"), "");
  EXPECT_EQ(field_of("{\"a\":"), "");
}

}  // namespace
}  // namespace strapgrav
