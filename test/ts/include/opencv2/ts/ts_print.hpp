// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// GoogleTest printers for OpenCV value types used as test parameters, so that
// parameterized test names/params read "640x480" instead of a byte dump.
#ifndef TSTDEPTH_OPENCV2_TS_TS_PRINT_HPP
#define TSTDEPTH_OPENCV2_TS_TS_PRINT_HPP

#include <opencv2/core.hpp>
#include <ostream>

namespace cv {

// Found by ADL from gtest's universal printer. OpenCV's own ts prints sizes as
// WIDTHxHEIGHT, so do we.
inline void PrintTo(const Size& sz, std::ostream* os)
{
    *os << sz.width << "x" << sz.height;
}

}  // namespace cv

namespace perf {

// Wraps a cv::Mat type code so it prints as "CV_8UC3" rather than "16" in
// test params. Converts implicitly to and from int, like OpenCV's MatType.
class MatType
{
public:
    MatType(int type = CV_8UC1) : type_(type) {}  // NOLINT: implicit by design
    operator int() const { return type_; }  // NOLINT: implicit by design

private:
    int type_;
};

inline void PrintTo(const MatType& t, std::ostream* os)
{
    *os << cv::typeToString(t);
}

}  // namespace perf

#endif  // TSTDEPTH_OPENCV2_TS_TS_PRINT_HPP
