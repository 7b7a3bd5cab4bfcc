// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_info: loads an exported TST model through cv::dnn and prints its size the way the paper
// counts it (parameters, thop-convention GMACs), plus the attention matmuls and the output resize
// that the paper's count leaves out.
//   tstdepth_info --model=models/tst.onnx --size=480x640
//   tstdepth_info --model=models/tst.onnx --size=240x320,480x640,192x640,384x1280
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/tstdepth.hpp>
#include "sample_utils.hpp"

#include <cstdio>
#include <iostream>
#include <sstream>

static const char* const kKeys =
    "{help h usage ? |          | print this help }"
    "{model m        | <none>   | exported TST ONNX model (cv::dnn form) }"
    "{size s         | 480x640  | input size(s) HxW, comma separated; 'paper' = the paper's four }";

static std::vector<cv::Size> parseSizes(std::string text)
{
    if (text == "paper")
        text = "240x320,480x640,192x640,384x1280";
    std::vector<cv::Size> sizes;
    std::stringstream list(text);
    std::string item;
    while (std::getline(list, item, ','))
        sizes.push_back(tstdepth_samples::parseSizeHxW(item));
    if (sizes.empty())
        CV_Error(cv::Error::StsBadArg, "--size: no size given");
    return sizes;
}

int main(int argc, char** argv)
{
    cv::CommandLineParser parser(argc, argv, kKeys);
    parser.about("Prints parameters and MACs of an exported TST model, counted as in the paper "
                 "(thop <= 0.0.31: conv MACs incl. bias, BatchNorm 2 ops/element, bilinear "
                 "upsampling 11 ops/output element; attention matmuls and the final resize apart).");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    if (tstdepth_samples::reportSpaceSeparatedValue(argc, argv, "tstdepth_info"))
        return 2;
    const std::string modelPath = parser.get<std::string>("model");
    const std::string sizeText = parser.get<std::string>("size");
    if (!parser.check())
    {
        parser.printErrors();
        return 2;
    }
    try
    {
        const std::vector<cv::Size> sizes = parseSizes(sizeText);
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);  // a warning per custom node
        cv::tstdepth::registerLayers();
        cv::dnn::Net net = cv::tstdepth::readModel(modelPath);  // validated before cv::dnn parses it
        std::cout << "model: " << modelPath << "\n";
        std::cout << "layers: " << net.getLayerNames().size() << "\n";
        // what --precision=bf16 / int8 / Params::precision can use on this machine
        std::cout << "precision_bf16: "
                  << (cv::tstdepth::isPrecisionSupported(cv::tstdepth::PRECISION_BF16) ? "supported"
                                                                                       : "unsupported")
                  << "\n";
        std::cout << "precision_int8: "
                  << (cv::tstdepth::isPrecisionSupported(cv::tstdepth::PRECISION_INT8) ? "supported"
                                                                                       : "unsupported")
                  << "\n";
        bool first = true;
        for (const cv::Size& size : sizes)
        {
            const cv::tstdepth::ModelComplexity c = cv::tstdepth::computeComplexity(net, size);
            if (first)
            {
                std::cout << "params: " << c.params << "\n";
                std::cout << cv::format("params_m: %.2f", c.params / 1e6) << "\n";
                for (const cv::String& type : c.uncountedLayerTypes)
                    std::cout << "warning: layers of type " << type << " hold weights that are not counted\n";
                first = false;
            }
            std::cout << cv::format("size: %dx%d\n", size.height, size.width);
            std::cout << cv::format("gmacs: %.3f\n", c.macs / 1e9);
            std::cout << cv::format("attention_gmacs: %.4f\n", c.attentionMacs / 1e9);
            std::cout << cv::format("output_resize_gmacs: %.4f\n", c.outputResizeMacs / 1e9);
        }
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "tstdepth_info: error: " << e.what() << std::endl;
        return 1;
    }
    return 0;
}
