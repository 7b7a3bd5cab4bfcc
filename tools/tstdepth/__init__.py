# This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
