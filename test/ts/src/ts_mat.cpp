// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// EXPECT_MAT_NEAR's predicate-formatter.
#include "opencv2/ts/ts_mat.hpp"

#include <cmath>
#include <iomanip>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace cvtest {
namespace {

std::string shapeString(const cv::Mat& m)
{
    std::ostringstream os;
    os << cv::typeToString(m.type()) << " [";
    for (int i = 0; i < m.dims; ++i)
        os << (i ? " x " : "") << m.size[i];
    os << "]";
    return os.str();
}

bool sameShape(const cv::Mat& a, const cv::Mat& b)
{
    if (a.type() != b.type() || a.dims != b.dims)
        return false;
    for (int i = 0; i < a.dims; ++i)
        if (a.size[i] != b.size[i])
            return false;
    return true;
}

// All elements of a continuous copy, channels interleaved, as doubles.
std::vector<double> flatDoubles(const cv::Mat& m)
{
    const cv::Mat c = m.isContinuous() ? m : m.clone();
    const int n = static_cast<int>(c.total() * c.channels());
    cv::Mat flat(1, n, c.depth(), const_cast<uchar*>(c.data));
    cv::Mat asDouble;
    flat.convertTo(asDouble, CV_64F);
    return std::vector<double>(asDouble.ptr<double>(), asDouble.ptr<double>() + n);
}

// |x - y| with NaN == NaN and NaN vs. number = +inf; equal infinities differ by 0.
double elementDiff(double x, double y)
{
    const bool nx = std::isnan(x), ny = std::isnan(y);
    if (nx || ny)
        return (nx && ny) ? 0.0 : std::numeric_limits<double>::infinity();
    if (x == y)
        return 0.0;  // also covers inf == inf
    return std::fabs(x - y);
}

// "(row, col)" for 2-D, "[i0, i1, ...]" for N-D, plus the channel if any.
std::string indexString(const cv::Mat& m, size_t flat)
{
    const int cn = m.channels();
    size_t elem = flat / cn;
    std::vector<int> idx(m.dims);
    for (int d = m.dims - 1; d >= 0; --d)
    {
        idx[d] = static_cast<int>(elem % m.size[d]);
        elem /= m.size[d];
    }
    std::ostringstream os;
    if (m.dims == 2)
    {
        os << "(row " << idx[0] << ", col " << idx[1] << ")";
    }
    else
    {
        os << "[";
        for (int d = 0; d < m.dims; ++d)
            os << (d ? ", " : "") << idx[d];
        os << "]";
    }
    if (cn > 1)
        os << " channel " << flat % cn;
    return os.str();
}

}  // namespace

::testing::AssertionResult assertMatNear(const char* aExpr, const char* bExpr, const char* epsExpr,
                                         cv::InputArray aIn, cv::InputArray bIn, double eps)
{
    const cv::Mat a = aIn.getMat(), b = bIn.getMat();
    if (a.empty() && b.empty())
        return ::testing::AssertionSuccess();
    if (!sameShape(a, b) || a.empty() != b.empty())
    {
        return ::testing::AssertionFailure() << "Mats differ in type or shape:\n  " << aExpr << ": "
                                             << (a.empty() ? "empty" : shapeString(a)) << "\n  " << bExpr
                                             << ": " << (b.empty() ? "empty" : shapeString(b));
    }

    const std::vector<double> va = flatDoubles(a), vb = flatDoubles(b);
    size_t worst = 0, over = 0;
    double worstDiff = -1;
    for (size_t i = 0; i < va.size(); ++i)
    {
        const double d = elementDiff(va[i], vb[i]);
        if (d > eps)
            ++over;
        if (d > worstDiff)
        {
            worstDiff = d;
            worst = i;
        }
    }
    if (over == 0)
        return ::testing::AssertionSuccess();

    return ::testing::AssertionFailure()
           << std::setprecision(10) << "max |" << aExpr << " - " << bExpr << "| = " << worstDiff << " > "
           << epsExpr << " = " << eps << "\n  worst at " << indexString(a, worst) << ": " << aExpr << " = "
           << va[worst] << ", " << bExpr << " = " << vb[worst] << "\n  " << over << " of " << va.size()
           << " values exceed eps; shape " << shapeString(a);
}

}  // namespace cvtest
