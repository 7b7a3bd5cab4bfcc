// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#ifndef OPENCV_TSTDEPTH_TEST_KERNEL_HELPERS_HPP
#define OPENCV_TSTDEPTH_TEST_KERNEL_HELPERS_HPP

// Random operands and double-precision references for the kernel tests (test_kernels.cpp,
// test_precision.cpp).
#include "test_precomp.hpp"

#include "../src/kernels/pointwise_conv.hpp"

#include <algorithm>
#include <cmath>
#include <vector>

namespace opencv_test {
using cv::tstdepth::kernels::Activation;

inline std::vector<float> randomVector(RNG& rng, size_t n, float lo = -1.f, float hi = 1.f)
{
    std::vector<float> v(n);
    for (float& x : v)
        x = rng.uniform(lo, hi);
    return v;
}

inline double activate(double v, Activation act)
{
    if (act == Activation::None)
        return v;
    v = std::max(v, 0.0);
    return act == Activation::ReLU6 ? std::min(v, 6.0) : v;
}

// max |got - ref| / max(1, max |ref|) over the elements ref has.
inline double relativeError(const std::vector<float>& got, const std::vector<double>& ref,
                            const std::vector<size_t>& where)
{
    double err = 0, scale = 1;
    for (size_t i : where)
    {
        err = std::max(err, std::fabs(got[i] - ref[i]));
        scale = std::max(scale, std::fabs(ref[i]));
    }
    return err / scale;
}

// The same over every element.
inline double relativeError(const std::vector<float>& got, const std::vector<double>& ref)
{
    std::vector<size_t> all(ref.size());
    for (size_t i = 0; i < all.size(); i++)
        all[i] = i;
    return relativeError(got, ref, all);
}

// A k x k stride s convolution (zero padding k/2) of channel planes in double: dense (W: cout x
// cin x k x k) or depthwise (cout = cin, W: cin x k x k).
inline std::vector<double> convReference(const std::vector<float>& in, const std::vector<float>& W,
                                         const std::vector<float>& bias, int cin, int cout, int h, int w,
                                         int k, int s, Activation act, bool depthwise)
{
    const int p = k / 2, oh = (h + 2 * p - k) / s + 1, ow = (w + 2 * p - k) / s + 1;
    std::vector<double> out((size_t)cout * oh * ow);
    for (int o = 0; o < cout; o++)
        for (int y = 0; y < oh; y++)
            for (int x = 0; x < ow; x++)
            {
                double sum = bias[o];
                for (int c = depthwise ? o : 0; c < (depthwise ? o + 1 : cin); c++)
                    for (int ky = 0; ky < k; ky++)
                        for (int kx = 0; kx < k; kx++)
                        {
                            const int iy = y * s + ky - p, ix = x * s + kx - p;
                            const size_t wi = ((size_t)(depthwise ? o : o * cin + c) * k + ky) * k + kx;
                            if (iy >= 0 && iy < h && ix >= 0 && ix < w)
                                sum += (double)W[wi] * in[((size_t)c * h + iy) * w + ix];
                        }
                out[((size_t)o * oh + y) * ow + x] = activate(sum, act);
            }
    return out;
}

// A random k x k convolution problem: input planes in [-2, 2], weights and bias in [-1, 1].
struct ConvProblem
{
    std::vector<float> in, W, bias;
    std::vector<const float*> planes;  // planes[c] = channel c of `in`
    ConvProblem(RNG& rng, int cin, int cout, int h, int w, int k)
        : in(randomVector(rng, (size_t)cin * h * w, -2.f, 2.f)),
          W(randomVector(rng, (size_t)cout * cin * k * k)), bias(randomVector(rng, cout))
    {
        for (int c = 0; c < cin; c++)
            planes.push_back(in.data() + (size_t)c * h * w);
    }
};

}  // namespace opencv_test

#endif
