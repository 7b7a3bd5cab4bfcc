// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// KITTI Velodyne projection: a made-up raw-layout frame whose pixels follow by hand from the
// calibration (test/data/eval/kitti_raw, written by tools/eval_reference.py), and the real KITTI
// frame 000000 (every 10th scan point) against tools/eval_reference.py's NumPy projection.
#include "test_precomp.hpp"

#include <cstdio>
#include <fstream>

namespace opencv_test { namespace {
using namespace cv::tstdepth;

TEST(Dataset_Kitti, raw_layout_hand_computed)
{
    Ptr<DepthDataset> ds = DepthDataset::createFromList(cvtest::findDataFile("eval/kitti_raw/list.txt"));
    ASSERT_EQ(1, ds->size());
    const Mat d = ds->load(0).depth;
    ASSERT_EQ(Size(20, 10), d.size());
    // P = [10 0 10 0; 0 10 5 0; 0 0 1 0]; camera (x, y, z) = (-y_v, -z_v, x_v); pixel = round - 1.
    EXPECT_EQ(4, countNonZero(d));
    EXPECT_FLOAT_EQ(4.f, d.at<float>(4, 9));  // (5,0,0) and (4,0,0) on one pixel: nearest wins
    EXPECT_FLOAT_EQ(10.f, d.at<float>(3, 10));  // v = 4.5 rounds half to even -> 4
    EXPECT_FLOAT_EQ(2.f, d.at<float>(4, 8));  // u = 8.75
    EXPECT_FLOAT_EQ(2.5f, d.at<float>(6, 9));  // u = 10.5 rounds half to even -> 10
}

TEST(Dataset_Kitti, calibration_files)
{
    const std::string dir = cvtest::findDataDirectory("eval/kitti_raw/2011_09_26");
    KittiCalibration c = readKittiCalibration(dir, 3);
    EXPECT_EQ(-10.0, c.P.at<double>(0, 3));
    EXPECT_EQ(Size(4, 3), c.Tr_velo_to_cam.size());
    EXPECT_EQ(1.0, c.Tr_velo_to_cam.at<double>(2, 0));
    c = readKittiCalibration(cvtest::findDataFile("eval/kitti_object/calib/000000.txt"));
    EXPECT_DOUBLE_EQ(4.575831e+01, c.P.at<double>(0, 3));  // P2
    EXPECT_DOUBLE_EQ(9.999128e-01, c.R_rect.at<double>(0, 0));
    EXPECT_DOUBLE_EQ(-3.321029e-01, c.Tr_velo_to_cam.at<double>(2, 3));
    EXPECT_THROW(readKittiCalibration(dir, 1), cv::Exception);
    EXPECT_THROW(readKittiCalibration(dir + "/no_such.txt"), cv::Exception);
    // An object calib file without Tr_velo_to_cam (here: a velo_to_cam file) is rejected.
    EXPECT_THROW(readKittiCalibration(dir + "/calib_velo_to_cam.txt"), cv::Exception);
}

TEST(Dataset_Kitti, object_frame_against_numpy)
{
    const DepthSample s = readDepthSample(cvtest::findDataFile("eval/kitti_object/image_2/000000.png"),
                                          cvtest::findDataFile("eval/kitti_object/velodyne/000000.bin"));
    const Mat& d = s.depth;
    ASSERT_EQ(Size(1224, 370), d.size());
    // KITTI 000000 (every 10th point) projected, 370x1224: valid 2030 of 452880 (0.0045),
    // min 4.35957384, max 71.6640015, mean 11.6019296472
    int valid = 0;
    double mn = 1e30, mx = 0, sum = 0;
    for (int y = 0; y < d.rows; y++)
        for (int x = 0; x < d.cols; x++)
            if (d.at<float>(y, x) > 0)
            {
                const double v = d.at<float>(y, x);
                valid++;
                mn = std::min(mn, v);
                mx = std::max(mx, v);
                sum += v;
            }
    EXPECT_EQ(2030, valid);
    EXPECT_NEAR(4.35957384, mn, 1e-6);
    EXPECT_NEAR(71.6640015, mx, 1e-5);
    EXPECT_NEAR(11.6019296472, sum / valid, 1e-7);
    EXPECT_NEAR(11.4052429, d.at<float>(121, 1161), 1e-6);
    EXPECT_NEAR(12.8513994, d.at<float>(238, 530), 1e-6);
    EXPECT_NEAR(5.63499832, d.at<float>(369, 1095), 1e-6);
}

TEST(Dataset_Kitti, errors)
{
    EXPECT_THROW(readVelodyneScan(cvtest::findDataFile("eval/list/nyu_list.txt")), cv::Exception);
    Mat pts(3, 2, CV_32F, Scalar::all(1));
    KittiCalibration c = readKittiCalibration(cvtest::findDataFile("eval/kitti_object/calib/000000.txt"));
    Mat d;
    EXPECT_THROW(projectVelodyne(pts, c, Size(10, 10), d), cv::Exception);
    // A scan whose calibration cannot be found says so (a temp folder has no KITTI layout).
    const std::string bin = cv::tempfile(".bin");
    {
        std::ofstream f(bin, std::ios::binary);
        const float p[4] = {5, 0, 0, 1};
        f.write((const char*)p, sizeof(p));
    }
    EXPECT_CV_ERROR(readDepthSample(cvtest::findDataFile("eval/list/rgb/rgb_00046.png"), bin),
                    "No KITTI calibration");
    std::remove(bin.c_str());
}

TEST(Dataset_Kitti, non_finite_calibration_and_depth_beyond_float_are_refused)
{
    const std::string calib = cv::tempfile(".txt");
    std::ofstream(calib) << "P2: 7 0 4 0 0 7 3 0 0 0 1 0\nR0_rect: 1 0 0 0 1 0 0 0 nan\n"
                            "Tr_velo_to_cam: 0 -1 0 0 0 0 -1 0 1 0 0 0\n";
    EXPECT_CV_ERROR(readKittiCalibration(calib), "NaN or Inf");
    // A finite calibration can still put a point at a depth no float holds (z = 1e300 m): that
    // pixel has no point, not an infinite depth. P = [1 0 0.5 0; 0 1 0.5 0; 0 0 1 0], camera = Velodyne.
    KittiCalibration c;
    c.P = (Mat_<double>(3, 4) << 1, 0, 0.5, 0, 0, 1, 0.5, 0, 0, 0, 1, 0);
    c.R_rect = Mat::eye(3, 3, CV_64F);
    c.Tr_velo_to_cam = (Mat_<double>(3, 4) << 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0);
    // (x, y, z) = (1e300, 1e300, 1e300) lands on u = v = 1.5 -> pixel (1, 1) after rounding - 1;
    // (1, 1, 2) on u = v = 1 -> pixel (0, 0) at 2 m.
    const Mat pts = (Mat_<double>(2, 3) << 1e300, 1e300, 1e300, 1, 1, 2);
    Mat d;
    projectVelodyne(pts, c, Size(3, 3), d);
    EXPECT_EQ(0.f, d.at<float>(1, 1));
    EXPECT_EQ(2.f, d.at<float>(0, 0));
    EXPECT_EQ(1, countNonZero(d));
}

}}  // namespace
