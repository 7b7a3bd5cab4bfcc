// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_TEST_PRECOMP_HPP
#define OPENCV_TSTDEPTH_TEST_PRECOMP_HPP

#include "opencv2/ts.hpp"
#include "opencv2/tstdepth.hpp"
#include "test_ts_compat.hpp"
#include <opencv2/dnn.hpp>
#include <opencv2/dnn/shape_utils.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <string>

namespace opencv_test {
using namespace cv;
using namespace cvtest;


// A bundled model (the top-level models/ folder, which the build passes as TSTDEPTH_MODELS_DIR;
// the test data root holds only test data).
inline std::string bundledModelPath(const std::string& name)
{
#ifndef TSTDEPTH_MODELS_DIR
#error "build opencv_test_tstdepth with TSTDEPTH_MODELS_DIR=\"<repo>/models\""
#endif
    const std::string path = std::string(TSTDEPTH_MODELS_DIR) + "/" + name;
    if (!cv::utils::fs::exists(path))
        CV_Error(cv::Error::StsObjectNotFound,
                 "bundled model '" + path +
                     "' not found: rebuild the test "
                     "with TSTDEPTH_MODELS_DIR set to the repository's models/ folder");
    return path;
}
}

#endif
