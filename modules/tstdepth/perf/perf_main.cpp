// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "perf_precomp.hpp"

CV_PERF_TEST_MAIN(tstdepth, cv::tstdepth::registerLayers())
