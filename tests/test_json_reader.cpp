// The strict JSON reader (src/io/json_reader.cpp): defaults, ranges and shapes, every error an
// InputError "<file>: <pointer>: <what was expected>", unknown keys rejected by finish().
#include <gtest/gtest.h>

#include <limits>
#include <string>

#include "base/error.hpp"
#include "input_error_of.hpp"
#include "io/json_reader.hpp"

namespace psos {
namespace {

using nlohmann::json;

TEST(JsonReader, ANonObjectIsAnInputErrorNamingFileAndPointer) {
  const json a = json::array({1, 2});
  EXPECT_EQ(test::input_error_of([&] { ObjectReader(a, "/belt", "c.json"); }),
            "c.json: /belt: expected an object, got [1,2]");
  EXPECT_EQ(test::input_error_of([&] { ObjectReader(a, "", "c.json"); }),
            "c.json: /: expected an object, got [1,2]");
}

TEST(JsonReader, NumberOrReturnsTheValueOrTheDefaultAndWritesTheDefaultIntoTheResolved) {
  const json doc = {{"given", 0.25}};
  json resolved = doc;
  ObjectReader r(doc, "/belt", "c.json", &resolved);
  EXPECT_EQ(r.number_or("given", 9.0, Range{0, 1}), 0.25);
  EXPECT_EQ(r.number_or("absent", 0.75, Range{0, 1}), 0.75);
  EXPECT_EQ(resolved, (json{{"given", 0.25}, {"absent", 0.75}}));
  r.finish();  // both keys are known now
}

// A key that is a word or a value ("by_occupant" or a number): absent means the word, written
// into the resolved document; any other string or value is left to the caller.
TEST(JsonReader, IsKeywordIsTrueForTheWordOrAnAbsentKeyAndWritesTheWordAsTheDefault) {
  const json doc = {{"word", "by_occupant"}, {"number", 0.06}, {"other", "by_occupnt"}};
  json resolved = doc;
  ObjectReader r(doc, "/belt/upper_anchor", "c.json", &resolved);
  EXPECT_TRUE(r.is_keyword("word", "by_occupant"));
  EXPECT_FALSE(r.is_keyword("number", "by_occupant"));
  EXPECT_FALSE(r.is_keyword("other", "by_occupant"));
  EXPECT_TRUE(r.is_keyword("absent", "by_occupant"));
  EXPECT_EQ(resolved["absent"], "by_occupant");
  EXPECT_EQ(resolved["number"], 0.06);  // a given value is left as it is
  r.finish();  // every key is known now
}

TEST(JsonReader, NumberOutsideItsRangeNamesThePointerAndTheRange) {
  const json doc = {{"mu", 2.0}, {"k", 0.0}, {"s", "x"}, {"n", -1}};
  ObjectReader r(doc, "/belt/b2", "c.json");
  EXPECT_EQ(test::input_error_of([&] {
              r.number_or("mu", 0.1, Range{0, 1});
            }),
            "c.json: /belt/b2/mu: expected a number in [0, 1], got 2.0");
  EXPECT_EQ(test::input_error_of([&] { r.number("k", kPositive); }),
            "c.json: /belt/b2/k: expected a positive number, got 0.0");
  EXPECT_EQ(test::input_error_of([&] { r.number_or("s", 1.0); }),
            "c.json: /belt/b2/s: expected a number, got \"x\"");
  EXPECT_EQ(test::input_error_of([&] { r.number("n", kNonNegative); }),
            "c.json: /belt/b2/n: expected a non-negative number, got -1");
  EXPECT_EQ(test::input_error_of([&] {
              r.number("absent", Range{0, 1, true});
            }),
            "c.json: /belt/b2/absent: required key is missing (expected a number in (0, 1])");
}

TEST(JsonReader, RangeHasItsBoundsOpenOrClosedAndExcludesNonFiniteValues) {
  const Range closed{0, 1}, open_lo{0, 1, true};
  EXPECT_TRUE(closed.contains(0.0));
  EXPECT_TRUE(closed.contains(1.0));
  EXPECT_FALSE(closed.contains(1.0 + 1e-15));
  EXPECT_FALSE(open_lo.contains(0.0));
  EXPECT_TRUE(open_lo.contains(1e-300));
  EXPECT_TRUE(open_lo.contains(1.0));
  EXPECT_FALSE(kAnyNumber.contains(std::numeric_limits<double>::infinity()));
  EXPECT_FALSE(kAnyNumber.contains(std::numeric_limits<double>::quiet_NaN()));
  EXPECT_EQ(kAnyNumber.describe(), "a number");
}

TEST(JsonReader, RequiredNumberMissingOrNonFiniteIsAnInputErrorNamingThePointer) {
  const json doc = {{"inf", std::numeric_limits<double>::infinity()}};
  ObjectReader r(doc, "", "c.json");
  EXPECT_EQ(test::input_error_of([&] { r.number("m"); }),
            "c.json: /m: required key is missing (expected a number)");
  EXPECT_EQ(test::input_error_of([&] { r.number("inf"); }),
            "c.json: /inf: expected a number, got null");
  EXPECT_EQ(r.number("m2", 3.5), 3.5);
}

TEST(JsonReader, FinishRejectsAnUnknownKeyNamingItsPointerAndTheKnownKeys) {
  const json doc = {{"a", 1}, {"b", 2}, {"colour", "red"}};
  ObjectReader r(doc, "/belt", "c.json");
  r.number("b");
  r.number("a");
  const std::string msg = test::input_error_of([&] { r.finish(); });
  EXPECT_EQ(msg, "c.json: /belt/colour: unknown key (expected one of: a, b)");
  r.mark("colour");
  EXPECT_NO_THROW(r.finish());
}

TEST(JsonReader, FinishOfANestedObjectNamesTheNestedPointer) {
  const json doc = {{"belt", {{"webbing", {{"k", 1.0}, {"typo", 2}}}}}};
  ObjectReader root(doc, "", "c.json");
  ObjectReader webbing = root.object("belt").object("webbing");
  EXPECT_EQ(webbing.pointer(), "/belt/webbing");
  webbing.number("k");
  EXPECT_EQ(test::input_error_of([&] { webbing.finish(); }),
            "c.json: /belt/webbing/typo: unknown key (expected one of: k)");
}

TEST(JsonReader, Vec2OfAnyOtherShapeIsAnInputErrorNamingThePointer) {
  const json doc = {{"ok", {0.5, -1.0}}, {"one", {1.0}},      {"three", {1, 2, 3}},
                    {"text", "1,2"},     {"mixed", {1, "a"}}, {"obj", {{"x", 1}}}};
  ObjectReader r(doc, "/anchors", "c.json");
  EXPECT_EQ(r.vec2("ok"), Eigen::Vector2d(0.5, -1.0));
  const std::string expected =
      "expected an array of two numbers [x, z] (or [u, w] in a segment "
      "frame), got ";
  EXPECT_EQ(test::input_error_of([&] { r.vec2("one"); }),
            "c.json: /anchors/one: " + expected + "[1.0]");
  EXPECT_EQ(test::input_error_of([&] { r.vec2("three"); }),
            "c.json: /anchors/three: " + expected + "[1,2,3]");
  EXPECT_EQ(test::input_error_of([&] { r.vec2("text"); }),
            "c.json: /anchors/text: " + expected + "\"1,2\"");
  EXPECT_EQ(test::input_error_of([&] { r.vec2("mixed"); }),
            "c.json: /anchors/mixed: " + expected + "[1,\"a\"]");
  EXPECT_EQ(test::input_error_of([&] { r.vec2("obj"); }),
            "c.json: /anchors/obj: " + expected + "{\"x\":1}");
  EXPECT_EQ(test::input_error_of([&] { r.vec2("absent"); }),
            "c.json: /anchors/absent: required key is missing");
}

TEST(JsonReader, NumbersNameTheEntryThatIsOutOfRangeOrNotIncreasing) {
  const json doc = {{"x", {0.0, 0.1, 0.1}}, {"y", {1, -2}}, {"short", {1}}};
  ObjectReader r(doc, "/law", "c.json");
  EXPECT_EQ(test::input_error_of([&] { r.numbers("x", kNonNegative, 2, true); }),
            "c.json: /law/x/2: expected a value greater than the previous one (0.1): the table "
            "must be strictly increasing, got 0.1");
  EXPECT_EQ(r.numbers("x", kNonNegative, 2, false), (std::vector<double>{0.0, 0.1, 0.1}));
  EXPECT_EQ(test::input_error_of([&] { r.numbers("y", kNonNegative, 2, false); }),
            "c.json: /law/y/1: expected a non-negative number, got -2");
  EXPECT_EQ(test::input_error_of([&] { r.numbers("short", kAnyNumber, 2, false); }),
            "c.json: /law/short: expected an array of at least 2 numbers, got [1]");
}

TEST(JsonReader, IntegerAcceptsIntegralFloatsAndIntegerOrChecksItsBounds) {
  const json doc = {{"i", 3}, {"f", 4.0}, {"half", 4.5}, {"big", 12}};
  ObjectReader r(doc, "/solver", "c.json");
  EXPECT_EQ(r.integer("i"), 3);
  EXPECT_EQ(r.integer("f"), 4);
  EXPECT_EQ(test::input_error_of([&] { r.integer("half"); }),
            "c.json: /solver/half: expected an integer, got 4.5");
  EXPECT_EQ(test::input_error_of([&] { r.integer_or("big", 1, 1, 10); }),
            "c.json: /solver/big: expected an integer in [1, 10], got 12");
  EXPECT_EQ(r.integer_or("absent", 7, 1, 10), 7);
}

TEST(JsonReader, ChoiceIsTheIndexOfTheNameAndAnyOtherValueListsTheChoices) {
  const json doc = {{"m", "trapezoid"}, {"bad", "square"}};
  ObjectReader r(doc, "/pulse", "c.json");
  const std::vector<std::string> names = {"half_sine", "trapezoid"};
  EXPECT_EQ(r.choice("m", names), 1);
  EXPECT_EQ(r.choice_or("absent", "half_sine", names), 0);
  EXPECT_EQ(test::input_error_of([&] { r.choice("bad", names); }),
            "c.json: /pulse/bad: expected one of \"half_sine\", \"trapezoid\", got \"square\"");
  EXPECT_EQ(test::input_error_of([&] { r.choice("none", names); }),
            "c.json: /pulse/none: required key is missing (expected one of \"half_sine\", "
            "\"trapezoid\")");
}

TEST(JsonReader, BooleanAndStringCheckTheirTypes) {
  const json doc = {{"b", 1}, {"s", 2}, {"ok", true}};
  ObjectReader r(doc, "", "c.json");
  EXPECT_TRUE(r.boolean_or("ok", false));
  EXPECT_FALSE(r.boolean_or("absent", false));
  EXPECT_EQ(test::input_error_of([&] { r.boolean_or("b", false); }),
            "c.json: /b: expected true or false, got 1");
  EXPECT_EQ(test::input_error_of([&] { r.string("s"); }), "c.json: /s: expected a string, got 2");
  EXPECT_EQ(r.string("absent_s", std::string("dflt")), "dflt");
}

TEST(JsonReader, KeysWithSlashOrTildeAreEscapedInThePointer) {
  EXPECT_EQ(escape_pointer_token("a/b~c"), "a~1b~0c");
  const json doc = {{"a/b", "x"}};
  ObjectReader r(doc, "/outer", "c.json");
  EXPECT_EQ(r.at("a/b"), "/outer/a~1b");
  EXPECT_EQ(test::input_error_of([&] { r.number("a/b"); }),
            "c.json: /outer/a~1b: expected a number, "
            "got \"x\"");
  EXPECT_EQ(parse_pointer(r.at("a/b"), "--set").back(), "a/b");  // reads back as the same key
}

TEST(JsonReader, MalformedPointersAreInputErrorsNamingWhere) {
  EXPECT_EQ(test::input_error_of([] { parse_pointer("belt/mu", "--set"); }),
            "--set: 'belt/mu' is not a JSON pointer (expected /key/key...)");
  EXPECT_EQ(test::input_error_of([] { parse_pointer("", "--set"); }),
            "--set: '' is not a JSON pointer (expected /key/key...)");
  EXPECT_EQ(test::input_error_of([] { parse_pointer("/a~2", "--set"); }),
            "--set: '/a~2' is not a valid JSON pointer");
}

TEST(JsonReader, InputErrorsKeepTheFileAndThePointer) {
  const json doc = {{"k", "x"}};
  ObjectReader r(doc, "/belt", "c.json");
  try {
    r.number("k");
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_EQ(e.file(), "c.json");
    EXPECT_EQ(e.pointer(), "/belt/k");
  }
}

TEST(JsonReader, ElementAndDefaultedObjectCarryTheirPointersAndResolvedDocuments) {
  const json doc = {{"cases", json::array({json::object(), {{"v", 2}}})}};
  json resolved = doc;
  ObjectReader root(doc, "", "s.json", &resolved);
  ObjectReader second = root.element("cases", 1);
  EXPECT_EQ(second.pointer(), "/cases/1");
  EXPECT_EQ(second.number_or("w", 5.0), 5.0);
  EXPECT_EQ(resolved["cases"][1]["w"], 5.0);
  ObjectReader extra = root.object_or_empty("extra");
  EXPECT_EQ(extra.pointer(), "/extra");
  EXPECT_TRUE(extra.keys().empty());
  EXPECT_EQ(resolved["extra"], json::object());
  EXPECT_EQ(test::input_error_of([&] { root.object("missing"); }),
            "s.json: /missing: required key is missing");
  EXPECT_EQ(test::input_error_of([&] { root.array("cases", 3, 5); }),
            "s.json: /cases: expected an array of 3 to 5 entries, got [{},{\"v\":2}]");
}

}  // namespace
}  // namespace psos
