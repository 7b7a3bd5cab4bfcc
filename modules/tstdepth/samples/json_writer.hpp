// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// A small JSON writer for the tools' reports (tstdepth_eval --json, tstdepth_synth's metadata).
// Why not cv::FileStorage(FORMAT_JSON): OpenCV 4.6 writes an apostrophe as \' (not JSON: Python's
// json module refuses the file) and writes the string "\"x\"" as "x" (the quotes are dropped), and
// the asset credits the generator writes are free text. This writer escapes per RFC 8259: the
// quote, the backslash and control characters; other bytes (UTF-8) pass through.
#ifndef OPENCV_TSTDEPTH_SAMPLES_JSON_WRITER_HPP
#define OPENCV_TSTDEPTH_SAMPLES_JSON_WRITER_HPP

#include <opencv2/core.hpp>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

namespace tstdepth_samples {

class JsonWriter
{
public:
    // A number printed with printf's %.<precision>g, or with <decimals> after the point.
    struct Number
    {
        double value;
        int digits;
        bool fixed;
    };
    static Number significant(double v, int digits = 9) { return Number{v, digits, false}; }
    static Number fixed(double v, int decimals) { return Number{v, decimals, true}; }

    static std::string escape(const std::string& s)
    {
        std::string r;
        r.reserve(s.size() + 2);
        for (unsigned char c : s)
        {
            if (c == '"' || c == '\\')
            {
                r += '\\';
                r += char(c);
            }
            else if (c == '\n')
                r += "\\n";
            else if (c == '\t')
                r += "\\t";
            else if (c == '\r')
                r += "\\r";
            else if (c < 0x20)
            {
                char b[8];
                std::snprintf(b, sizeof(b), "\\u%04x", c);
                r += b;
            }
            else
                r += char(c);
        }
        return r;
    }

    // Containers. An inline one keeps all its members on one line; nested containers of an
    // inline container are inline too.
    JsonWriter& beginObject(const std::string& key = std::string(), bool inlined = false)
    {
        return open(key, '{', inlined);
    }
    JsonWriter& beginArray(const std::string& key = std::string(), bool inlined = false)
    {
        return open(key, '[', inlined);
    }
    JsonWriter& end()
    {
        CV_Assert(!stack_.empty());
        const Level level = stack_.back();
        stack_.pop_back();
        if (level.members > 0 && !level.inlined)
            newline(stack_.size());
        out_ += level.close;
        if (stack_.empty())
            out_ += '\n';
        return *this;
    }

    // Members (a key inside objects, none inside arrays).
    JsonWriter& value(const std::string& key, const std::string& v)
    {
        return raw(key, "\"" + escape(v) + "\"");
    }
    JsonWriter& value(const std::string& key, const char* v) { return value(key, std::string(v)); }
    JsonWriter& value(const std::string& key, bool v) { return raw(key, v ? "true" : "false"); }
    JsonWriter& value(const std::string& key, int v) { return raw(key, std::to_string(v)); }
    JsonWriter& value(const std::string& key, long long v) { return raw(key, std::to_string(v)); }
    JsonWriter& value(const std::string& key, unsigned long long v) { return raw(key, std::to_string(v)); }
    // JSON has no NaN or infinity: they are written as null.
    JsonWriter& value(const std::string& key, Number v)
    {
        if (!std::isfinite(v.value))
            return raw(key, "null");
        const char* format = v.fixed ? "%.*f" : "%.*g";
        std::string text((size_t)std::snprintf(nullptr, 0, format, v.digits, v.value), '\0');
        std::snprintf(&text[0], text.size() + 1, format, v.digits, v.value);  // %f of 1e300 is 300+ digits
        return raw(key, text);
    }
    template <typename T>
    JsonWriter& element(const T& v)
    {
        return value(std::string(), v);
    }

    // The document; every container must be closed.
    const std::string& str() const
    {
        CV_Assert(stack_.empty() && "JsonWriter: a container is still open");
        return out_;
    }

private:
    struct Level
    {
        char close;
        bool isObject;
        bool inlined;
        int members;
    };

    void newline(size_t depth)
    {
        out_ += '\n';
        out_.append(2 * depth, ' ');
    }

    // Writes the separator and the key of the next member of the innermost container.
    void member(const std::string& key)
    {
        if (stack_.empty())
        {
            CV_Assert(key.empty() && out_.empty() && "JsonWriter: one top-level value only");
            return;
        }
        Level& level = stack_.back();
        CV_Assert(level.isObject != key.empty() && "JsonWriter: objects take keys, arrays do not");
        if (level.members++ > 0)
            out_ += level.inlined ? ", " : ",";
        if (!level.inlined)
            newline(stack_.size());
        if (!key.empty())
            out_ += "\"" + escape(key) + "\": ";
    }

    JsonWriter& raw(const std::string& key, const std::string& text)
    {
        member(key);
        out_ += text;
        return *this;
    }

    JsonWriter& open(const std::string& key, char bracket, bool inlined)
    {
        member(key);
        out_ += bracket;
        const bool parentInlined = !stack_.empty() && stack_.back().inlined;
        stack_.push_back(Level{bracket == '{' ? '}' : ']', bracket == '{', inlined || parentInlined, 0});
        return *this;
    }

    std::string out_;
    std::vector<Level> stack_;
};

}  // namespace tstdepth_samples

#endif
