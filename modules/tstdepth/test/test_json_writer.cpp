// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The JSON writer of the tools' reports (samples/json_writer.hpp) against hand-written documents:
// RFC 8259 escapes, the layout, numbers, and misuse as cv::Exception.
#include "test_precomp.hpp"
#include "../samples/json_writer.hpp"
#include <limits>

namespace opencv_test { namespace {

using tstdepth_samples::JsonWriter;

TEST(Tstdepth_JsonWriter, escapes_quotes_backslashes_and_control_characters)
{
    // The apostrophe stays as it is (OpenCV 4.6's FileStorage writes \' , which JSON refuses);
    // UTF-8 bytes pass through.
    EXPECT_EQ(JsonWriter::escape("O'Brien \"q\" a\\b\n\t\r\x01\x1f \xc3\xa9"),
              "O'Brien \\\"q\\\" a\\\\b\\n\\t\\r\\u0001\\u001f \xc3\xa9");
    EXPECT_EQ(JsonWriter::escape(""), "");
}

TEST(Tstdepth_JsonWriter, writes_the_documented_layout)
{
    JsonWriter w;
    w.beginObject()
        .value("name", "a \"b\"")
        .value("count", 3)
        .value("big", 18446744073709551615ull)
        .value("ok", true)
        .beginArray("xy", true)
        .element(JsonWriter::fixed(1.5, 2))
        .element(JsonWriter::fixed(-2, 1))
        .end()
        .beginArray("rows");
    w.beginObject(std::string(), true).value("k", "v").beginArray("n").element(1).element(2).end().end();
    w.beginArray().end();
    w.end().end();
    EXPECT_EQ(w.str(), "{\n"
                       "  \"name\": \"a \\\"b\\\"\",\n"
                       "  \"count\": 3,\n"
                       "  \"big\": 18446744073709551615,\n"
                       "  \"ok\": true,\n"
                       "  \"xy\": [1.50, -2.0],\n"
                       "  \"rows\": [\n"
                       "    {\"k\": \"v\", \"n\": [1, 2]},\n"
                       "    []\n"
                       "  ]\n"
                       "}\n");
}

TEST(Tstdepth_JsonWriter, numbers_and_non_finite_values)
{
    JsonWriter w;
    w.beginArray(std::string(), true)
        .element(JsonWriter::significant(0.1))
        .element(JsonWriter::significant(2.0 / 3.0, 4))
        .element(JsonWriter::fixed(1234.56789, 3))
        .element(JsonWriter::significant(std::numeric_limits<double>::quiet_NaN()))
        .element(JsonWriter::fixed(-std::numeric_limits<double>::infinity(), 2))
        .element(-7)
        .end();
    EXPECT_EQ(w.str(), "[0.1, 0.6667, 1234.568, null, null, -7]\n");
    JsonWriter big;
    big.beginArray().element(JsonWriter::fixed(1e300, 1)).end();
    EXPECT_EQ(std::stod(big.str().substr(big.str().find('1'))), 1e300);  // all 301 digits, not cut
}

TEST(Tstdepth_JsonWriter, misuse_is_an_exception)
{
    {
        JsonWriter w;
        w.beginObject();
        EXPECT_THROW(w.element(1), cv::Exception);  // an object member needs a key
        EXPECT_THROW(w.str(), cv::Exception);  // the object is still open
    }
    {
        JsonWriter w;
        w.beginArray();
        EXPECT_THROW(w.value("k", 1), cv::Exception);  // array elements have no key
        w.end();
        EXPECT_THROW(w.end(), cv::Exception);  // nothing left to close
        EXPECT_THROW(w.element(2), cv::Exception);  // one top-level value only
    }
}

}}  // namespace
