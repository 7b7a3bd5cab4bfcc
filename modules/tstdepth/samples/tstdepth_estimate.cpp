// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_estimate: metric depth for an image, a folder of images, a video or a camera.
//   tstdepth_estimate --model=models/tst.onnx --input=room.jpg --output=depth.png --color=depth_color.png
//   tstdepth_estimate --model=models/tst.onnx --input=frames/ --output=out/
//   tstdepth_estimate --model=models/tst.onnx --input=0 --output=out/ --video=out/side_by_side.avi
// Depth is written as 16-bit PNG at the input's resolution (0 = invalid): in millimetres, or for
// models whose range passes 65.535 m (the outdoor ones) in KITTI's 1/256 m (--depth-unit).
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/filesystem.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <opencv2/tstdepth.hpp>
#include "sample_utils.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>

using namespace cv;

static const char* const kKeys =
    "{help h usage ? |         | print this help }"
    "{model m        | <none>  | TST model (cv::dnn form ONNX), e.g. models/tst.onnx }"
    "{input i        | <none>  | image file, folder of images, video file, or camera index }"
    "{output o       | <none>  | depth PNG path (single image) or output folder }"
    "{color c        |         | colorized depth PNG path (single image); in folder mode *_color.png are "
    "written }"
    "{video          |         | side-by-side (input | colorized depth) video to write, for video/camera "
    "input }"
    "{ply            |         | point cloud PLY path (single image; needs --fx --fy or --camera, --cx --cy "
    "default to the centre) }"
    "{camera         |         | camera intrinsics file (OpenCV YAML/XML/JSON with camera_matrix, as "
    "calibrateCamera's sample writes): metric depth for this lens }"
    "{fx             | 0       | focal length x in pixels of the input images: metric depth for this lens "
    "(0: the model's training camera) }"
    "{fy             | 0       | focal length y in pixels (0: = fx) }"
    "{cx             | -1      | principal point x, for --ply (default: image centre) }"
    "{cy             | -1      | principal point y, for --ply (default: image centre) }"
    "{size s         |         | network input size HxW (default: the model's, e.g. 480x640) }"
    "{frames         | 0       | stop after this many video/camera frames (0 = all) }"
    "{flip           | false   | average with the prediction of the mirrored image (GLPDepth's test-time "
    "flip; twice the time) }"
    "{precision      | fp32    | fp32, bf16 (faster GEMMs on AVX512-BF16 CPUs) or int8 (AVX512-VNNI CPUs); "
    "see doc/custom_ops.md }"
    "{depth-unit     | auto    | the depth PNG's unit: mm, kitti (1/256 m, as KITTI's) or auto (kitti for "
    "models whose range passes 65.535 m, mm otherwise) }";

static void writeOrThrow(const std::string& path, const Mat& image)
{
    bool ok = false;
    try
    {
        ok = imwrite(path, image);
    }
    catch (const cv::Exception&)
    {
        ok = false;
    }
    if (!ok)
        CV_Error(Error::StsError, "cannot write '" + path + "' (does the folder exist and is it writable?)");
}

// Metres as the 16-bit code of `unitsPerMetre` (1000: millimetres, 256: KITTI's); saturates at
// the code's end (65.535 m / 255.996 m); NaN -> 0.
static Mat toDepthCode(const Mat& depth, double unitsPerMetre)
{
    Mat code;
    depth.convertTo(code, CV_16U, unitsPerMetre);
    return code;
}

static bool isImageFile(const std::string& path)
{
    std::string ext = path.substr(path.find_last_of('.') + 1);
    for (char& ch : ext)
        ch = (char)std::tolower(ch);
    return ext == "png" || ext == "jpg" || ext == "jpeg" || ext == "bmp" || ext == "tif" || ext == "tiff" ||
           ext == "ppm" || ext == "pgm" || ext == "webp";
}

