// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// NYU Depth V2 labeled .mat reader on a tiny file in the official layout (HDF5 datasets "images"
// N x 3 x W x H uint8 and "depths" N x W x H float32, i.e. MATLAB's column-major arrays), written
// here with cv::hdf because no h5py is available. What is checked is the layout logic: the value
// stored at HDF5 index [n][c][x][y] must come out at pixel (y, x), channel RGB->BGR.
#include "test_precomp.hpp"

#include <cstdio>
#include <limits>
#include <fstream>

#ifdef TSTDEPTH_HAVE_HDF
#include <opencv2/hdf.hpp>
#endif

namespace opencv_test { namespace {
using namespace cv::tstdepth;

#ifdef TSTDEPTH_HAVE_HDF
static const int kN = 2, kW = 4, kH = 3;

static uchar imageValue(int n, int c, int x, int y)
{
    return (uchar)(100 * n + 30 * c + 4 * x + y);
}
static float depthValue(int n, int x, int y)
{
    return 1.f + n + 0.25f * x + 0.01f * y;
}

// nonFinite: frame 0's depth at (x, y) = (0, 0) is +Inf and at (1, 0) NaN, as a corrupt or
// hand-made file may hold.
static std::string writeTinyNyuMat(bool nonFinite = false)
{
    const std::string path = cv::tempfile(".mat");
    const int isz[4] = {kN, 3, kW, kH}, dsz[3] = {kN, kW, kH};
    Mat images(4, isz, CV_8U), depths(3, dsz, CV_32F);
    for (int n = 0; n < kN; n++)
        for (int x = 0; x < kW; x++)
            for (int y = 0; y < kH; y++)
            {
                for (int c = 0; c < 3; c++)
                {
                    const int idx[4] = {n, c, x, y};
                    images.at<uchar>(idx) = imageValue(n, c, x, y);
                }
                const int idx[3] = {n, x, y};
                depths.at<float>(idx) = depthValue(n, x, y);
            }
    if (nonFinite)
    {
        const int inf[3] = {0, 0, 0}, nan[3] = {0, 1, 0};
        depths.at<float>(inf) = std::numeric_limits<float>::infinity();
        depths.at<float>(nan) = std::numeric_limits<float>::quiet_NaN();
    }
    Ptr<hdf::HDF5> h5 = hdf::open(path);
    h5->dscreate(4, isz, CV_8U, "images");
    h5->dswrite(images, "images");
    h5->dscreate(3, dsz, CV_32F, "depths");
    h5->dswrite(depths, "depths");
    h5->close();
    return path;
}

TEST(Dataset_NyuMat, layout_is_transposed_matlab)
{
    ASSERT_TRUE(haveNyuMatSupport());
    const std::string path = writeTinyNyuMat();
    Ptr<DepthDataset> ds = DepthDataset::createNyuLabeled(path);
    ASSERT_EQ(kN, ds->size());
    EXPECT_EQ("nyu_00002", ds->name(1));
    for (int n = 0; n < kN; n++)
    {
        const DepthSample s = ds->load(n);
        ASSERT_EQ(Size(kW, kH), s.image.size());
        ASSERT_EQ(Size(kW, kH), s.depth.size());
        for (int y = 0; y < kH; y++)
            for (int x = 0; x < kW; x++)
            {
                const Vec3b bgr = s.image.at<Vec3b>(y, x);
                EXPECT_EQ(imageValue(n, 0, x, y), bgr[2]);  // R
                EXPECT_EQ(imageValue(n, 1, x, y), bgr[1]);
                EXPECT_EQ(imageValue(n, 2, x, y), bgr[0]);  // B
                EXPECT_FLOAT_EQ(depthValue(n, x, y), s.depth.at<float>(y, x));
            }
    }
    std::remove(path.c_str());
}

TEST(Dataset_NyuMat, split_file)
{
    const std::string path = writeTinyNyuMat(), split = cv::tempfile(".txt");
    {
        std::ofstream f(split);
        f << "2\n";
    }
    Ptr<DepthDataset> ds = DepthDataset::createNyuLabeled(path, split);
    ASSERT_EQ(1, ds->size());
    EXPECT_EQ("nyu_00002", ds->name(0));
    EXPECT_FLOAT_EQ(depthValue(1, 0, 0), ds->load(0).depth.at<float>(0, 0));
    {
        std::ofstream f(split);
        f << "1 3\n";  // 3 > N: 1-based indices out of range
    }
    EXPECT_THROW(DepthDataset::createNyuLabeled(path, split), cv::Exception);
    {
        std::ofstream f(split);
        f << "1 two\n";
    }
    EXPECT_THROW(DepthDataset::createNyuLabeled(path, split), cv::Exception);
    {
        std::ofstream f(split);
        f << "4294967298\n";  // 2^32 + 2: once cast to int it was frame 2, silently
    }
    EXPECT_CV_ERROR(DepthDataset::createNyuLabeled(path, split), "not a 1-based frame index");
    std::remove(split.c_str());
    std::remove(path.c_str());
}

TEST(Dataset_NyuMat, non_finite_depth_is_no_depth)
{
    const std::string path = writeTinyNyuMat(true);
    const Mat d = DepthDataset::createNyuLabeled(path)->load(0).depth;
    EXPECT_EQ(0.f, d.at<float>(0, 0));  // +Inf
    EXPECT_EQ(0.f, d.at<float>(0, 1));  // NaN
    EXPECT_FLOAT_EQ(depthValue(0, 2, 0), d.at<float>(0, 2));
    std::remove(path.c_str());
}
#else
TEST(Dataset_NyuMat, unavailable_without_hdf)
{
    EXPECT_FALSE(haveNyuMatSupport());
    EXPECT_THROW(DepthDataset::createNyuLabeled(cvtest::findDataFile("eval/nyu_fastdepth/depth.npy")),
                 cv::Exception);
}
#endif

TEST(Dataset_NyuMat, errors)
{
    EXPECT_THROW(DepthDataset::createNyuLabeled("/nonexistent/nyu_depth_v2_labeled.mat"), cv::Exception);
}

}}  // namespace
