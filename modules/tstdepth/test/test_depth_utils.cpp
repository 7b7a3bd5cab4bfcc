// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// depthToPointCloud, writePointCloudPLY and colorizeDepth against hand-computed values.
#include "test_precomp.hpp"

#include <opencv2/imgproc.hpp>
#include <cstdio>
#include <fstream>
#include <sstream>

namespace opencv_test { namespace {

TEST(DepthToPointCloud, hand_computed_points)
{
    // fx 500, fy 400, cx 2, cy 1: pixel (u, v) at depth z is ((u-2) z / 500, (v-1) z / 400, z).
    Mat depth = (Mat_<float>(2, 3) << 1.0f, 2.0f, 0.0f, 4.0f, std::numeric_limits<float>::quiet_NaN(), 10.0f);
    const Matx33d K(500, 0, 2, 0, 400, 1, 0, 0, 1);
    Mat xyz;
    tstdepth::depthToPointCloud(depth, K, xyz);
    ASSERT_EQ(xyz.type(), CV_32FC3);
    ASSERT_EQ(xyz.size(), depth.size());
    const Vec3f p00 = xyz.at<Vec3f>(0, 0), p01 = xyz.at<Vec3f>(0, 1), p10 = xyz.at<Vec3f>(1, 0);
    const Vec3f p12 = xyz.at<Vec3f>(1, 2);
    EXPECT_FLOAT_EQ(p00[0], -2.0f * 1 / 500);
    EXPECT_FLOAT_EQ(p00[1], -1.0f * 1 / 400);
    EXPECT_FLOAT_EQ(p00[2], 1.f);
    EXPECT_FLOAT_EQ(p01[0], -1.0f * 2 / 500);
    EXPECT_FLOAT_EQ(p01[1], -1.0f * 2 / 400);
    EXPECT_FLOAT_EQ(p01[2], 2.f);
    EXPECT_FLOAT_EQ(p10[0], -2.0f * 4 / 500);
    EXPECT_FLOAT_EQ(p10[1], 0.f);
    EXPECT_FLOAT_EQ(p10[2], 4.f);
    EXPECT_FLOAT_EQ(p12[0], 0.f);
    EXPECT_FLOAT_EQ(p12[1], 0.f);
    EXPECT_FLOAT_EQ(p12[2], 10.f);
    EXPECT_TRUE(std::isnan(xyz.at<Vec3f>(0, 2)[2]));  // depth 0: invalid
    EXPECT_TRUE(std::isnan(xyz.at<Vec3f>(1, 1)[0]));  // NaN depth: invalid
}

TEST(DepthToPointCloud, projects_back_to_its_pixel)
{
    RNG rng(4);
    Mat depth(48, 64, CV_32F);
    rng.fill(depth, RNG::UNIFORM, 0.5, 8.0);
    const Matx33d K(518.86, 0, 325.58, 0, 519.47, 253.74, 0, 0, 1);  // NYU's intrinsics
    Mat xyz;
    tstdepth::depthToPointCloud(depth, K, xyz);
    for (int v = 0; v < depth.rows; v += 7)
        for (int u = 0; u < depth.cols; u += 5)
        {
            const Vec3f p = xyz.at<Vec3f>(v, u);
            EXPECT_NEAR(K(0, 0) * p[0] / p[2] + K(0, 2), u, 1e-3);
            EXPECT_NEAR(K(1, 1) * p[1] / p[2] + K(1, 2), v, 1e-3);
        }
}

TEST(DepthToPointCloud, bad_input_is_an_exception)
{
    Mat xyz;
    const Matx33d K(500, 0, 2, 0, 400, 1, 0, 0, 1);
    EXPECT_THROW(tstdepth::depthToPointCloud(Mat(), K, xyz), cv::Exception);
    EXPECT_THROW(tstdepth::depthToPointCloud(Mat(2, 2, CV_64F, Scalar(1)), K, xyz), cv::Exception);
    EXPECT_THROW(tstdepth::depthToPointCloud(Mat(2, 2, CV_32F, Scalar(1)), Mat::eye(2, 2, CV_64F), xyz),
                 cv::Exception);
    EXPECT_THROW(tstdepth::depthToPointCloud(Mat(2, 2, CV_32F, Scalar(1)), Matx33d(0, 0, 1, 0, 1, 1, 0, 0, 1),
                                             xyz),
                 cv::Exception);
}

TEST(WritePointCloudPLY, written_and_read_back)
{
    Mat depth = (Mat_<float>(1, 3) << 1.5f, 0.f, 3.f);
    Mat bgr(1, 3, CV_8UC3);
    bgr.at<Vec3b>(0, 0) = Vec3b(10, 20, 30);
    bgr.at<Vec3b>(0, 2) = Vec3b(40, 50, 60);
    Mat xyz;
    tstdepth::depthToPointCloud(depth, Matx33d(100, 0, 1, 0, 100, 0, 0, 0, 1), xyz);
    const std::string path = cv::tempfile(".ply");
    tstdepth::writePointCloudPLY(path, xyz, bgr);

    std::ifstream f(path);
    std::string line, header;
    int vertices = -1;
    while (std::getline(f, line) && line != "end_header")
    {
        header += line + "\n";
        std::sscanf(line.c_str(), "element vertex %d", &vertices);
    }
    EXPECT_EQ(vertices, 2) << "the invalid pixel is left out";
    EXPECT_NE(header.find("property uchar red"), std::string::npos);
    float x, y, z;
    int r, g, b;
    ASSERT_TRUE(bool(f >> x >> y >> z >> r >> g >> b));
    EXPECT_NEAR(x, -1.5f / 100, 1e-6);
    EXPECT_NEAR(y, 0, 1e-6);
    EXPECT_NEAR(z, 1.5f, 1e-6);
    EXPECT_EQ(r, 30);
    EXPECT_EQ(g, 20);
    EXPECT_EQ(b, 10);  // PLY stores RGB
    ASSERT_TRUE(bool(f >> x >> y >> z >> r >> g >> b));
    EXPECT_NEAR(x, 1 * 3.f / 100, 1e-6);
    EXPECT_NEAR(z, 3.f, 1e-6);
    EXPECT_EQ(r, 60);
    std::remove(path.c_str());
}

TEST(WritePointCloudPLY, unwritable_path_and_bad_input_are_exceptions)
{
    Mat xyz(2, 2, CV_32FC3, Scalar::all(1));
    EXPECT_THROW(tstdepth::writePointCloudPLY("/nonexistent/dir/cloud.ply", xyz), cv::Exception);
    EXPECT_THROW(tstdepth::writePointCloudPLY(cv::tempfile(".ply"), Mat(2, 2, CV_32FC1, Scalar(1))),
                 cv::Exception);
    EXPECT_THROW(tstdepth::writePointCloudPLY(cv::tempfile(".ply"), xyz, Mat(3, 3, CV_8UC3)), cv::Exception);
}

TEST(ColorizeDepth, near_is_warm_and_invalid_is_black)
{
    Mat depth = (Mat_<float>(1, 4) << 1.f, 5.f, 0.f, std::numeric_limits<float>::quiet_NaN());
    Mat bgr;
    tstdepth::colorizeDepth(depth, bgr, 1.0, 5.0, COLORMAP_TURBO);
    ASSERT_EQ(bgr.type(), CV_8UC3);
    Mat lut(1, 2, CV_8U), lutColors;
    lut.at<uchar>(0) = 255;  // nearest -> top of the colormap (TURBO: dark red)
    lut.at<uchar>(1) = 0;  // farthest -> bottom (TURBO: dark blue)
    applyColorMap(lut, lutColors, COLORMAP_TURBO);
    EXPECT_EQ(bgr.at<Vec3b>(0, 0), lutColors.at<Vec3b>(0, 0));
    EXPECT_EQ(bgr.at<Vec3b>(0, 1), lutColors.at<Vec3b>(0, 1));
    EXPECT_EQ(bgr.at<Vec3b>(0, 2), Vec3b(0, 0, 0));
    EXPECT_EQ(bgr.at<Vec3b>(0, 3), Vec3b(0, 0, 0));
    EXPECT_THROW(tstdepth::colorizeDepth(Mat(), bgr), cv::Exception);
    EXPECT_THROW(tstdepth::colorizeDepth(Mat(2, 2, CV_16U), bgr), cv::Exception);
}

}}  // namespace

