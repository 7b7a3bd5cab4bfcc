// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Checks of an ONNX graph that OpenCV 4.6's importer needs and does not make itself.
#ifndef OPENCV_TSTDEPTH_ONNX_MODEL_CHECK_HPP
#define OPENCV_TSTDEPTH_ONNX_MODEL_CHECK_HPP

#include "protobuf_wire.hpp"

namespace cv { namespace tstdepth {

/** Throws cv::Exception (naming the file and the byte offset) unless every initializer and every
 *  tensor-valued node attribute holds as much data as its dims declare (OpenCV 4.6's importer
 *  reads prod(dims) elements regardless: a heap over-read) with no external data, and every node
 *  input names a graph input, an initializer or an earlier node's output (ONNX's topological
 *  rule; a Conv whose weight and bias name nothing crashes the importer). Both were found by
 *  test/fuzz/fuzz_model_loading. */
void checkOnnxGraph(WireReader graph);

}}  // namespace cv::tstdepth

#endif
