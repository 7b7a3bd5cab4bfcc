// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Why the module has its own threads (perf/NOTES.md change 16): Debian's OpenCV runs
// parallel_for_ on TBB, whose second thread took few of the short two-stripe loops TST's layers
// make, so two threads gained much less than with this pool. TBB gives no say in which thread
// runs which stripe either, and TST's layers cut each feature map into bands of rows: here thread
// t always starts on the t-th share of the stripes, so that consecutive layers cut their maps
// alike and a thread can find the rows it wrote in its own cache. An idle worker spins (giving
// its core away now and then) for a while before it sleeps (layers follow each other within
// microseconds).
//
// Protocol, for one call: the caller writes the job, then publishes it in `state_` (generation
// << 32 | a bit per worker invited). A worker joins by clearing its bit (CAS), so once the caller
// has closed the job (all bits cleared) no worker can join late, and the caller waits only for
// those that joined. Stripes are claimed per share from its front (the owner) or its back (the
// others), one CAS on the share's packed (front, back) each.
#include "runtime.hpp"

#include <opencv2/core/utility.hpp>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>
#if defined(__x86_64__) || defined(_M_X64) || defined(__i386__)
#include <immintrin.h>
#define TSTDEPTH_PAUSE() _mm_pause()
#else
#define TSTDEPTH_PAUSE() std::this_thread::yield()
#endif

namespace cv { namespace tstdepth { namespace runtime {

namespace {

constexpr int kMaxThreads = 32;  // worker bits in the 32 low bits of state_, caller not counted
// How long an idle worker spins before it sleeps: long enough to bridge the gaps between two
// layers and between the frames of a stream processed back to back, short enough not to hold a
// core a user needs between calls.
constexpr std::chrono::microseconds kSpinTime(2000);
// While it spins, a worker gives its core away every so often: with another process busy on the
// machine, a worker that only paused was preempted in the middle of its stripes and the caller
// waited for them (perf/NOTES.md change 19).
constexpr int kYieldEvery = 16;

thread_local bool insideBody = false;

class Pool
{
public:
    static Pool& instance()
    {
        // Never destroyed: the workers may still be waiting when static destructors run at exit.
        static Pool* pool = new Pool;
        return *pool;
    }

    // Runs the job on `threads` threads (caller included) if the pool is free, else returns false.
    bool run(const Range& range, int stripes, int threads, const std::function<void(const Range&)>& body)
    {
        std::unique_lock<std::mutex> busy(busy_, std::try_to_lock);
        if (!busy.owns_lock())
            return false;
        threads = std::min(threads, kMaxThreads + 1);
        while ((int)workers_.size() < threads - 1)
        {
            const int index = (int)workers_.size();
            workers_.emplace_back([this, index] { workerLoop(index); });
        }
        // the job
        body_ = &body;
        range_ = range;
        stripes_ = stripes;
        threads_ = threads;
        for (int t = 0; t < threads; t++)
            shares_[t].frontBack.store(pack(shareBegin(t), shareBegin(t + 1)), std::memory_order_relaxed);
        remaining_.store(stripes, std::memory_order_relaxed);
        finished_.store(0, std::memory_order_relaxed);
        error_ = nullptr;
        const uint32_t invited = threads - 1 >= 32 ? 0xffffffffu : ((1u << (threads - 1)) - 1);
        const uint64_t generation = (state_.load(std::memory_order_relaxed) >> 32) + 1;
        state_.store(generation << 32 | invited, std::memory_order_seq_cst);
        if (sleepers_.load(std::memory_order_seq_cst) > 0)
        {
            std::lock_guard<std::mutex> lock(sleep_);
            wake_.notify_all();
        }
        work(0);
        // close the job: a worker that has not joined by now will not
        const uint64_t left = state_.exchange(generation << 32, std::memory_order_acq_rel) & 0xffffffffu;
        const int joined = popcount(invited & ~(uint32_t)left);
        while (remaining_.load(std::memory_order_acquire) > 0 ||
               finished_.load(std::memory_order_acquire) < joined)
            TSTDEPTH_PAUSE();
        if (error_)
            std::rethrow_exception(error_);
        return true;
    }

private:
    struct alignas(64) Share
    {
        std::atomic<uint64_t> frontBack{0};
    };

    static uint64_t pack(int front, int back) { return (uint64_t)(uint32_t)front << 32 | (uint32_t)back; }
    static int popcount(uint32_t v)
    {
        int n = 0;
        for (; v; v &= v - 1)
            n++;
        return n;
    }
    int shareBegin(int t) const { return (int)((int64_t)stripes_ * t / threads_); }

    Range stripe(int i) const
    {
        const int64_t len = range_.size();
        return Range(range_.start + (int)(len * i / stripes_),
                     range_.start + (int)(len * (i + 1) / stripes_));
    }

    // One stripe of share t, from its front (own) or back (stolen); -1 when it is empty.
    int claim(int t, bool front)
    {
        std::atomic<uint64_t>& fb = shares_[t].frontBack;
        uint64_t s = fb.load(std::memory_order_acquire);
        for (;;)
        {
            const int f = (int)(s >> 32), b = (int)(uint32_t)s;
            if (f >= b)
                return -1;
            const uint64_t next = front ? pack(f + 1, b) : pack(f, b - 1);
            if (fb.compare_exchange_weak(s, next, std::memory_order_acq_rel))
                return front ? f : b - 1;
        }
    }

