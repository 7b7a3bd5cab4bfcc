// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "test_precomp.hpp"

CV_TEST_MAIN("tstdepth", cv::tstdepth::registerLayers())
