// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The exported model's metadata_props, read from the protobuf wire format after the graph checks.
#include "precomp.hpp"
#include "onnx_metadata.hpp"
#include "file_utils.hpp"
#include "onnx_fields.hpp"
#include "onnx_model_check.hpp"
#include "protobuf_wire.hpp"

namespace cv { namespace tstdepth {

using namespace onnx_field;

std::string readModelFileBytes(const std::string& path)
{
    const std::string data = detail::readWholeFile(path, "model file");
    if (data.empty())
        CV_Error(Error::StsParseError, format("model file '%s' is empty", path.c_str()));
    return data;
}

std::map<std::string, std::string> readOnnxMetadata(const std::string& path)
{
    return readOnnxMetadataFromBytes(readModelFileBytes(path), path);
}

std::map<std::string, std::string> readOnnxMetadataFromBytes(const std::string& data, const std::string& path)
{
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
                if ((t >> 3) == kEntryKey && (t & 7) == 2)
                    key = entry.bytes();
                else if ((t >> 3) == kEntryValue && (t & 7) == 2)
                    value = entry.bytes();
                else
                    entry.skip((int)(t & 7));
            }
            metadata[key] = value;
        }
        else if (field == kModelGraph && wireType == 2)
        {
            hasGraph = true;
            checkOnnxGraph(model.submessage());
        }
        else
            model.skip(wireType);
    }
    if (!hasGraph)
        model.fail("no graph");
    return metadata;
}

}}  // namespace cv::tstdepth
