// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_bench: the cv::tstdepth / cv::dnn side of perf/compare_peers.sh. A small timing server
// that loads models once and then times them on request, so that a driver can interleave it with
// other engines (ONNX Runtime, PyTorch) run by their own processes. Protocol, one line each way:
//   load KEY estimate|net MODEL H W [fp32|bf16|int8]  ->  ok   (the precision of the module's layers)
//   run KEY ITERS                     ->  ms T1 T2 ...   (one wall-clock time per iteration)
//   quit
// "estimate" times DepthEstimator::estimate on an 8-bit W x H BGR image (pre/postprocessing
// included); "net" times the bare cv::dnn::Net::forward of a 1 x 3 x H x W blob (any ONNX model:
// the dnn form with the module's layers or a standard-op export). Errors are answered "error MSG".
//   tstdepth_bench --threads=2 < commands
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/tstdepth.hpp>
#include "sample_utils.hpp"

#include <iostream>
#include <map>
#include <sstream>
#include <string>

namespace {

struct Engine
{
    bool estimate = false;
    cv::Ptr<cv::tstdepth::DepthEstimator> estimator;
    cv::dnn::Net net;
    cv::Mat image, blob, depth;

    void once()
    {
        if (estimate)
            estimator->estimate(image, depth);
        else
        {
            net.setInput(blob);
            depth = net.forward();
        }
    }
};

}  // namespace

int main(int argc, char** argv)
{
    const char* keys = "{help h | | print this help }{threads | 2 | cv::setNumThreads }";
    cv::CommandLineParser parser(argc, argv, keys);
    parser.about("Timing server for perf/compare_peers.sh (protocol in the source's header).");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    if (tstdepth_samples::reportSpaceSeparatedValue(argc, argv, "tstdepth_bench"))
        return 2;
    cv::setNumThreads(parser.get<int>("threads"));
    cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);
    std::map<std::string, Engine> engines;
    std::string line;
    while (std::getline(std::cin, line))
    {
        std::istringstream in(line);
        std::string cmd, key;
        in >> cmd >> key;
        if (cmd == "quit" || cmd.empty())
            break;
        try
        {
            if (cmd == "load")
            {
                std::string kind, model;
                int h = 0, w = 0;
                std::string precisionText = "fp32";
                in >> kind >> model >> h >> w;
                if (!in || h <= 0 || w <= 0 || (kind != "estimate" && kind != "net"))
                    CV_Error(cv::Error::StsBadArg, "usage: load KEY estimate|net MODEL H W [fp32|bf16|int8]");
                in >> precisionText;
                const int precision = tstdepth_samples::parsePrecision(precisionText, "load");
                Engine e;
                e.estimate = kind == "estimate";
                cv::RNG rng(1);
                if (e.estimate)
                {
                    cv::tstdepth::DepthEstimator::Params p;
                    p.inputSize = cv::Size(w, h);
                    p.precision = precision;
                    e.estimator = cv::tstdepth::DepthEstimator::create(model, p);
                    e.image.create(h, w, CV_8UC3);
                    rng.fill(e.image, cv::RNG::UNIFORM, 0, 256);
                }
                else
                {
                    e.net = cv::tstdepth::readModel(model);
                    cv::tstdepth::setPrecision(e.net, precision);
                    e.blob.create(std::vector<int>{1, 3, h, w}, CV_32F);
                    rng.fill(e.blob, cv::RNG::UNIFORM, -2, 2);
                }
                e.once();  // allocation and layer fusion happen in the first forward
                engines[key] = e;
                std::cout << "ok" << std::endl;
            }
            else if (cmd == "run")
            {
                int iters = 0;
                in >> iters;
                auto it = engines.find(key);
                if (it == engines.end() || iters <= 0)
                    CV_Error(cv::Error::StsBadArg, "run: unknown key '" + key + "' or ITERS <= 0");
                std::ostringstream out;
                out << "ms";
                for (int i = 0; i < iters; i++)
                {
                    const int64 t0 = cv::getTickCount();
                    it->second.once();
                    out << " " << (cv::getTickCount() - t0) * 1000.0 / cv::getTickFrequency();
                }
                std::cout << out.str() << std::endl;
            }
            else
                CV_Error(cv::Error::StsBadArg, "unknown command '" + cmd + "'");
        }
        catch (const cv::Exception& e)
        {
            std::string msg = e.what();
            for (char& c : msg)
                if (c == '\n')
                    c = ' ';
            std::cout << "error " << msg << std::endl;
        }
    }
    return 0;
}
