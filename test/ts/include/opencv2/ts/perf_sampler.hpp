// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The sampling loop behind TEST_CYCLE, kept free of GoogleTest and of the
// clock so its policy can be unit-tested with made-up times.
#ifndef TSTDEPTH_OPENCV2_TS_PERF_SAMPLER_HPP
#define TSTDEPTH_OPENCV2_TS_PERF_SAMPLER_HPP

#include <chrono>
#include <vector>

namespace perf { namespace detail {

struct LoopLimits
{
    int minSamples = 10;  // always take at least this many...
    int maxSamples = 100;  // ...and at most max(minSamples, maxSamples)
    double timeLimit = 3.0;  // seconds; past it, stop as soon as minSamples are in
    int warmup = 1;  // untimed iterations first
    int exactIterations = -1;  // >= 0: exactly this many samples (declare.iterations)
};

// Should another sample be taken, given `taken` samples so far and `elapsed`
// seconds since the first sampled iteration began?
bool wantAnotherSample(int taken, double elapsed, const LoopLimits& limits);

// One perf test's timer. In a loop (TEST_CYCLE), next() opens an iteration and
// start()/stop() pairs within it add up to that iteration's sample, so a body
// may pause the timer around setup. Outside a loop each start()/stop() pair is
// one sample, as with OpenCV's startTimer()/stopTimer().
class Sampler
{
public:
    using Clock = std::chrono::steady_clock;

    explicit Sampler(const LoopLimits& limits = LoopLimits()) : limits_(limits) {}

    LoopLimits& limits() { return limits_; }

    // Closes the open iteration (if any) and says whether to run another.
    bool next(Clock::time_point now);
    // False if the timer was already running (the call is then ignored).
    bool start(Clock::time_point now);
    // False if the timer was not running.
    bool stop(Clock::time_point now);
    // Ends sampling: a closed iteration is kept, one with the timer still running
    // (the body left the loop early) is dropped.
    void finish();

    bool running() const { return running_; }
    const std::vector<double>& samplesMs() const { return samplesMs_; }

private:
    void closeIteration();

    LoopLimits limits_;
    std::vector<double> samplesMs_;
    bool inLoop_ = false;  // next() has opened an iteration that is not closed yet
    bool running_ = false;
    int warmupDone_ = 0;
    bool currentIsWarmup_ = false;
    double accumulatedMs_ = 0;  // timed so far in the open iteration
    bool haveAccumulated_ = false;
    Clock::time_point startedAt_{};
    Clock::time_point budgetStart_{};
    bool budgetStarted_ = false;
};

}  // namespace detail
}  // namespace perf

#endif  // TSTDEPTH_OPENCV2_TS_PERF_SAMPLER_HPP