    void runStripe(int i)
    {
        try
        {
            insideBody = true;
            (*body_)(stripe(i));
        }
        catch (...)
        {
            std::lock_guard<std::mutex> lock(errorLock_);
            if (!error_)
                error_ = std::current_exception();
        }
        insideBody = false;
        remaining_.fetch_sub(1, std::memory_order_acq_rel);
    }

    // Thread t's share, then the others' from their ends.
    void work(int t)
    {
        for (int i; (i = claim(t, true)) >= 0;)
            runStripe(i);
        for (int k = 1; k < threads_; k++)
        {
            const int victim = (t + k) % threads_;
            for (int i; (i = claim(victim, false)) >= 0;)
                runStripe(i);
        }
    }

    void workerLoop(int index)
    {
        const uint32_t bit = 1u << index;
        uint64_t seen = state_.load(std::memory_order_acquire) >> 32;
        for (;;)
        {
            auto spinStart = std::chrono::steady_clock::now();
            for (int spins = 0;; spins++)
            {
                uint64_t s = state_.load(std::memory_order_acquire);
                if ((s >> 32) != seen)
                {
                    seen = s >> 32;
                    while (s & bit)
                        if (state_.compare_exchange_weak(s, s & ~(uint64_t)bit, std::memory_order_acq_rel))
                        {
                            work(index + 1);
                            finished_.fetch_add(1, std::memory_order_acq_rel);
                            break;
                        }
                    spinStart = std::chrono::steady_clock::now();
                    spins = 0;
                    continue;
                }
                if ((spins & 255) == 255 && std::chrono::steady_clock::now() - spinStart > kSpinTime)
                    break;
                if (spins % kYieldEvery == kYieldEvery - 1)
                    std::this_thread::yield();
                else
                    TSTDEPTH_PAUSE();
            }
            std::unique_lock<std::mutex> lock(sleep_);
            sleepers_.fetch_add(1, std::memory_order_seq_cst);
            wake_.wait(lock, [&] { return (state_.load(std::memory_order_seq_cst) >> 32) != seen; });
            sleepers_.fetch_sub(1, std::memory_order_relaxed);
        }
    }

    std::mutex busy_;  // one call at a time; the others run serially
    std::vector<std::thread> workers_;
    std::atomic<uint64_t> state_{0};
    std::atomic<int> sleepers_{0};
    std::mutex sleep_;
    std::condition_variable wake_;

    const std::function<void(const Range&)>* body_ = nullptr;
    Range range_;
    int stripes_ = 0, threads_ = 0;
    Share shares_[kMaxThreads + 1];
    alignas(64) std::atomic<int> remaining_{0};
    alignas(64) std::atomic<int> finished_{0};
    std::mutex errorLock_;
    std::exception_ptr error_;
};

bool poolDisabled()
{
    static const bool disabled = [] {
        const char* v = std::getenv("TSTDEPTH_THREAD_POOL");
        return v && std::strcmp(v, "0") == 0;
    }();
    return disabled;
}

// Whether OpenCV runs its own loops serially: after cv::setNumThreads(0) (threads off), whose
// TBB backend here still answers getNumThreads() with 2, or inside one of its own parallel loops.
// The one sign of it: parallel_for_ then calls the body once with the whole range. Asked at most
// every 100 ms (the probe is cheap, but it may wake TBB's workers).
bool openCVThreadsOff()
{
    static std::atomic<int64_t> lastAsked{-1000000};  // ms; steady_clock counts from >= 0
    static std::atomic<bool> off{false};
    const int64_t now = std::chrono::duration_cast<std::chrono::milliseconds>(
                            std::chrono::steady_clock::now().time_since_epoch())
                            .count();
    int64_t last = lastAsked.load(std::memory_order_relaxed);
    if (now - last >= 100 && lastAsked.compare_exchange_strong(last, now, std::memory_order_relaxed))
    {
        std::atomic<bool> whole{false};
        parallel_for_(
            Range(0, 2),
            [&](const Range& r) {
                if (r.size() == 2)
                    whole = true;
            },
            2);
        off.store(whole.load(), std::memory_order_relaxed);
    }
    return off.load(std::memory_order_relaxed);
}

}  // namespace

void parallelFor(const Range& range, const std::function<void(const Range&)>& body, double nstripes)
{
    if (range.empty())
        return;
    if (poolDisabled())
        return parallel_for_(range, body, nstripes);
    const int len = range.size();
    const int stripes = nstripes <= 0 ? len : std::max(1, std::min(len, cvRound(nstripes)));
    int threads = std::min(getNumThreads(), stripes);
    if (threads > 1 && !insideBody && openCVThreadsOff())
        threads = 1;
    if (threads > 1 && !insideBody && Pool::instance().run(range, stripes, threads, body))
        return;
    body(range);
}

}}}  // namespace cv::tstdepth::runtime
