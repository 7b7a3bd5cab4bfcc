// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Depth encodings of the real samples (test/data/eval, copied from ../shared/data/real) against the
// statistics tools/eval_reference.py computes from the raw bytes in NumPy, and the list reader on
// tiny files the same script generates (values noted next to each check).
#include "test_precomp.hpp"

#include <cstring>
#include <fstream>

namespace opencv_test { namespace {
using namespace cv::tstdepth;

struct DepthStats
{
    int valid;
    double minV, maxV, mean;
};

static DepthStats depthStats(const Mat& d)
{
    DepthStats s = {0, 1e30, -1e30, 0};
    for (int y = 0; y < d.rows; y++)
        for (int x = 0; x < d.cols; x++)
        {
            const double v = d.at<float>(y, x);
            if (v > 0)
            {
                s.valid++;
                s.minV = std::min(s.minV, v);
                s.maxV = std::max(s.maxV, v);
                s.mean += v;
            }
        }
    s.mean /= std::max(1, s.valid);
    return s;
}

static void expectStats(const Mat& d, Size size, int valid, double minV, double maxV, double mean)
{
    ASSERT_EQ(CV_32FC1, d.type());
    EXPECT_EQ(size, d.size());
    const DepthStats s = depthStats(d);
    EXPECT_EQ(valid, s.valid);
    EXPECT_NEAR(minV, s.minV, 1e-6 * minV);
    EXPECT_NEAR(maxV, s.maxV, 1e-6 * maxV);
    EXPECT_NEAR(mean, s.mean, 1e-9 * mean);
}

static std::string evalData(const std::string& rel)
{
    return cvtest::findDataFile("eval/" + rel);
}

TEST(Dataset_Encodings, nyu_raw_pgm_little_endian_disparity)
{
    // NYU_depth.pgm metres: valid 285001 of 307200 (0.9277), min 1.38579881, max 6.69142866, mean 3.57112854881
    expectStats(readDepth(evalData("open3d/NYU_depth.pgm"), DEPTH_NYU_RAW_DISPARITY), Size(640, 480), 285001,
                1.38579881, 6.69142866, 3.57112854881);
}

TEST(Dataset_Encodings, tum_png)
{
    // TUM_depth.png metres: valid 248250 of 307200 (0.8081), min 1.46399999, max 9.33100033, mean 2.47711282402
    expectStats(readDepth(evalData("open3d/TUM_depth.png"), DEPTH_TUM), Size(640, 480), 248250, 1.46399999,
                9.33100033, 2.47711282402);
}

TEST(Dataset_Encodings, sun_rgbd_bit_rotation)
{
    // SUN_depth.png metres: valid 251188 of 307200 (0.8177), min 1.05700004, max 9.86999989, mean 3.16490314245
    expectStats(readDepth(evalData("open3d/SUN_depth.png"), DEPTH_SUN_RGBD), Size(640, 480), 251188,
                1.05700004, 9.86999989, 3.16490314245);
}

TEST(Dataset_Encodings, sunrgbd_esanet_tenth_mm)
{
    // sample_depth.png (ESANet) metres: valid 192336 of 217088 (0.8860), min 0.0108000003, max 6.55350018, mean 2.55992055578
    expectStats(readDepth(evalData("sunrgbd_esanet/sample_depth.png"), DEPTH_TENTH_MILLIMETRES),
                Size(512, 424), 192336, 0.0108000003, 6.55350018, 2.55992055578);
}

TEST(Dataset_Encodings, npy_metres_and_auto)
{
    // Values NumPy reads from these files: depth.npy (224, 224) float32, pred.npy (1, 1, 224, 224).
    const Mat gt = readDepth(evalData("nyu_fastdepth/depth.npy"));  // DEPTH_AUTO: float .npy = metres
    expectStats(gt, Size(224, 224), 50176, 0.7201452, 5.8749824, 3.086748902567149);
    EXPECT_EQ(2.0053344f, gt.at<float>(100, 50));
    EXPECT_EQ(5.022061f, gt.at<float>(0, 0));
    const Mat pred = loadNpy(evalData("nyu_fastdepth/pred.npy"));  // 1x1x224x224 -> 224x224
    ASSERT_EQ(Size(224, 224), pred.size());
    EXPECT_EQ(3.5888286f, pred.at<float>(10, 20));
    EXPECT_EQ(1.7037063f, pred.at<float>(223, 223));
    EXPECT_NEAR(141801.90697431564, cv::sum(pred)[0], 1e-3);
    const Mat blob = loadNpyBlob(evalData("nyu_fastdepth/pred.npy"));  // the shape as saved
    ASSERT_EQ(4, blob.dims);
    EXPECT_EQ((std::vector<int>{1, 1, 224, 224}), std::vector<int>(blob.size.p, blob.size.p + 4));
    EXPECT_EQ(0, std::memcmp(blob.ptr(), pred.ptr(), 224 * 224 * sizeof(float)));
    // A 16-bit PNG under DEPTH_AUTO is millimetres (the BTS / GLPDepth layout).
    const Mat mm = readDepth(evalData("list/depth/bathroom/sync_depth_00045.png"));
    EXPECT_FLOAT_EQ(1.5f, mm.at<float>(2, 3));
    EXPECT_EQ(0.f, mm.at<float>(0, 0));
    EXPECT_FLOAT_EQ(65.535f, mm.at<float>(5, 7));
    EXPECT_FLOAT_EQ(12.5f, readDepth(evalData("list/kitti/depth.png"), DEPTH_KITTI_PNG).at<float>(3, 4));
}

TEST(Dataset_Encodings, decode_in_memory)
{
    Mat raw = (Mat_<ushort>(1, 4) << 0, 1000, 2047, 500);
    Mat m = decodeDepth(raw, DEPTH_MILLIMETRES);
    EXPECT_FLOAT_EQ(1.f, m.at<float>(0, 1));
    m = decodeDepth(raw, DEPTH_NYU_RAW_DISPARITY);
    EXPECT_FLOAT_EQ((float)(351.3 / (1092.5 - 1000)), m.at<float>(0, 1));
    EXPECT_EQ(0.f, m.at<float>(0, 2));  // 2047 = no return
    EXPECT_FLOAT_EQ((float)(351.3 / 592.5), m.at<float>(0, 3));
    // SUN RGB-D: stored = value rotated left by 3 bits; 1234 mm stored as (1234 << 3).
    Mat sun = (Mat_<ushort>(1, 1) << (ushort)(1234 << 3));
    EXPECT_FLOAT_EQ(1.234f, decodeDepth(sun, DEPTH_SUN_RGBD).at<float>(0, 0));
    Mat f = (Mat_<float>(1, 3) << 2.f, -1.f, std::numeric_limits<float>::quiet_NaN());
    m = decodeDepth(f, DEPTH_METRES);
    EXPECT_EQ(2.f, m.at<float>(0, 0));
    EXPECT_EQ(0.f, m.at<float>(0, 1));
    EXPECT_EQ(0.f, m.at<float>(0, 2));
    EXPECT_THROW(decodeDepth(f, DEPTH_MILLIMETRES), cv::Exception);  // float is not mm
    EXPECT_THROW(decodeDepth(raw, DEPTH_METRES), cv::Exception);
    EXPECT_THROW(decodeDepth(raw, DEPTH_AUTO), cv::Exception);
}

TEST(Dataset_Encodings, npy_roundtrip_keeps_values_and_shape)
{
    Mat m(3, 5, CV_32FC3);
    randu(m, Scalar::all(-1), Scalar::all(1));
    const std::string path = cv::tempfile(".npy");
    saveNpy(path, m);
    const Mat back = loadNpy(path);
    ASSERT_EQ(m.type(), back.type());
    EXPECT_EQ(0, cv::norm(m, back, NORM_INF));  // bit-exact
    const Mat blob = loadNpyBlob(path);  // (3, 5, 3): three dimensions, one channel
    ASSERT_EQ(3, blob.dims);
    EXPECT_EQ((std::vector<int>{3, 5, 3}), std::vector<int>(blob.size.p, blob.size.p + 3));
    EXPECT_EQ(CV_32FC1, blob.type());
    EXPECT_EQ(0, std::memcmp(blob.ptr(), m.ptr(), m.total() * m.elemSize()));
    std::remove(path.c_str());
}

// A version-1 .npy file with the given header dict and payload (the header padded as NumPy pads).
static std::string writeNpy(const std::string& dict, const std::string& payload, int headerLenOverride = -1)
{
    std::string header = dict;
    header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
    header.push_back('\n');
    const size_t len = headerLenOverride >= 0 ? (size_t)headerLenOverride : header.size();
    const std::string path = cv::tempfile(".npy");
    std::ofstream f(path, std::ios::binary);
    f.write("\x93NUMPY\x01\x00", 8);
    f.put((char)(len & 0xff));
    f.put((char)((len >> 8) & 0xff));
    f << header << payload;
    return path;
}

TEST(Dataset_Encodings, npy_bad_headers_are_clear_exceptions)
{
    const std::string four(16, '\0');  // four float32 zeros
    EXPECT_EQ(Size(2, 2),
              loadNpy(writeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", four)).size());
    EXPECT_EQ(Size(1, 1),
              loadNpyBlob(writeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (), }", four)).size());
    EXPECT_EQ(Size(1, 4),
              loadNpyBlob(writeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (4,), }", four))
                  .size());
    // loadNpy takes image shapes only; loadNpyBlob any shape up to cv::Mat's 32 dimensions.
    const std::string fiveD =
        writeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 1, 2, 1, 1), }", four);
    EXPECT_CV_ERROR(loadNpy(fiveD), "loadNpyBlob() reads any shape");
    EXPECT_EQ(5, loadNpyBlob(fiveD).dims);
    std::string ones;
    for (int i = 0; i < 33; i++)
        ones += "1, ";
    EXPECT_CV_ERROR(loadNpyBlob(
                        writeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (" + ones + "), }",
                                 four)),
                    "more than 32 dimensions");
    struct Case
    {
        std::string dict, payload, says;
    };
    const std::vector<Case> cases = {
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, x), }", four, "non-negative integers"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, -2), }", four, "non-negative integers"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2, 99999999999), }", four,
         "non-negative integers"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': , }", four, "not a tuple"},
        // A shape whose payload would be 2^62 bytes: refused before allocating, from the file size.
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (2147483647, 2147483647), }", four, "needs more"},
        {"{'descr': '<f4', 'fortran_order': False, 'shape': (3, 2), }", four, "needs more"},
        {"{'descr': '>f4', 'fortran_order': False, 'shape': (2, 2), }", four, "not supported"},
        {"{'descr': '<f4', 'fortran_order': True, 'shape': (2, 2), }", four, "Fortran"},
        {"{'descr': '<f4', 'shape': (2, 2), }", four, "fortran_order"},
    };
    for (const Case& c : cases)
    {
        SCOPED_TRACE(c.dict);
        const std::string path = writeNpy(c.dict, c.payload);
        EXPECT_CV_ERROR(loadNpy(path), c.says);
        EXPECT_CV_ERROR(loadNpyBlob(path), c.says);
    }
    // A header length past the end of the file.
    EXPECT_CV_ERROR(loadNpy(
                        writeNpy("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2), }", four, 60000)),
                    "truncated header");
}