namespace opencv_test { namespace {

static std::string writeText(const std::string& name, const std::string& text)
{
    const std::string path = cv::tempfile(name.c_str());
    std::ofstream(path) << text;
    return path;
}

static const char* const kCalibrationYaml =
    "%YAML:1.0\n---\nimage_width: 640\nimage_height: 480\ncamera_matrix: !!opencv-matrix\n"
    "   rows: 3\n   cols: 3\n   dt: d\n   data: [ 518.8579, 0., 325.5824, 0., 519.4696, 253.7362, 0., 0., 1. "
    "]\n";

TEST(CameraIntrinsics, reads_what_the_calibration_sample_writes)
{
    Matx33d K;
    Size size;
    tstdepth::readCameraIntrinsics(writeText(".yml", kCalibrationYaml), K, size);
    EXPECT_EQ(K(0, 0), 518.8579);
    EXPECT_EQ(K(1, 1), 519.4696);
    EXPECT_EQ(K(0, 2), 325.5824);
    EXPECT_EQ(K(1, 2), 253.7362);
    EXPECT_EQ(size, Size(640, 480));
    // The same written by FileStorage itself, in JSON and XML, without an image size.
    for (const char* ext : {".json", ".xml"})
    {
        const std::string path = cv::tempfile(ext);
        {
            FileStorage fs(path, FileStorage::WRITE);
            fs << "camera_matrix" << Mat(Matx33d(600, 0.5, 320, 0, 610, 240, 0, 0, 1));
        }
        tstdepth::readCameraIntrinsics(path, K, size);
        EXPECT_EQ(K, Matx33d(600, 0.5, 320, 0, 610, 240, 0, 0, 1)) << ext;
        EXPECT_EQ(size, Size()) << ext;
    }
    // With a UTF-8 byte order mark, as some editors save it.
    tstdepth::readCameraIntrinsics(writeText(".yml", std::string("\xEF\xBB\xBF") + kCalibrationYaml), K,
                                   size);
    EXPECT_EQ(K(0, 0), 518.8579);
    // A plain list of nine numbers (hand-written JSON).
    tstdepth::readCameraIntrinsics(writeText(".json",
                                             "{ \"camera_matrix\": [700, 0, 300, 0, 700, 200, 0, 0, 1] }"),
                                   K, size);
    EXPECT_EQ(K, Matx33d(700, 0, 300, 0, 700, 200, 0, 0, 1));
}

TEST(CameraIntrinsics, bad_files_are_clear_exceptions)
{
    Matx33d K;
    Size size;
    const std::string header = "%YAML:1.0\n---\n";
    auto matrix = [&](const std::string& rows, const std::string& cols, const std::string& data) {
        return header + "camera_matrix: !!opencv-matrix\n   rows: " + rows + "\n   cols: " + cols +
               "\n   dt: d\n   data: [ " + data + " ]\n";
    };
    struct Case
    {
        std::string text, says;
    };
    const std::vector<Case> cases = {
        {header + "focal: 500\n", "no camera_matrix"},
        {matrix("2", "3", "500, 0, 320, 0, 500, 240"), "3x3"},
        {matrix("3", "3", "500, 0, 320, 0, .nan, 240, 0, 0, 1"), "NaN or Inf"},
        {matrix("3", "3", "-500, 0, 320, 0, 500, 240, 0, 0, 1"), "must be > 0"},
        {matrix("3", "3", "500, 0, 320, 0, 500, 240, 0, 0, 2"), "not an intrinsics matrix"},
        {matrix("3", "3", "500, 0, 320, 0, 500, 240, 0, 0, 1") + "image_width: 640\n", "both"},
        {matrix("3", "3", "500, 0, 320, 0, 500, 240, 0, 0, 1") + "image_width: 0\nimage_height: 480\n",
         "positive"},
        {header + "camera_matrix: \"a string\"\n", "camera_matrix"},
        // Found by fuzz_camera_file: a declared size that the reader must not allocate.
        {matrix("2000000000", "3", "1"), "3x3"},
        // Found by fuzz_camera_file: OpenCV's YAML parser throws std::length_error on this one.
        {header + "camera_matrix: !!opencv-matrix\n   rows: 3\n   : [ 6 3\n   dt: d\n   data: [ 518.8579, "
                  "0\"type_id\": \"x\",\n        \"r.\xff\xfe"
                  "0., 1. ]\n",
         "camera file"},
        {matrix("3", "3", "500, 0, 320, 0, 500, 240, 0, 0"), "3x3"},
        {matrix("3", "3", "500, 0, 320, 0, 500, 240, 0, 0, \"one\""), "numbers"},
        {header + "camera_matrix: [1, 2\n", "camera file"},
        {std::string("\x89PNG\r\n\x1a\n\0\0\0 binary", 18), "NUL bytes"},
        {std::string("\x1f\x8b\x08\x00 compressed", 15), "gzip"},
        // OpenCV 4.6's YAML parser loops forever on these (found by fuzz_camera_file): a document
        // that ends at a de-indented line, and text after a '...' end marker.
        {"%YAML:1.0\n   camera_matrix: 3\na  -\n", "column 0"},
        {"%YAML:1.0\ncamera_matrix: 1\n...-\n", "more than one YAML document"},
        {"%YAML:1.0\n--- camera_matrix: 1\n", "own line"},
        {"%YAML:1.0\n{camera_matrix: 1}\n", "column 0"},
        {matrix("3", "3", "500, 0, 320, 0, 500, 240, 0, 0, 1") + "# " + std::string(1 << 20, 'x') + "\n",
         "is larger than 1048576 bytes: not a calibration file"},
    };
    for (const Case& c : cases)
    {
        const std::string path = writeText(".yml", c.text);
        try
        {
            tstdepth::readCameraIntrinsics(path, K, size);
            ADD_FAILURE() << "no exception for:\n" << c.text;
        }
        catch (const cv::Exception& e)
        {
            EXPECT_NE(std::string(e.what()).find(c.says), std::string::npos) << e.what();
            EXPECT_NE(std::string(e.what()).find(path), std::string::npos)
                << "the message names the file: " << e.what();
        }
    }
    const std::string missing = cv::tempfile(".yml");
    EXPECT_CV_ERROR(tstdepth::readCameraIntrinsics(missing, K, size),
                    "cannot open camera file '" + missing + "' (missing or unreadable)");
}

}}  // namespace
