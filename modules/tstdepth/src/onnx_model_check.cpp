// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What an ONNX file must satisfy before cv::dnn's importer sees it (onnx_model_check.hpp).
#include "precomp.hpp"
#include "onnx_model_check.hpp"
#include "onnx_fields.hpp"

#include <set>
#include <string>
#include <vector>

namespace cv { namespace tstdepth {

using namespace onnx_field;

namespace {

// Bytes per element of an ONNX TensorProto.DataType (0: not a fixed-size type).
int elementBytes(int64 dataType)
{
    switch (dataType)
    {
    case 2:
    case 3:
    case 9: return 1;  // uint8, int8, bool
    case 4:
    case 5:
    case 10:
    case 16: return 2;  // uint16, int16, float16, bfloat16
    case 1:
    case 6:
    case 12: return 4;  // float, int32, uint32
    case 7:
    case 11:
    case 13: return 8;  // int64, double, uint64
    default: return 0;
    }
}

/** A TensorProto's declared shape must agree with the data it holds. OpenCV 4.6's ONNX importer
 *  copies prod(dims) elements out of raw_data / float_data / ... without checking their length,
 *  so a file whose tensor claims more elements than it stores makes cv::dnn read past a heap
 *  buffer (found by test/fuzz/fuzz_model_loading). Reject such files here, before cv::dnn sees them. */
std::string checkTensor(WireReader tensor)  // returns the tensor's name
{
    std::string name;
    int64 dataType = 0;
    double elements = 1;
    std::vector<long long> dims;
    uint64 rawBytes = 0, typedCount = 0;
    bool hasRaw = false, hasTyped = false, external = false;
    while (!tensor.atEnd())
    {
        const uint64 tag = tensor.varint();
        const int field = (int)(tag >> 3), wt = (int)(tag & 7);
        if (field == kTensorDims && wt == 0)  // unpacked
        {
            dims.push_back((long long)tensor.varint());
        }
        else if (field == kTensorDims && wt == 2)  // packed
        {
            WireReader packed = tensor.submessage();
            while (!packed.atEnd())
                dims.push_back((long long)packed.varint());
        }
        else if (field == kTensorDataType && wt == 0)
            dataType = (int64)tensor.varint();
        else if (field == kTensorName && wt == 2)
            name = tensor.bytes();
        else if (field == kTensorRawData && wt == 2)
        {
            hasRaw = true;
            rawBytes = tensor.bytes().size();
        }
        else if (field == kTensorDataLocation && wt == 0)
            external = tensor.varint() == 1;
        else if (field == kTensorFloatData)
        {
            hasTyped = true;
            typedCount += tensor.countRepeated(wt, 4);
        }
        else if (field == kTensorDoubleData)
        {
            hasTyped = true;
            typedCount += tensor.countRepeated(wt, 8);
        }
        else if (field == kTensorInt32Data || field == kTensorInt64Data || field == kTensorUint64Data)
        {
            hasTyped = true;
            typedCount += tensor.countRepeated(wt, 0);
        }
        else
            tensor.skip(wt);
    }
    std::string shape;
    for (long long d : dims)
    {
        if (d < 0 || d > (1LL << 31))
            tensor.fail(format("tensor '%s' has a dimension of %lld", name.c_str(), d));
        elements *= (double)d;
        shape += (shape.empty() ? "" : "x") + std::to_string(d);
    }
    if (external)
        tensor.fail(format("tensor '%s' keeps its data in an external file (not supported)", name.c_str()));
    if (elements > (double)(1LL << 31))
        tensor.fail(format("tensor '%s' declares %s = %.0f elements", name.c_str(), shape.c_str(), elements));
    const int bytes = elementBytes(dataType);
    if (bytes == 0)
        return name;  // strings and unknown types: cv::dnn rejects them itself
    const uint64 n = (uint64)elements;
    // int32_data also carries the 8- and 16-bit types and float16, one element per entry.
    if (hasRaw ? rawBytes != n * (uint64)bytes : (hasTyped ? typedCount != n : n != 0))
        tensor.fail(format("tensor '%s' declares shape [%s] (%llu elements of %d bytes) but holds %llu %s",
                           name.c_str(), shape.c_str(), (unsigned long long)n, bytes,
                           (unsigned long long)(hasRaw ? rawBytes : typedCount),
                           hasRaw ? "bytes of raw data" : "typed values"));
    return name;
}

}  // namespace

// Tensors are checked where they are met; node inputs after the whole graph is read.
void checkOnnxGraph(WireReader graph)
{
    struct Node
    {
        std::vector<std::string> inputs, outputs;
        std::string opType;
    };
    std::vector<Node> nodes;
    std::set<std::string> known;  // graph inputs and initializers
    while (!graph.atEnd())
    {
        const uint64 tag = graph.varint();
        const int field = (int)(tag >> 3), wt = (int)(tag & 7);
        if (field == kGraphInitializer && wt == 2)
            known.insert(checkTensor(graph.submessage()));
        else if (field == kGraphInput && wt == 2)
        {
            WireReader info = graph.submessage();
            while (!info.atEnd())
            {
                const uint64 t = info.varint();
                if ((t >> 3) == kValueInfoName && (t & 7) == 2)
                    known.insert(info.bytes());
                else
                    info.skip((int)(t & 7));
            }
        }
        else if (field == kGraphNode && wt == 2)
        {
            WireReader node = graph.submessage();
            nodes.emplace_back();
            while (!node.atEnd())
            {
                const uint64 t = node.varint();
                if ((t >> 3) == kNodeInput && (t & 7) == 2)
                    nodes.back().inputs.push_back(node.bytes());
                else if ((t >> 3) == kNodeOutput && (t & 7) == 2)
                    nodes.back().outputs.push_back(node.bytes());
                else if ((t >> 3) == kNodeOpType && (t & 7) == 2)
                    nodes.back().opType = node.bytes();
                else if ((t >> 3) == kNodeAttribute && (t & 7) == 2)
                {
                    WireReader attr = node.submessage();
                    while (!attr.atEnd())
                    {
                        const uint64 a = attr.varint();
                        if (((a >> 3) == kAttrTensor || (a >> 3) == kAttrTensors) && (a & 7) == 2)
                            checkTensor(attr.submessage());
                        else
                            attr.skip((int)(a & 7));
                    }
                }
                else
                    node.skip((int)(t & 7));
            }
        }
        else
            graph.skip(wt);
    }
    for (size_t i = 0; i < nodes.size(); i++)
    {
        for (const std::string& in : nodes[i].inputs)
            if (!in.empty() && !known.count(in))  // "" = an omitted optional input
                graph.fail(format("node %d (%s) reads '%s', which is no graph input, initializer or "
                                  "earlier node's output",
                                  (int)i, nodes[i].opType.c_str(), in.c_str()));
        known.insert(nodes[i].outputs.begin(), nodes[i].outputs.end());
    }
}


}}  // namespace cv::tstdepth