TEST(Dataset_Encodings, nyu_raw_pgm_declaring_more_than_it_holds)
{
    // (2^31 - 1)^2 samples declared, 8 bytes present: refused before allocating 2^63 bytes.
    const std::string path = cv::tempfile(".pgm");
    std::ofstream(path, std::ios::binary) << "P5\n2147483647 2147483647\n65535\n" << std::string(8, '\x01');
    EXPECT_CV_ERROR(readDepth(path, DEPTH_NYU_RAW_DISPARITY), "truncated PGM payload");
    // A width past int (2^32 + 1) must not wrap to a 1 x 1 frame read from the first two bytes.
    std::ofstream(path, std::ios::binary) << "P5\n4294967297 1\n65535\n" << std::string(8, '\x01');
    EXPECT_CV_ERROR(readDepth(path, DEPTH_NYU_RAW_DISPARITY), "truncated PGM payload");
    std::ofstream(path, std::ios::binary) << "P5\n2 2\n65535";  // no byte after maxval
    EXPECT_CV_ERROR(readDepth(path, DEPTH_NYU_RAW_DISPARITY), "truncated PGM payload");
    std::remove(path.c_str());
}

TEST(Dataset_Encodings, errors)
{
    EXPECT_THROW(readDepth(evalData("list") + "/no_such.png"), cv::Exception);
    EXPECT_THROW(readDepth(evalData("list/kitti/corrupt.png")), cv::Exception);
    EXPECT_THROW(readDepth(evalData("list/rgb/rgb_00046.png")), cv::Exception);  // 8-bit colour
    EXPECT_THROW(readDepth(evalData("nyu_fastdepth/depth.npy"), DEPTH_KITTI_PNG), cv::Exception);
    EXPECT_THROW(readDepth(evalData("kitti_object/velodyne/000000.bin")), cv::Exception);  // needs calib
    EXPECT_THROW(readDepth(evalData("list/kitti/depth.png"), DEPTH_NYU_RAW_DISPARITY), cv::Exception);
    EXPECT_THROW(loadNpy(evalData("open3d/TUM_depth.png")), cv::Exception);
    EXPECT_CV_ERROR(readDepth(evalData("list/rgb/rgb_00046.png")), "rgb_00046.png");  // names the file
}

