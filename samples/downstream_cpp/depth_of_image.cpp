// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// depth_of_image: the smallest application of an installed cv::tstdepth. Estimates the metric
// depth of one image with the package's bundled TST model and prints its range; writes the depth
// as a 16-bit PNG of millimetres if an output path is given.
//   depth_of_image IMAGE [OUTPUT.png] [MODEL.onnx]
#include <opencv2/imgcodecs.hpp>
#include <opencv2/tstdepth.hpp>

#include <iostream>

int main(int argc, char** argv)
{
    if (argc < 2 || argc > 4)
    {
        std::cerr << "usage: depth_of_image IMAGE [OUTPUT.png] [MODEL.onnx]\n";
        return 2;
    }
    try
    {
        const std::string model = argc > 3 ? argv[3] : std::string(TSTDEPTH_MODELS_DIR) + "/tst.onnx";
        const cv::Mat image = cv::imread(argv[1]);
        if (image.empty())
            CV_Error(cv::Error::StsError, std::string("cannot read image '") + argv[1] + "'");
        cv::Ptr<cv::tstdepth::DepthEstimator> estimator = cv::tstdepth::DepthEstimator::create(model);
        cv::Mat depth;
        estimator->estimate(image, depth);
        double lo = 0, hi = 0;
        cv::minMaxLoc(depth, &lo, &hi);
        std::cout << cv::format("%s: %dx%d, depth %.2f-%.2f m", argv[1], depth.cols, depth.rows, lo, hi)
                  << std::endl;
        if (argc > 2)
        {
            cv::Mat mm;
            depth.convertTo(mm, CV_16U, 1000.0);
            if (!cv::imwrite(argv[2], mm))
                CV_Error(cv::Error::StsError, std::string("cannot write '") + argv[2] + "'");
        }
        return 0;
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "depth_of_image: error: " << e.what() << std::endl;
        return 1;
    }
}
