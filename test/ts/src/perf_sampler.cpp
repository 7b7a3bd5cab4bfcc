// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "opencv2/ts/perf_sampler.hpp"

#include <algorithm>

namespace perf { namespace detail {

bool wantAnotherSample(int taken, double elapsed, const LoopLimits& limits)
{
    if (limits.exactIterations >= 0)
        return taken < limits.exactIterations;
    if (taken >= std::max(limits.minSamples, limits.maxSamples))
        return false;
    if (taken < limits.minSamples)
        return true;
    return elapsed < limits.timeLimit;
}

namespace {
double msBetween(Sampler::Clock::time_point a, Sampler::Clock::time_point b)
{
    return std::chrono::duration<double, std::milli>(b - a).count();
}
}  // namespace

void Sampler::closeIteration()
{
    if (currentIsWarmup_)
    {
        ++warmupDone_;
    }
    else if (haveAccumulated_)
    {
        samplesMs_.push_back(accumulatedMs_);
    }
    inLoop_ = false;
    currentIsWarmup_ = false;
    accumulatedMs_ = 0;
    haveAccumulated_ = false;
}

bool Sampler::next(Clock::time_point now)
{
    if (running_)
        stop(now);  // a body that never stopped the timer: count what ran
    if (inLoop_)
        closeIteration();

    if (warmupDone_ < limits_.warmup && limits_.exactIterations != 0)
    {
        inLoop_ = currentIsWarmup_ = true;
        return true;
    }
    if (!budgetStarted_)
    {
        budgetStarted_ = true;
        budgetStart_ = now;
    }
    const double elapsed = std::chrono::duration<double>(now - budgetStart_).count();
    if (!wantAnotherSample(static_cast<int>(samplesMs_.size()), elapsed, limits_))
        return false;
    inLoop_ = true;
    return true;
}

bool Sampler::start(Clock::time_point now)
{
    if (running_)
        return false;
    running_ = true;
    startedAt_ = now;
    return true;
}

bool Sampler::stop(Clock::time_point now)
{
    if (!running_)
        return false;
    running_ = false;
    const double ms = msBetween(startedAt_, now);
    if (inLoop_)
    {
        accumulatedMs_ += ms;
        haveAccumulated_ = true;
    }
    else
    {
        samplesMs_.push_back(ms);  // outside a loop each start/stop pair is a sample
    }
    return true;
}

void Sampler::finish()
{
    if (running_)
    {  // left the loop mid-iteration: that sample is incomplete
        running_ = false;
        inLoop_ = false;
        currentIsWarmup_ = false;
        accumulatedMs_ = 0;
        haveAccumulated_ = false;
        return;
    }
    if (inLoop_)
        closeIteration();
}

}  // namespace detail
}  // namespace perf