TEST(Dataset_List, bts_layout)
{
    Ptr<DepthDataset> ds = DepthDataset::createFromList(evalData("list/nyu_list.txt"));
    ASSERT_EQ(2, ds->size());
    EXPECT_EQ(0, ds->skipped());
    EXPECT_EQ("rgb/bathroom/rgb_00045", ds->name(0));
    EXPECT_EQ("rgb/rgb_00046", ds->name(1));
    const DepthSample s = ds->load(0);
    EXPECT_EQ("rgb/bathroom/rgb_00045", s.name);
    ASSERT_EQ(CV_8UC3, s.image.type());
    EXPECT_EQ(Size(8, 6), s.image.size());
    EXPECT_EQ(Vec3b(0, 0, 200), s.image.at<Vec3b>(1, 1));  // red, BGR
    EXPECT_FLOAT_EQ(1.5f, s.depth.at<float>(1, 1));
    EXPECT_FLOAT_EQ(2.25f, ds->load(1).depth.at<float>(0, 0));
    EXPECT_THROW(ds->load(2), cv::Exception);
}

TEST(Dataset_List, none_entries_are_skipped)
{
    Ptr<DepthDataset> ds = DepthDataset::createFromList(evalData("list/kitti_list.txt"), DEPTH_KITTI_PNG);
    ASSERT_EQ(1, ds->size());
    EXPECT_EQ(1, ds->skipped());
    const Mat d = ds->load(0).depth;
    EXPECT_FLOAT_EQ(12.5f, d.at<float>(3, 4));
    EXPECT_EQ(1, countNonZero(d));
}

