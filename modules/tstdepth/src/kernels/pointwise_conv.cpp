// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "pointwise_conv.hpp"

#include <opencv2/core/utility.hpp>
#include <Eigen/Core>
#include <algorithm>

namespace cv { namespace tstdepth { namespace kernels {

using RowMajor = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using Stride = Eigen::OuterStride<>;

void pointwiseConv(const float* W, const float* bias, const float* in, const float* residual,
                   float* out, int cout, int cin, int positions)
{
    Eigen::Map<const RowMajor> w(W, cout, cin);
    auto block = [&](int p0, int p1)
    {
        const int n = p1 - p0;
        Eigen::Map<const RowMajor, 0, Stride> x(in + p0, cin, n, Stride(positions));
        Eigen::Map<RowMajor, 0, Stride> y(out + p0, cout, n, Stride(positions));
        y.noalias() = w * x;
        if (bias)
            y.colwise() += Eigen::Map<const Eigen::VectorXf>(bias, cout);
        if (residual)
            y += Eigen::Map<const RowMajor, 0, Stride>(residual + p0, cout, n, Stride(positions));
    };

    // Below ~1 MMAC a second thread costs more than it saves (the tokens of TST are 300 positions).
    const double work = (double)cout * cin * positions;
    const int minColumns = 64;
    const int stripes = std::min(positions / minColumns, (int)(work / (1 << 20)));
    if (stripes < 2)
    {
        block(0, positions);
        return;
    }
    parallel_for_(Range(0, stripes), [&](const Range& r)
    {
        // Column boundaries rounded to 16 floats keep the blocks' rows vector-aligned.
        auto edge = [&](int s) { return s == stripes ? positions
                                                     : (int)((int64)positions * s / stripes) & ~15; };
        block(edge(r.start), edge(r.end));
    }, stripes);
}

}}} // namespace cv::tstdepth::kernels
