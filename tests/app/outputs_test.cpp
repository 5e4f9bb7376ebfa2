// stamped_json_text(): the provenance stamp of finish_outputs(), by text for files in dump(1)'s
// form, must give the bytes of parsing the file, setting the field and writing dump(1).

#include "outputs.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <string>

namespace {

using Json = nlohmann::ordered_json;

const Json kProvenance = {{"program", "lincov-mc"},
                          {"command_line", {"lincov-mc", "lincov", "a b\nc"}},
                          {"settings", {{"error_scale", 0.1}, {"empty", Json::object()}}},
                          {"list", Json::array()}};

/// The stamp by parsing (the way every file was stamped before the text path).
std::string parsed_stamp(const std::string& text) {
  Json j = Json::parse(text);
  if (!j.is_object()) j = Json{{"provenance", kProvenance}, {"data", j}};
  j["provenance"] = kProvenance;
  return j.dump(1) + "\n";
}

std::string stamp(const std::string& text) {
  return lincov_mc::app::stamped_json_text(text, kProvenance.dump());
}

TEST(StampedJson, TextPathGivesTheBytesOfTheParsedStamp) {
  const nlohmann::json doc = {
      {"engine", "lincov"},
      {"sigma", {{"rel.r[0]", {0.05773578181167023, 1e-300, 3.0, -0.0, 1.0 / 3.0}}}},
      {"nested", {{"a", {{"b", {1, 2, {{"c", "x\ny"}}}}}}, {"e", Json::object()}}},
      {"steps", 950},
      {"text", "\"provenance\": inside a string"}};
  const std::string text = doc.dump(1) + "\n";  // lincov.json's form
  EXPECT_EQ(stamp(text), parsed_stamp(text));
  EXPECT_EQ(stamp(doc.dump(2) + "\n"), parsed_stamp(text));  // parsed: re-indented
  EXPECT_EQ(stamp(doc.dump() + "\n"), parsed_stamp(text));
}

TEST(StampedJson, AnExistingFieldIsReplacedInPlace) {
  const Json doc = {{"a", 1}, {"provenance", {{"old", true}}}, {"z", 2}};
  const std::string text = doc.dump(1) + "\n";
  const std::string out = stamp(text);
  EXPECT_EQ(out, parsed_stamp(text));
  EXPECT_LT(out.find("\"provenance\""), out.find("\"z\""));
  EXPECT_EQ(out.find("\"old\""), std::string::npos);
}

// montecarlo.json carries the run's own provenance as its last field: it is replaced by text,
// with the parsed stamp's bytes, and the rest of the file is kept byte for byte (a number written
// 1.50 stays 1.50, which parsing and writing would make 1.5: the file was not re-serialized).
TEST(StampedJson, AnExistingLastFieldIsReplacedByText) {
  const Json doc = {
      {"a", {1, 2}}, {"b", {{"c", "\"provenance\": x"}}}, {"provenance", {{"old", {{"x", 1}}}}}};
  const std::string text = doc.dump(1) + "\n";
  const std::string out = stamp(text);
  EXPECT_EQ(out, parsed_stamp(text));
  EXPECT_EQ(out.find("\"old\""), std::string::npos);
  std::string unparsed = text;
  unparsed.replace(unparsed.find("  1,"), 4, "  1.50,");
  EXPECT_NE(stamp(unparsed).find("  1.50,"), std::string::npos);
  const Json only = {{"provenance", 3}};
  EXPECT_EQ(stamp(only.dump(1) + "\n"), parsed_stamp(only.dump(1) + "\n"));
}

TEST(StampedJson, NotAnObjectIsWrappedAndNotJsonIsLeftAlone) {
  const std::string array = Json::array({1, 2}).dump(1) + "\n";
  EXPECT_EQ(stamp(array), parsed_stamp(array));
  EXPECT_TRUE(stamp("not json").empty());
}

}  // namespace