static std::string stem(const std::string& path)
{
    const size_t slash = path.find_last_of('/');
    std::string name = slash == std::string::npos ? path : path.substr(slash + 1);
    return name.substr(0, name.find_last_of('.'));
}

int main(int argc, char** argv)
{
    CommandLineParser parser(argc, argv, kKeys);
    parser.about("Estimates metric depth with a Token-Sharing Transformer (TST) model.");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    if (tstdepth_samples::reportSpaceSeparatedValue(argc, argv, "tstdepth_estimate"))
        return 2;
    const std::string modelPath = parser.get<std::string>("model");
    const std::string input = parser.get<std::string>("input");
    const std::string output = parser.get<std::string>("output");
    const std::string colorPath = parser.get<std::string>("color");
    const std::string videoPath = parser.get<std::string>("video");
    const std::string plyPath = parser.get<std::string>("ply");
    const std::string sizeText = parser.get<std::string>("size");
    const std::string precisionText = parser.get<std::string>("precision");
    const std::string cameraPath = parser.get<std::string>("camera");
    const std::string depthUnit = parser.get<std::string>("depth-unit");
    const double fxArg = parser.get<double>("fx"), fyArg = parser.get<double>("fy");
    const double cxArg = parser.get<double>("cx"), cyArg = parser.get<double>("cy");
    const int maxFrames = parser.get<int>("frames");
    const bool flip = parser.get<bool>("flip");
    if (!parser.check())
    {
        parser.printErrors();
        return 2;
    }
    utils::logging::setLogLevel(utils::logging::LOG_LEVEL_ERROR);  // the importer warns per custom node

    try
    {
        tstdepth::DepthEstimator::Params params;
        const tstdepth_samples::CameraOption camera =
            tstdepth_samples::readCameraOption(cameraPath, fxArg, fyArg, cxArg, cyArg);
        const double fx = camera.fx, fy = camera.fy;
        params.fx = fx;
        params.fy = fy;
        if (!sizeText.empty())
            params.inputSize = tstdepth_samples::parseSizeHxW(sizeText);
        params.precision = tstdepth_samples::parsePrecision(precisionText);
        params.flipAverage = flip;
        if (depthUnit != "auto" && depthUnit != "mm" && depthUnit != "kitti")
            CV_Error(Error::StsBadArg, "--depth-unit: expected auto, mm or kitti, got '" + depthUnit + "'");
        Ptr<tstdepth::DepthEstimator> estimator = tstdepth::DepthEstimator::create(modelPath, params);
        const std::string rangeText = estimator->getMetadata("tstdepth.max_depth");
        const bool kittiCode = depthUnit == "kitti" || (depthUnit == "auto" && !rangeText.empty() &&
                                                        std::atof(rangeText.c_str()) > 65.535);
        const double unitsPerMetre = kittiCode ? 256.0 : 1000.0;
        const char* unitName = kittiCode ? "1/256 m, as KITTI's" : "millimetres";
        const Size netSize = estimator->getParams().inputSize;
        std::cout << "model: " << modelPath << " (" << estimator->getMetadata("tstdepth.variant")
                  << "), network input " << netSize.height << "x" << netSize.width;
        if (fx > 0)
            std::cout << " at the model's focal length (camera fx " << fx << ", fy " << (fy > 0 ? fy : fx)
                      << " px: the network input follows each image's size)";
        else
            std::cout
                << " (no --fx / --camera: the images are taken to come from the model's training camera)";
        if (flip)
            std::cout << ", averaged with the mirrored image's prediction";
        std::cout << "\n";

        Mat depth, color;  // of the last processed image
        int frames = 0;
        auto process = [&](const Mat& image, const std::string& depthOut, const std::string& colorOut,
                           const std::string& label) {
            camera.checkImageSize(image.size(), label);
            estimator->estimate(image, depth);
            double forwardMs, totalMs;
            estimator->getLastTimings(forwardMs, totalMs);
            if (!depthOut.empty())
                writeOrThrow(depthOut, toDepthCode(depth, unitsPerMetre));
            tstdepth::colorizeDepth(depth, color);
            if (!colorOut.empty())
                writeOrThrow(colorOut, color);
            double lo, hi;
            minMaxLoc(depth, &lo, &hi);
            std::printf("%s: %dx%d, depth %.2f-%.2f m, %.1f ms (network %.1f ms)%s\n", label.c_str(),
                        image.cols, image.rows, lo, hi, totalMs, forwardMs,
                        frames++ == 0 ? " - the first frame includes cv::dnn's one-time setup" : "");
        };

        if (utils::fs::isDirectory(input))
        {
            std::vector<String> files;
            glob(input, files, false);
            std::vector<String> images;
            for (const String& f : files)
                if (isImageFile(f))
                    images.push_back(f);
            if (images.empty())
                CV_Error(Error::StsObjectNotFound, "no images in folder '" + input + "'");
            utils::fs::createDirectories(output);
            for (const String& f : images)
            {
                const Mat image = imread(f, IMREAD_UNCHANGED);
                if (image.empty())
                    CV_Error(Error::StsError, "cannot read image '" + f + "'");
                process(image, output + "/" + stem(f) + "_depth.png", output + "/" + stem(f) + "_color.png",
                        f);
            }
            std::cout << "wrote " << images.size() << " depth maps to " << output << "\n";
            return 0;
        }

        if (isImageFile(input))
        {
            const Mat image = imread(input, IMREAD_UNCHANGED);
            if (image.empty())
                CV_Error(Error::StsError, "cannot read image '" + input + "' (missing or not an image)");
            process(image, output, colorPath, input);
            std::cout << "depth (16-bit PNG, " << unitName << "): " << output << "\n";
            if (!colorPath.empty())
                std::cout << "colorized depth: " << colorPath << "\n";
            if (!plyPath.empty())
            {
                if (!(fx > 0))
                    CV_Error(
                        Error::StsBadArg,
                        "--ply needs the camera's focal lengths: --fx (and --fy) in pixels, or --camera");
                const Matx33d K(fx, 0, camera.cx >= 0 ? camera.cx : image.cols / 2.0, 0, fy > 0 ? fy : fx,
                                camera.cy >= 0 ? camera.cy : image.rows / 2.0, 0, 0, 1);
                Mat xyz, bgr;
                tstdepth::depthToPointCloud(depth, K, xyz);
                if (image.type() == CV_8UC3)
                    bgr = image;
                tstdepth::writePointCloudPLY(plyPath, xyz, bgr);
                std::cout << "point cloud: " << plyPath << "\n";
            }
            return 0;
        }

        // A video file or a camera index.
        VideoCapture capture;
        const bool isCamera = !input.empty() && input.find_first_not_of("0123456789") == std::string::npos;
        if (isCamera)
            capture.open(std::stoi(input));
        else
            capture.open(input);
        if (!capture.isOpened())
            CV_Error(Error::StsError,
                     "cannot open '" + input + "' as an image, folder, video or camera index");
        utils::fs::createDirectories(output);
        VideoWriter writer;
        Mat frame;
        int count = 0;
        while ((maxFrames <= 0 || count < maxFrames) && capture.read(frame) && !frame.empty())
        {
            const std::string base = format("%s/frame_%06d", output.c_str(), count);
            process(frame, base + "_depth.png", "", format("frame %d", count));
            if (!videoPath.empty())
            {
                Mat side;
                hconcat(frame.channels() == 3 ? frame : color, color, side);
                if (!writer.isOpened() &&
                    !writer.open(videoPath, VideoWriter::fourcc('M', 'J', 'P', 'G'), 15, side.size()))
                    CV_Error(Error::StsError, "cannot write video '" + videoPath + "'");
                writer << side;
            }
            count++;
        }
        std::cout << "processed " << count << " frames into " << output << "\n";
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "tstdepth_estimate: error: " << e.what() << std::endl;
        return 1;
    }
    return 0;
}
