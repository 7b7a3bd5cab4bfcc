// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_soak: a long run of the estimator as a camera application uses it, to see that memory
// stays flat and every output stays well-formed. A generated video (a moving scene whose frame
// size and pixel type change every few frames: 8-bit colour, grey and BGRA, 16-bit, float) is
// shared by several estimators, each on its own thread; every --sample-every frames all threads
// pause between two frames and the process's resident memory is sampled, so that it measures what
// the process keeps (caches, arenas, a leak if any) and not which frames happen to be in flight.
// Prints one line per sample and a summary; exits 1 on any malformed
// depth map (wrong size or type, non-finite or negative values) or error.
//   tstdepth_soak --model=models/tst.onnx --frames=10000 --estimators=3 --csv=soak.csv
// doc/reliability.md ("Soak") has the measured runs.
#include <opencv2/core.hpp>
#include <opencv2/core/utility.hpp>
#include <opencv2/core/utils/logger.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/tstdepth.hpp>
#include "sample_utils.hpp"

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cmath>
#include <fstream>
#include <iostream>
#include <mutex>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

// The resident set size of this process in KiB (Linux /proc), -1 where it cannot be read.
long residentKiB()
{
    std::ifstream status("/proc/self/status");
    std::string key;
    while (status >> key)
    {
        if (key == "VmRSS:")
        {
            long kib = -1;
            status >> kib;
            return kib;
        }
        status.ignore(1 << 20, '\n');
    }
    return -1;
}

// Frame `index` of the generated video: a sky-to-floor gradient with a box that moves and grows,
// at one of a cycle of sizes and pixel types (a new one every 7 frames, so each estimator sees
// every combination), like a camera app whose stream is reconfigured.
const long kVideoCycle = 7 * 7 * 5;  // frames until the sizes and types repeat

cv::Mat videoFrame(long index)
{
    static const cv::Size sizes[] = {{320, 240}, {640, 480}, {97, 61},  {1280, 720},
                                     {240, 320}, {2, 2},     {500, 375}};
    static const int types[] = {CV_8UC3, CV_8UC1, CV_8UC4, CV_16UC3, CV_32FC3};
    const long phase = index / 7;
    const cv::Size size = sizes[phase % 7];
    const int type = types[(phase / 7) % 5];
    cv::Mat bgr(size, CV_8UC3);
    for (int y = 0; y < size.height; y++)
        bgr.row(y).setTo(cv::Scalar(200 - 150.0 * y / size.height, 180, 90 + 100.0 * y / size.height));
    const int t = (int)(index % 97);
    const cv::Rect box(size.width * t / 120, size.height / 3, std::max(1, size.width / 6 + t),
                       std::max(1, size.height / 3));
    cv::rectangle(bgr, box & cv::Rect(cv::Point(), size), cv::Scalar(40, 60 + t, 200), cv::FILLED);
    cv::Mat frame;
    switch (type)
    {
    case CV_8UC1: cv::cvtColor(bgr, frame, cv::COLOR_BGR2GRAY); break;
    case CV_8UC4: cv::cvtColor(bgr, frame, cv::COLOR_BGR2BGRA); break;
    case CV_16UC3: bgr.convertTo(frame, CV_16U, 257.0); break;
    case CV_32FC3: bgr.convertTo(frame, CV_32F, 1.0 / 255); break;
    default: frame = bgr;
    }
    return frame;
}

// A reusable rendezvous of a fixed number of threads (std::barrier is C++20).
class Barrier
{
public:
    explicit Barrier(int parties) : parties_(parties) {}
    void wait()
    {
        std::unique_lock<std::mutex> lock(m_);
        const long generation = generation_;
        if (++arrived_ == parties_)
        {
            arrived_ = 0;
            generation_++;
            cv_.notify_all();
        }
        else
            cv_.wait(lock, [&] { return generation_ != generation; });
    }

private:
    std::mutex m_;
    std::condition_variable cv_;
    const int parties_;
    int arrived_ = 0;
    long generation_ = 0;
};

// Empty when the depth map keeps the estimator's contract for this frame, else what is wrong.
std::string checkDepth(const cv::Mat& frame, const cv::Mat& depth)
{
    if (depth.size() != frame.size() || depth.type() != CV_32FC1)
        return cv::format("depth %dx%d type %d for a %dx%d frame", depth.cols, depth.rows, depth.type(),
                          frame.cols, frame.rows);
    for (int y = 0; y < depth.rows; y++)
    {
        const float* d = depth.ptr<float>(y);
        for (int x = 0; x < depth.cols; x++)
            if (!std::isfinite(d[x]) || d[x] < 0)
                return cv::format("depth %g at (%d, %d)", d[x], x, y);
    }
    return std::string();
}

}  // namespace

