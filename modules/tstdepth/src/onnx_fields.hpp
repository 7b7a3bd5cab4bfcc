// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The ONNX protobuf field numbers the module reads or rewrites (onnx.proto3, ONNX 1.x; they never
// change, protobuf forbids it). One place, so that the checks and the rewrite agree.
#ifndef OPENCV_TSTDEPTH_ONNX_FIELDS_HPP
#define OPENCV_TSTDEPTH_ONNX_FIELDS_HPP

namespace cv { namespace tstdepth { namespace onnx_field {

enum Model
{
    kModelGraph = 7,
    kModelMetadataProps = 14
};
enum StringEntry
{
    kEntryKey = 1,
    kEntryValue = 2
};
enum Graph
{
    kGraphNode = 1,
    kGraphInitializer = 5,
    kGraphInput = 11
};
enum Node
{
    kNodeInput = 1,
    kNodeOutput = 2,
    kNodeOpType = 4,
    kNodeAttribute = 5,
    kNodeDomain = 7
};
enum Attribute
{
    kAttrTensor = 5,
    kAttrTensors = 10
};
enum ValueInfo
{
    kValueInfoName = 1
};
enum Tensor
{
    kTensorDims = 1,
    kTensorDataType = 2,
    kTensorFloatData = 4,
    kTensorInt32Data = 5,
    kTensorInt64Data = 7,
    kTensorName = 8,
    kTensorRawData = 9,
    kTensorDoubleData = 10,
    kTensorUint64Data = 11,
    kTensorDataLocation = 14
};

}}}  // namespace cv::tstdepth::onnx_field

#endif
