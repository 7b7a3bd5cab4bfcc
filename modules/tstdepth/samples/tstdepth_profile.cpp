// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_profile: where a forward of an exported TST model spends its time, layer by layer, at
// one input size and precision (cv::dnn's per-layer timings, Net::getPerfProfile, medians over
// --runs forwards of a random input). The per-layer table is what perf/NOTES.md's profiles read;
// compare precisions or sizes as ratios inside one run of the machine, not across runs.
//   tstdepth_profile --model=models/tst.onnx --size=480x640 --precision=int8 --runs=30
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/dnn.hpp>
#include <opencv2/tstdepth.hpp>
#include "sample_utils.hpp"

#include <algorithm>
#include <iostream>
#include <map>
#include <vector>

static const char* const kKeys = "{help h usage ? |         | print this help }"
                                 "{model m        | <none>  | exported TST ONNX model (cv::dnn form) }"
                                 "{size s         | 480x640 | network input HxW }"
                                 "{precision      | fp32    | fp32, bf16 or int8 }"
                                 "{threads        | 2       | cv::setNumThreads }"
                                 "{runs           | 20      | timed forwards (the medians are over these) }"
                                 "{warmup         | 3       | untimed forwards before them }";

static double median(std::vector<double> v)
{
    CV_Assert(!v.empty());
    std::sort(v.begin(), v.end());
    const size_t n = v.size();
    return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

int main(int argc, char** argv)
{
    cv::CommandLineParser parser(argc, argv, kKeys);
    parser.about("Per-layer time of a TST model's forward (medians of cv::dnn's layer timings).");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    if (tstdepth_samples::reportSpaceSeparatedValue(argc, argv, "tstdepth_profile"))
        return 2;
    const std::string modelPath = parser.get<std::string>("model");
    const std::string sizeText = parser.get<std::string>("size");
    const std::string precisionText = parser.get<std::string>("precision");
    const int threads = parser.get<int>("threads");
    const int runs = parser.get<int>("runs");
    const int warmup = parser.get<int>("warmup");
    if (!parser.check())
    {
        parser.printErrors();
        return 2;
    }
    try
    {
        const cv::Size size = tstdepth_samples::parseSizeHxW(sizeText);
        const int precision = tstdepth_samples::parsePrecision(precisionText);
        if (runs < 1 || warmup < 0 || threads < 1)
            CV_Error(cv::Error::StsBadArg, "--runs and --threads must be >= 1 and --warmup >= 0");
        cv::setNumThreads(threads);
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);  // a warning per custom node
        cv::tstdepth::registerLayers();
        cv::dnn::Net net = cv::tstdepth::readModel(modelPath);
        cv::tstdepth::setPrecision(net, precision);

        // Timings do not depend on the values, but a constant image would give the int8 path's
        // blocks degenerate scales: a normalised-image-like random input instead.
        const int shape[] = {1, 3, size.height, size.width};
        cv::Mat input(4, shape, CV_32F);
        cv::RNG(12345).fill(input, cv::RNG::NORMAL, 0.0, 1.0);
        net.setInput(input);

        const std::vector<cv::String> names = net.getLayerNames();
        std::vector<std::vector<double>> layerMs(names.size());
        std::vector<double> forwardMs;
        const double msPerTick = 1000.0 / cv::getTickFrequency();
        for (int r = 0; r < warmup + runs; r++)
        {
            cv::TickMeter tm;
            tm.start();
            net.forward();
            tm.stop();
            if (r < warmup)
                continue;
            forwardMs.push_back(tm.getTimeMilli());
            std::vector<double> ticks;
            net.getPerfProfile(ticks);
            CV_Assert(ticks.size() == names.size());
            for (size_t i = 0; i < ticks.size(); i++)
                layerMs[i].push_back(ticks[i] * msPerTick);
        }

        struct Row
        {
            std::string name, type;
            double ms;
        };
        std::vector<Row> rows;
        std::map<std::string, double> byType;
        double sum = 0;
        for (size_t i = 0; i < names.size(); i++)
        {
            const double ms = median(layerMs[i]);
            if (ms <= 0)
                continue;  // fused into a neighbour: cv::dnn skips it
            const std::string type = net.getLayer(names[i])->type;
            rows.push_back({names[i], type, ms});
            byType[type] += ms;
            sum += ms;
        }
        std::stable_sort(rows.begin(), rows.end(), [](const Row& a, const Row& b) { return a.ms > b.ms; });

        std::cout << "model: " << modelPath << "\n";
        std::cout << cv::format("size: %dx%d\nprecision: %s\nthreads: %d\nruns: %d\n", size.height,
                                size.width, precisionText.c_str(), threads, runs);
        std::cout << cv::format("forward_ms_median: %.3f\n", median(forwardMs));
        std::cout << cv::format("layers_ms_sum: %.3f\n\n", sum);
        std::cout << "| layer | type | median ms | share |\n|---|---|---|---|\n";
        for (const Row& row : rows)
            std::cout << cv::format("| %s | %s | %.3f | %.1f %% |\n", row.name.c_str(), row.type.c_str(),
                                    row.ms, 100.0 * row.ms / sum);
        std::cout << "\n| type | median ms (sum of its layers) | share |\n|---|---|---|\n";
        std::vector<std::pair<double, std::string>> types;
        for (const auto& t : byType)
            types.push_back({t.second, t.first});
        std::sort(types.rbegin(), types.rend());
        for (const auto& t : types)
            std::cout << cv::format("| %s | %.3f | %.1f %% |\n", t.second.c_str(), t.first,
                                    100.0 * t.first / sum);
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "tstdepth_profile: error: " << e.what() << std::endl;
        return 1;
    }
    return 0;
}
