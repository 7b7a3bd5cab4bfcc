// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "precomp.hpp"
#include "onnx_metadata.hpp"

#include <fstream>

namespace cv { namespace tstdepth {

namespace {

// A cursor over protobuf wire-format bytes; every read is bounds-checked.
class WireReader
{
public:
    WireReader(const char* begin, const char* end, const std::string& path, const char* base = nullptr)
        : p_(begin), end_(end), base_(base ? base : begin), path_(path) {}

    bool atEnd() const { return p_ >= end_; }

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
        case 1: need(8); p_ += 8; break;
        case 2: { const uint64 len = varint(); need(len); p_ += len; break; }
        case 5: need(4); p_ += 4; break;
        default: fail(format("an unknown wire type %d", wireType));
        }
    }

    [[noreturn]] void fail(const std::string& what) const
    {
        CV_Error(Error::StsParseError, format("'%s' is not a valid ONNX model: %s at byte %lld "
                 "(truncated or corrupt file? re-export it with tools/export_onnx.py)", path_.c_str(),
                 what.c_str(), (long long)(p_ - base_)));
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

enum { kModelGraph = 7, kModelMetadataProps = 14, kEntryKey = 1, kEntryValue = 2 };

} // namespace

std::map<std::string, std::string> readOnnxMetadata(const std::string& path)
{
    std::ifstream file(path, std::ios::binary);
    if (!file)
        CV_Error(Error::StsObjectNotFound, format("cannot open model file '%s'", path.c_str()));
    const std::string data((std::istreambuf_iterator<char>(file)), std::istreambuf_iterator<char>());
    if (data.empty())
        CV_Error(Error::StsParseError, format("model file '%s' is empty", path.c_str()));

    std::map<std::string, std::string> metadata;
    bool hasGraph = false;
    WireReader model(data.data(), data.data() + data.size(), path);
    while (!model.atEnd())
    {
        const uint64 tag = model.varint();
        const int field = (int)(tag >> 3), wireType = (int)(tag & 7);
        if (field == 0)
            model.fail("field number 0");
        if (field == kModelMetadataProps && wireType == 2)
        {
            WireReader entry = model.submessage();
            std::string key, value;
            while (!entry.atEnd())
            {
                const uint64 t = entry.varint();
                if ((t >> 3) == kEntryKey && (t & 7) == 2) key = entry.bytes();
                else if ((t >> 3) == kEntryValue && (t & 7) == 2) value = entry.bytes();
                else entry.skip((int)(t & 7));
            }
            metadata[key] = value;
        }
        else
        {
            hasGraph |= (field == kModelGraph && wireType == 2);
            model.skip(wireType);
        }
    }
    if (!hasGraph)
        model.fail("no graph");
    return metadata;
}

}} // namespace cv::tstdepth
