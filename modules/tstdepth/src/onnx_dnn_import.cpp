// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The module's ONNX nodes renamed for cv::dnn's importer (see onnx_dnn_import.hpp for why).
#include "precomp.hpp"
#include "onnx_dnn_import.hpp"
#include "onnx_fields.hpp"
#include "protobuf_wire.hpp"

namespace cv { namespace tstdepth {

using namespace onnx_field;

namespace {

const char* const kModuleDomain = "tstdepth";

std::string nodeDomain(WireReader node)
{
    std::string domain;
    while (!node.atEnd())
    {
        const uint64 tag = node.varint();
        if ((tag >> 3) == kNodeDomain && (tag & 7) == 2)
            domain = node.bytes();
        else
            node.skip((int)(tag & 7));
    }
    return domain;
}

// A NodeProto of the module's domain, re-encoded with op_type "tstdepth.<op>" and no domain.
std::string renameNode(WireReader node)
{
    if (nodeDomain(node) != kModuleDomain)
        return node.rest();
    std::string out;
    while (!node.atEnd())
    {
        const char* start = node.pos();
        const uint64 tag = node.varint();
        const int field = (int)(tag >> 3), wireType = (int)(tag & 7);
        if (field == kNodeOpType && wireType == 2)
            appendLengthDelimited(out, kNodeOpType, std::string(kModuleDomain) + "." + node.bytes());
        else if (field == kNodeDomain && wireType == 2)
            node.bytes();  // dropped: the default domain
        else
        {
            node.skip(wireType);
            out.append(start, node.pos());
        }
    }
    return out;
}

// Copies a message field by field, passing the length-delimited `field` through `rewrite`.
template <typename Rewrite>
std::string rewriteField(WireReader message, int field, Rewrite rewrite)
{
    std::string out;
    while (!message.atEnd())
    {
        const char* start = message.pos();
        const uint64 tag = message.varint();
        const int f = (int)(tag >> 3), wireType = (int)(tag & 7);
        if (f == field && wireType == 2)
            appendLengthDelimited(out, field, rewrite(message.submessage()));
        else
        {
            message.skip(wireType);
            out.append(start, message.pos());
        }
    }
    return out;
}

}  // namespace

std::string moveModuleOpsToDefaultDomain(const std::string& data, const std::string& path)
{
    const WireReader model(data.data(), data.data() + data.size(), path);
    return rewriteField(model, kModelGraph,
                        [](WireReader graph) { return rewriteField(graph, kGraphNode, renameNode); });
}

}}  // namespace cv::tstdepth
