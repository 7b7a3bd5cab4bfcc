// Reading and writing NumPy .npy files as cv::Mat, for reference data
// produced by Python tooling.
//
// Supported: format versions 1.0, 2.0 and 3.0; little-endian (or byte-order
// free) dtypes '|u1' '|i1' '<u2' '<i2' '<i4' '<i8' '<f2' '<f4' '<f8';
// fortran_order False; any number of dimensions. Anything else, or a file
// whose header or payload is inconsistent, raises cv::Exception naming the
// file and the problem.
#ifndef TSTDEPTH_OPENCV2_TS_TS_NPY_HPP
#define TSTDEPTH_OPENCV2_TS_TS_NPY_HPP

#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace cvtest {

// Returns a single-channel Mat with the array's shape: (n,) -> n x 1,
// (h, w) -> h x w, (a, b, c, d) -> 4-D Mat of sizes {a, b, c, d}; shape ()
// -> 1 x 1. '<i8' becomes CV_32S and must fit in int32, else an error.
// An array with a zero-sized dimension comes back as an empty Mat.
cv::Mat readNpy(const std::string& path);

// Writes `m` with its shape. A multi-channel Mat gets the channels as a
// trailing dimension ((h, w) CV_32FC3 -> (h, w, 3) '<f4'), NumPy's image
// layout. Note cv::Mat cannot tell an (n,) array from (n, 1): a Mat read from
// a 1-D file is written back as (n, 1). CV_32S is written as '<i4'.
void writeNpy(const std::string& path, const cv::Mat& m);

// In-memory forms of the above; `what` names the source in error messages.
cv::Mat decodeNpy(const std::vector<uchar>& bytes, const std::string& what = "<memory>");
std::vector<uchar> encodeNpy(const cv::Mat& m);

}  // namespace cvtest

#endif  // TSTDEPTH_OPENCV2_TS_TS_NPY_HPP