int main(int argc, char** argv)
{
    const char* keys = "{help h        |       | print this help }"
                       "{model m       |       | exported TST ONNX model (required) }"
                       "{frames        | 10000 | frames of the generated video, over all estimators }"
                       "{estimators    | 3     | estimators, each on its own thread, sharing the video }"
                       "{threads       | 1     | cv::setNumThreads (the module's layers share one pool) }"
                       "{size s        | 240x320 | network input HxW of every estimator }"
                       "{sample-every  | 490   | frames between two samples of the resident memory (a "
                       "multiple of the video's 245-frame cycle compares like with like) }"
                       "{csv           |       | also write the samples as CSV (frames,rss_kib,seconds) }";
    cv::CommandLineParser parser(argc, argv, keys);
    parser.about("Long-run check: memory flat and every output well-formed over a generated video.");
    if (parser.has("help"))
    {
        parser.printMessage();
        return 0;
    }
    if (tstdepth_samples::reportSpaceSeparatedValue(argc, argv, "tstdepth_soak"))
        return 2;
    try
    {
        const std::string model = parser.get<std::string>("model");
        const long frames = (long)parser.get<double>("frames");
        const int estimators = parser.get<int>("estimators");
        const long sampleEvery = (long)parser.get<double>("sample-every");
        const cv::Size netSize = tstdepth_samples::parseSizeHxW(parser.get<std::string>("size"));
        if (!parser.check())
        {
            parser.printErrors();
            return 2;
        }
        if (model.empty())
            CV_Error(cv::Error::StsBadArg, "--model is required (e.g. --model=models/tst.onnx)");
        if (frames < 1 || estimators < 1 || estimators > 64 || sampleEvery < 1)
            CV_Error(cv::Error::StsBadArg,
                     "--frames and --sample-every must be >= 1, --estimators in [1, 64]");
        if (sampleEvery % kVideoCycle != 0)
            std::cout
                << cv::format("note: --sample-every=%ld is not a multiple of the video's %ld-frame cycle: "
                              "samples see different frames in flight",
                              sampleEvery, kVideoCycle)
                << std::endl;
        cv::setNumThreads(parser.get<int>("threads"));
        cv::utils::logging::setLogLevel(cv::utils::logging::LOG_LEVEL_ERROR);

        cv::tstdepth::DepthEstimator::Params params;
        params.inputSize = netSize;
        std::vector<cv::Ptr<cv::tstdepth::DepthEstimator>> pool;
        for (int i = 0; i < estimators; i++)
            pool.push_back(cv::tstdepth::DepthEstimator::create(model, params));

        std::ofstream csv;
        if (parser.has("csv"))
        {
            csv.open(parser.get<std::string>("csv"));
            if (!csv)
                CV_Error(cv::Error::StsError,
                         "cannot write --csv file '" + parser.get<std::string>("csv") + "'");
            csv << "frames,rss_kib,seconds\n";
        }
        std::atomic<long> chunkBegin(0), chunkEnd(0);
        std::atomic<bool> failed(false), finished(false);
        std::mutex reportMutex;
        std::string failure;
        std::vector<std::pair<long, long>> rssSamples;  // (frames done, RSS KiB)
        const auto start = std::chrono::steady_clock::now();
        auto seconds = [&]() {
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
        };
        auto sample = [&](long count) {
            const long rss = residentKiB();
            const double s = seconds();
            rssSamples.emplace_back(count, rss);
            std::cout << cv::format("frames %7ld  rss %8ld KiB  %7.1f s  %6.1f frames/s", count, rss, s,
                                    count / std::max(s, 1e-9))
                      << std::endl;
            if (csv.is_open())
                csv << count << "," << rss << "," << s << "\n";
        };
        // Frames go out in chunks of --sample-every, estimator e taking frames e, e + E, ... of
        // each; the workers meet the main thread at the barrier and wait there while it samples.
        // With chunks of whole video cycles every sample finds the same last frames in the same
        // estimators, so the retained memory is comparable from sample to sample.
        Barrier barrier(estimators + 1);
        auto worker = [&](int e) {
            cv::Mat depth;
            for (;;)
            {
                barrier.wait();  // a chunk is ready, or the run is over
                if (finished)
                    return;
                for (long i = chunkBegin + e; i < chunkEnd && !failed; i += estimators)
                {
                    const cv::Mat frame = videoFrame(i);
                    std::string problem;
                    try
                    {
                        pool[e]->estimate(frame, depth);
                        problem = checkDepth(frame, depth);
                    }
                    catch (const cv::Exception& ex)
                    {
                        problem = ex.what();
                    }
                    if (!problem.empty())
                    {
                        std::lock_guard<std::mutex> lock(reportMutex);
                        if (!failed.exchange(true))
                            failure = cv::format("frame %ld (estimator %d): ", i, e) + problem;
                    }
                }
                barrier.wait();  // the chunk is done
            }
        };
        std::vector<std::thread> threads;
        for (int e = 0; e < estimators; e++)
            threads.emplace_back(worker, e);
        sample(0);
        long done = 0;
        for (long begin = 0; begin < frames && !failed; begin += sampleEvery)
        {
            chunkBegin = begin;
            chunkEnd = std::min(frames, begin + sampleEvery);
            barrier.wait();
            barrier.wait();
            done = chunkEnd;
            if (!failed)
                sample(done);
        }
        finished = true;
        barrier.wait();
        for (std::thread& t : threads)
            t.join();
        if (failed)
            CV_Error(cv::Error::StsError, failure);
        // Memory after warm-up: the samples taken once every size and type has been seen, i.e.
        // after a whole video cycle (the last sample if the run is shorter).
        long low = -1, high = -1;
        for (const auto& s : rssSamples)
            if (s.first >= std::min(kVideoCycle, done))
            {
                low = low < 0 ? s.second : std::min(low, s.second);
                high = std::max(high, s.second);
            }
        std::cout << cv::format("tstdepth_soak: %ld frames, %d estimators, %.1f frames/s; resident memory "
                                "after warm-up %ld..%ld KiB (spread %ld KiB)",
                                done, estimators, done / seconds(), low, high, high - low)
                  << std::endl;
        return 0;
    }
    catch (const cv::Exception& e)
    {
        std::cerr << "tstdepth_soak: error: " << e.what() << std::endl;
        return 1;
    }
}
