// The private JSON reading helper shared by the trajectory and profile readers.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "test_support.hpp"
#include "trackstation/formats/json_reader.hpp"

namespace ts::formats::detail {
namespace {

using test::expect_format_error;

const std::string kFile = "mem.json";

JsonObject object_of(const char* json) {
  return JsonObject(parse_json_object(QByteArray(json), kFile), "$", &kFile);
}

TEST(JsonReader, LineColumnFromOffset) {
  const QByteArray text("{\n  \"a\": 1,\n  \"b\": x\n}");
  EXPECT_EQ(line_column(text, 0), "line 1, column 1");
  EXPECT_EQ(line_column(text, 2), "line 2, column 1");
  EXPECT_EQ(line_column(text, 19), "line 3, column 8");
  // Column counts characters, not UTF-8 bytes.
  EXPECT_EQ(line_column(QByteArray("\"\xC3\xA9\xC3\xA9\" x"), 6), "line 1, column 5");
}

TEST(JsonReader, SyntaxErrorNamesLineAndColumn) {
  const auto e =
      expect_format_error([] { parse_json_object(QByteArray("{\n  \"a\": 1,\n  \"b\": x\n}"), kFile); });
  EXPECT_EQ(e.file(), kFile);
  EXPECT_TRUE(test::contains(e.where(), "line 3, column ")) << e.where();
  EXPECT_TRUE(test::contains(e.reason(), "not valid JSON")) << e.reason();
}

TEST(JsonReader, TopLevelMustBeAnObject) {
  EXPECT_ERROR_AT(expect_format_error([] { parse_json_object(QByteArray("[1, 2]"), kFile); }), "$",
                  "must be a JSON object, got an array");
}

TEST(JsonReader, TypedGettersCheckTypes) {
  const JsonObject o =
      object_of(R"({"n": 1.5, "s": "text", "o": {"k": 2}, "a": [{"k": 1}, 3], "i": 7, "b": true})");
  EXPECT_EQ(o.number("n"), 1.5);
  EXPECT_EQ(o.string("s"), "text");
  EXPECT_EQ(o.object("o").number("k"), 2.0);
  EXPECT_EQ(o.object("o").path(), "$.o");
  EXPECT_EQ(o.integer("i", 1, 10), 7);
  EXPECT_FALSE(o.optional_number("missing").has_value());
  EXPECT_EQ(o.number_or("missing", 4.0), 4.0);

  EXPECT_ERROR_AT(expect_format_error([&] { o.number("s"); }), "$.s", "expected a number, got a string");
  EXPECT_ERROR_AT(expect_format_error([&] { o.number("b"); }), "$.b", "expected a number, got a boolean");
  EXPECT_ERROR_AT(expect_format_error([&] { o.string("n"); }), "$.n", "expected a string, got a number");
  EXPECT_ERROR_AT(expect_format_error([&] { o.object("a"); }), "$.a", "expected an object, got an array");
  EXPECT_ERROR_AT(expect_format_error([&] { o.array("o"); }), "$.o", "expected an array, got an object");
  EXPECT_ERROR_AT(expect_format_error([&] { o.number("missing"); }), "$.missing",
                  "missing required field 'missing'");
  EXPECT_ERROR_AT(expect_format_error([&] { o.integer("n", 1, 10); }), "$.n", "expected a whole number");
  EXPECT_ERROR_AT(expect_format_error([&] { o.integer("i", 1, 5); }), "$.i", "must be in [1, 5]");

  const JsonArray a = o.array("a");
  EXPECT_EQ(a.size(), 2);
  EXPECT_EQ(a.object_at(0).path(), "$.a[0]");
  EXPECT_ERROR_AT(expect_format_error([&] { a.object_at(1); }), "$.a[1]", "expected an object, got a number");
}

TEST(JsonReader, RejectsNonFiniteNumbers) {
  // JSON text cannot spell inf/nan (and Qt 6.4 rejects 1e999 as "illegal number"), but a
  // QJsonObject built in memory can hold them; the getters must still refuse.
  QJsonObject raw;
  raw.insert("inf", std::numeric_limits<double>::infinity());
  raw.insert("nan", std::numeric_limits<double>::quiet_NaN());
  const JsonObject o(raw, "$", &kFile);
  if (raw.value("inf").isDouble()) {
    EXPECT_ERROR_AT(expect_format_error([&] { o.number("inf"); }), "$.inf",
                    "must be a finite number (got inf)");
  }
  if (raw.value("nan").isDouble()) {
    EXPECT_ERROR_AT(expect_format_error([&] { o.number("nan"); }), "$.nan",
                    "must be a finite number (got nan)");
  }
  // And 1e999 in text is a syntax error with a position.
  const auto e = expect_format_error([] { parse_json_object(QByteArray("{\"x\": 1e999}"), kFile); });
  EXPECT_EQ(e.where(), "line 1, column 12");
}

TEST(JsonReader, UnknownKeysAreRejectedWithTheAcceptedList) {
  const JsonObject o = object_of(R"({"duration_s": 1, "durtion_s": 2})");
  EXPECT_NO_THROW(o.allow_only({"duration_s", "durtion_s"}));
  EXPECT_ERROR_AT(expect_format_error([&] {
                    o.allow_only({"duration_s", "distance_m"});
                  }),
                  "$.durtion_s", "unknown field 'durtion_s' (accepted: duration_s, distance_m)");
}

TEST(JsonReader, RangeChecks) {
  const JsonObject o = object_of("{}");
  EXPECT_EQ(o.positive("k", 1.0), 1.0);
  EXPECT_ERROR_AT(expect_format_error([&] { o.positive("k", 0.0); }), "$.k", "must be > 0 (got 0)");
  EXPECT_ERROR_AT(expect_format_error([&] { o.positive("k", -2.5); }), "$.k", "must be > 0 (got -2.5)");
  EXPECT_EQ(o.non_negative("k", 0.0), 0.0);
  EXPECT_ERROR_AT(expect_format_error([&] { o.non_negative("k", -1.0); }), "$.k", "must be >= 0");
  EXPECT_ERROR_AT(expect_format_error([&] { o.nonzero("k", 0.0); }), "$.k", "must not be zero");
  EXPECT_EQ(o.fraction("k", 0.0), 0.0);
  EXPECT_ERROR_AT(expect_format_error([&] { o.fraction("k", 1.0); }), "$.k", "must be in [0, 1)");
}

TEST(JsonReader, AlternativesAndAngles) {
  EXPECT_NEAR(*object_of(R"({"a_deg": 90})").angle("a", true), std::numbers::pi / 2, 1e-15);
  EXPECT_EQ(*object_of(R"({"a_rad": 0.5})").angle("a", true), 0.5);
  EXPECT_FALSE(object_of("{}").angle("a", false).has_value());
  EXPECT_ERROR_AT(expect_format_error([] { object_of(R"({"a_rad": 1, "a_deg": 2})").angle("a", false); }),
                  "$.a_deg", "give either 'a_rad' or 'a_deg', not both");
  EXPECT_ERROR_AT(expect_format_error([] { object_of("{}").angle("a", true); }), "$",
                  "give 'a_rad' or 'a_deg'");
}

TEST(JsonReader, ChoiceListsTheAcceptedValues) {
  const JsonObject o = object_of(R"({"direction": "sideways"})");
  EXPECT_ERROR_AT(expect_format_error([&] {
                    o.choice("direction", {"forward", "reverse"}, "direction");
                  }),
                  "$.direction", "unknown direction 'sideways' (accepted: forward, reverse)");
}

TEST(JsonReader, FileErrors) {
  const auto e = expect_format_error([] { read_file_bytes("/nonexistent/dir/file.json"); });
  EXPECT_EQ(e.file(), "/nonexistent/dir/file.json");
  EXPECT_EQ(e.where(), "");
  EXPECT_TRUE(test::contains(e.reason(), "cannot open file")) << e.reason();
  EXPECT_TRUE(test::contains(e.what(), "/nonexistent/dir/file.json: cannot open file")) << e.what();
}

}  // namespace
}  // namespace ts::formats::detail
