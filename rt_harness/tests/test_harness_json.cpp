// The JSON writer: escaping, numbers, structure, and misuse.

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

#include <gtest/gtest.h>

#include <veloce/harness/json_writer.hpp>

namespace vh = veloce::harness;

TEST(Json, EscapesQuotesBackslashesAndControlCharacters) {
  EXPECT_EQ(vh::json_escape("a\"b\\c"), "a\\\"b\\\\c");
  EXPECT_EQ(vh::json_escape("x\ny\tz\r"), "x\\ny\\tz\\r");
  EXPECT_EQ(vh::json_escape(std::string("\x01", 1)), "\\u0001");
  EXPECT_EQ(vh::json_escape("µs"), "µs");
}

TEST(Json, NumbersRoundTripAndNonFiniteIsNull) {
  EXPECT_EQ(vh::json_number(0.1), "0.1");
  EXPECT_EQ(vh::json_number(100.0), "100");
  EXPECT_EQ(vh::json_number(-2.5e-7), "-2.5e-07");
  EXPECT_EQ(std::stod(vh::json_number(1.0 / 3.0)), 1.0 / 3.0);
  EXPECT_EQ(vh::json_number(std::numeric_limits<double>::quiet_NaN()), "null");
  EXPECT_EQ(vh::json_number(std::numeric_limits<double>::infinity()), "null");
}

TEST(Json, CompactDocument) {
  std::ostringstream s;
  vh::JsonWriter w(s, 0);
  w.begin_object().field("a", 1).field("b", "x").key("c").begin_array(true).value(1.5).value(true).null().end_array();
  w.key("d").begin_object().end_object().key("e").raw("{\"k\":2}").field("f", std::numeric_limits<double>::quiet_NaN());
  w.field("g", static_cast<unsigned long long>(18446744073709551615ULL)).field("h", -3L).end_object();
  EXPECT_TRUE(w.done());
  EXPECT_EQ(s.str(),
            "{\"a\":1,\"b\":\"x\",\"c\":[1.5, true, null],\"d\":{},\"e\":{\"k\":2},\"f\":null,"
            "\"g\":18446744073709551615,\"h\":-3}");
}

TEST(Json, IndentedDocument) {
  std::ostringstream s;
  vh::JsonWriter w(s, 2);
  w.begin_object().field("a", 1).key("b").begin_array().value(2).value(3).end_array().end_object();
  EXPECT_EQ(s.str(), "{\n  \"a\": 1,\n  \"b\": [\n    2,\n    3\n  ]\n}");
}

TEST(Json, MisuseThrowsLogicError) {
  std::ostringstream s;
  vh::JsonWriter a(s);
  a.begin_object();
  EXPECT_THROW(a.value(1), std::logic_error);  // no key
  vh::JsonWriter b(s);
  EXPECT_THROW(b.key("x"), std::logic_error);  // not in an object
  vh::JsonWriter c(s);
  c.begin_array();
  EXPECT_THROW(c.end_object(), std::logic_error);
  vh::JsonWriter d(s);
  d.value(1);
  EXPECT_THROW(d.value(2), std::logic_error);  // second top-level value
}