TEST(Dataset_List, npy_image_and_depth)
{
    Ptr<DepthDataset> ds = DepthDataset::createFromList(evalData("nyu_fastdepth/list.txt"));
    const DepthSample s = ds->load(0);
    EXPECT_EQ(Size(224, 224), s.image.size());
    EXPECT_EQ(Size(224, 224), s.depth.size());
}

TEST(Dataset_List, errors)
{
    EXPECT_THROW(DepthDataset::createFromList(evalData("list") + "/no_such_list.txt"), cv::Exception);
    EXPECT_THROW(DepthDataset::createFromList(evalData("list/one_column_list.txt")), cv::Exception);
    try
    {
        DepthDataset::createFromList(evalData("list/missing_list.txt"));
        FAIL() << "a list with missing files must not load";
    }
    catch (const cv::Exception& e)
    {
        EXPECT_NE(std::string::npos, e.err.find("missing_list.txt:2")) << e.err;  // file and line
        EXPECT_NE(std::string::npos, e.err.find("nothere.png")) << e.err;
    }
    Ptr<DepthDataset> ds = DepthDataset::createFromList(evalData("list/corrupt_list.txt"));
    EXPECT_THROW(ds->load(0), cv::Exception);  // exists, but is not an image
}

TEST(Dataset_Image, npy_rgb_float)
{
    // FastDepth-style rgb.npy: h x w x 3 float RGB in [0, 1].
    Mat rgb(2, 2, CV_64FC3, Scalar(1.0, 0.5, 0.0));  // R = 1, G = 0.5, B = 0
    const std::string path = cv::tempfile(".npy");
    saveNpy(path, rgb);
    const Mat img = readColorImage(path);
    ASSERT_EQ(CV_8UC3, img.type());
    EXPECT_EQ(Vec3b(0, 128, 255), img.at<Vec3b>(0, 0));  // BGR
    std::remove(path.c_str());
}

}}  // namespace
