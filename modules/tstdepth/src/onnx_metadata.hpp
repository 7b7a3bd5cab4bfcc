// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_ONNX_METADATA_HPP
#define OPENCV_TSTDEPTH_ONNX_METADATA_HPP

#include <map>
#include <string>

namespace cv { namespace tstdepth {

/** Reads ModelProto.metadata_props (the key/value strings tools/export_onnx.py writes:
 *  tstdepth.variant, tstdepth.max_depth, tstdepth.mean, ...) from an ONNX file.
 *  cv::dnn does not expose them, and the estimator needs the model's normalisation and depth range.
 *  Walks the protobuf wire format with bounds checks, so it also detects a truncated file early,
 *  and runs checkOnnxGraph() (onnx_model_check.hpp) on the graph. Throws cv::Exception naming the
 *  file if it is not a well-formed ONNX model. */
std::map<std::string, std::string> readOnnxMetadata(const std::string& path);

//! The same checks and metadata on a model's bytes; `path` names it in messages.
std::map<std::string, std::string> readOnnxMetadataFromBytes(const std::string& data,
                                                             const std::string& path);

//! A model file's bytes; throws cv::Exception naming it when it cannot be read or is empty.
std::string readModelFileBytes(const std::string& path);

}}  // namespace cv::tstdepth

#endif
