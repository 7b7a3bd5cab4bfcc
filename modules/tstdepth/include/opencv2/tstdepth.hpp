// This file is part of the cv::tstdepth module (Token-Sharing Transformer monocular depth).
// It is subject to the license terms in the LICENSE file found in the top-level directory.
#ifndef OPENCV_TSTDEPTH_HPP
#define OPENCV_TSTDEPTH_HPP

/** @defgroup tstdepth Token-Sharing Transformer monocular depth estimation

Lightweight metric depth from one camera image with the Token-Sharing Transformer (TST, TST-S)
of Lee et al., ICRA 2023, run through cv::dnn. The network's connection module is implemented as
custom cv::dnn layers (see tstdepth/layers.hpp) that an exported ONNX model dispatches to.
*/

#include "opencv2/tstdepth/layers.hpp"
#include "opencv2/tstdepth/model_complexity.hpp"
#include "opencv2/tstdepth/depth_estimator.hpp"
#include "opencv2/tstdepth/evaluation.hpp"
#include "opencv2/tstdepth/datasets.hpp"
#include "opencv2/tstdepth/camera.hpp"

#endif
