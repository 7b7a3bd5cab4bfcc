// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Protobuf wire format, as much as the ONNX checks and rewrites need: a bounds-checked reader
// (every failure a cv::Exception naming the file and the byte offset) and the two encoders.
#ifndef OPENCV_TSTDEPTH_PROTOBUF_WIRE_HPP
#define OPENCV_TSTDEPTH_PROTOBUF_WIRE_HPP

#include <opencv2/core.hpp>

#include <cstdint>
#include <string>

namespace cv { namespace tstdepth {

// A cursor over protobuf wire-format bytes; every read is bounds-checked.
class WireReader
{
public:
    WireReader(const char* begin, const char* end, const std::string& path, const char* base = nullptr)
        : p_(begin), end_(end), base_(base ? base : begin), path_(path)
    {}

    bool atEnd() const { return p_ >= end_; }
    //! Where the cursor is, and the bytes from there to the end of this message (for copying).
    const char* pos() const { return p_; }
    std::string rest() const { return std::string(p_, end_); }

    uint64 varint()
    {
        uint64 v = 0;
        for (int shift = 0; shift < 64; shift += 7)
        {
            need(1);
            const uint8_t b = (uint8_t)*p_++;
            v |= (uint64)(b & 0x7f) << shift;
            if (!(b & 0x80))
                return v;
        }
        fail("a malformed varint");
    }

    WireReader submessage()
    {
        const uint64 len = varint();
        need(len);
        WireReader sub(p_, p_ + len, path_, base_);
        p_ += len;
        return sub;
    }

    std::string bytes()
    {
        const uint64 len = varint();
        need(len);
        std::string s(p_, p_ + len);
        p_ += len;
        return s;
    }

    void skip(int wireType)
    {
        switch (wireType)
        {
        case 0: varint(); break;
        case 1:
            need(8);
            p_ += 8;
            break;
        case 2: {
            const uint64 len = varint();
            need(len);
            p_ += len;
            break;
        }
        case 5:
            need(4);
            p_ += 4;
            break;
        default: fail(format("an unknown wire type %d", wireType));
        }
    }

    // Number of elements of a repeated scalar field: packed (wire type 2: `elemBytes` > 0 fixed-size
    // elements, or varints when 0) or one unpacked element (wire types 0, 1, 5).
    uint64 countRepeated(int wireType, int elemBytes)
    {
        if (wireType != 2)
        {
            skip(wireType);
            return 1;
        }
        WireReader packed = submessage();
        if (elemBytes > 0)
            return (uint64)(packed.end_ - packed.p_) / (uint64)elemBytes;
        uint64 n = 0;
        while (!packed.atEnd())
        {
            packed.varint();
            n++;
        }
        return n;
    }

    [[noreturn]] void fail(const std::string& what) const
    {
        CV_Error(Error::StsParseError,
                 format("'%s' is not a valid ONNX model: %s at byte %lld "
                        "(truncated or corrupt file? re-export it with tools/export_onnx.py)",
                        path_.c_str(), what.c_str(), (long long)(p_ - base_)));
    }

private:
    void need(uint64 n) const
    {
        if ((uint64)(end_ - p_) < n)
            fail("data that ends early");
    }
    const char* p_;
    const char* end_;
    const char* base_;  // start of the file, for the byte offset in messages
    std::string path_;
};

inline void appendVarint(std::string& out, uint64 v)
{
    while (v >= 0x80)
    {
        out.push_back((char)(0x80 | (v & 0x7f)));
        v >>= 7;
    }
    out.push_back((char)v);
}

//! A length-delimited field (wire type 2): tag, length, payload.
inline void appendLengthDelimited(std::string& out, int field, const std::string& payload)
{
    appendVarint(out, ((uint64)field << 3) | 2);
    appendVarint(out, payload.size());
    out += payload;
}

}}  // namespace cv::tstdepth

#endif
