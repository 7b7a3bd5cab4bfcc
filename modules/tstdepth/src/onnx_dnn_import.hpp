// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_ONNX_DNN_IMPORT_HPP
#define OPENCV_TSTDEPTH_ONNX_DNN_IMPORT_HPP

#include <string>

namespace cv { namespace tstdepth {

/** The model's bytes with the module's custom nodes moved from the "tstdepth" domain to the
 *  default one under their registered layer names ("tstdepth.SharedTokenAttention"), which is how
 *  cv::dnn's importer then finds them. Done because OpenCV 4.6's importer prints a warning for
 *  every node of a domain it has no table for (~33 per TST model) on the host application's
 *  stderr, while a node of the default domain with an unknown type goes to the registered layers
 *  silently. Only NodeProto.op_type and .domain of the main graph's nodes change; every other byte
 *  is copied. `data` must have passed readOnnxMetadataFromBytes() (a well-formed model). */
std::string moveModuleOpsToDefaultDomain(const std::string& data, const std::string& path);

}}  // namespace cv::tstdepth

#endif
