// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// runtime::parallelFor, the module's own threads under every fused layer: each index of the range
// runs exactly once whatever the stripes and threads, errors in a body reach the caller, calls
// from inside a body and from two threads at once complete, and the work is shared.
#include "test_precomp.hpp"

#include "../src/runtime/runtime.hpp"

#include <atomic>
#include <chrono>
#include <mutex>
#include <set>
#include <thread>
#include <vector>

namespace opencv_test { namespace {
using cv::tstdepth::runtime::parallelFor;

// Restores cv::getNumThreads() when a test changes it.
struct NumThreadsGuard
{
    int saved = getNumThreads();
    ~NumThreadsGuard() { setNumThreads(saved); }
};

// How many times parallelFor ran each index of `range`, and the sub-ranges it handed out.
static std::vector<int> visitCounts(const cv::Range& range, double nstripes,
                                    std::vector<cv::Range>* calls = nullptr)
{
    std::vector<std::atomic<int>> counts(range.end + 1);
    std::mutex m;
    parallelFor(
        range,
        [&](const cv::Range& r) {
            ASSERT_LE(range.start, r.start);
            ASSERT_LE(r.end, range.end);
            for (int i = r.start; i < r.end; i++)
                counts[i]++;
            if (calls)
            {
                std::lock_guard<std::mutex> lock(m);
                calls->push_back(r);
            }
        },
        nstripes);
    std::vector<int> out;
    for (int i = 0; i <= range.end; i++)
        out.push_back(counts[i].load());
    return out;
}

TEST(Kernels_ParallelFor, runs_every_index_once)
{
    NumThreadsGuard guard;
    for (int threads : {1, 2, 3, 8})
    {
        setNumThreads(threads);
        for (const cv::Range& range : {cv::Range(0, 1), cv::Range(0, 7), cv::Range(5, 300), cv::Range(3, 4)})
            for (double nstripes : {-1., 0., 1., 2., 3., 7., 64., 1000.})
            {
                const std::vector<int> counts = visitCounts(range, nstripes);
                for (int i = 0; i <= range.end; i++)
                    ASSERT_EQ(i >= range.start && i < range.end ? 1 : 0, counts[i])
                        << "index " << i << " of [" << range.start << ", " << range.end << "), nstripes "
                        << nstripes << ", threads " << threads;
            }
    }
}

TEST(Kernels_ParallelFor, cuts_the_range_into_nstripes_stripes)
{
    NumThreadsGuard guard;
    setNumThreads(2);
    std::vector<cv::Range> calls;
    visitCounts(cv::Range(10, 110), 8, &calls);
    ASSERT_EQ(8u, calls.size());
    std::set<int> sizes;
    for (const cv::Range& r : calls)
        sizes.insert(r.size());
    EXPECT_EQ(12, *sizes.begin());  // 100 / 8 rounded down or up
    EXPECT_EQ(13, *sizes.rbegin());

    calls.clear();
    visitCounts(cv::Range(0, 5), -1, &calls);  // nstripes <= 0: one stripe per index
    EXPECT_EQ(5u, calls.size());
}

TEST(Kernels_ParallelFor, one_thread_runs_the_whole_range_on_the_caller)
{
    NumThreadsGuard guard;
    setNumThreads(1);
    std::vector<std::thread::id> ids;
    std::vector<cv::Range> ranges;
    parallelFor(
        cv::Range(0, 40),
        [&](const cv::Range& r) {
            ids.push_back(std::this_thread::get_id());
            ranges.push_back(r);
        },
        8);
    ASSERT_EQ(1u, ranges.size());
    EXPECT_TRUE(cv::Range(0, 40) == ranges[0]);
    EXPECT_EQ(std::this_thread::get_id(), ids[0]);
}

// cv::setNumThreads(0) turns OpenCV's threads off, though its TBB backend still reports 2 threads
// here; the module's loops follow it (noticed within 100 ms) and come back with setNumThreads(2).
TEST(Kernels_ParallelFor, follows_opencv_threads_off)
{
    NumThreadsGuard guard;
    auto callsOf = [](const cv::Range& range) {
        std::vector<cv::Range> calls;
        std::mutex m;
        parallelFor(
            range,
            [&](const cv::Range& r) {
                std::lock_guard<std::mutex> lock(m);
                calls.push_back(r);
            },
            8);
        return calls;
    };
    setNumThreads(0);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    std::vector<cv::Range> calls = callsOf(cv::Range(0, 40));
    ASSERT_EQ(1u, calls.size());
    EXPECT_TRUE(cv::Range(0, 40) == calls[0]);

    setNumThreads(2);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
    if (getNumThreads() < 2)
        return;  // no threads to come back to
    EXPECT_EQ(8u, callsOf(cv::Range(0, 40)).size());
}

TEST(Kernels_ParallelFor, empty_range_calls_nothing)
{
    bool called = false;
    parallelFor(cv::Range(4, 4), [&](const cv::Range&) { called = true; });
    EXPECT_FALSE(called);
}

TEST(Kernels_ParallelFor, error_in_a_body_reaches_the_caller_and_the_pool_goes_on)
{
    NumThreadsGuard guard;
    setNumThreads(2);
    for (int failing : {0, 5, 15})  // the caller's share, the worker's, the last stripe
    {
        std::atomic<int> ran{0};
        EXPECT_THROW(parallelFor(
                         cv::Range(0, 16),
                         [&](const cv::Range& r) {
                             for (int i = r.start; i < r.end; i++)
                             {
                                 ran++;
                                 if (i == failing)
                                     CV_Error(Error::StsBadArg, "stripe failed");
                             }
                         },
                         16),
                     cv::Exception);
        EXPECT_EQ(16, ran.load()) << "the other stripes still run";
    }
    const std::vector<int> counts = visitCounts(cv::Range(0, 100), 10);
    for (int i = 0; i < 100; i++)
        ASSERT_EQ(1, counts[i]);
}

TEST(Kernels_ParallelFor, nested_call_completes)
{
    NumThreadsGuard guard;
    setNumThreads(2);
    std::vector<std::atomic<int>> counts(8 * 50);
    parallelFor(
        cv::Range(0, 8),
        [&](const cv::Range& outer) {
            for (int i = outer.start; i < outer.end; i++)
                parallelFor(
                    cv::Range(0, 50),
                    [&](const cv::Range& inner) {
                        for (int j = inner.start; j < inner.end; j++)
                            counts[i * 50 + j]++;
                    },
                    5);
        },
        8);
    for (size_t i = 0; i < counts.size(); i++)
        ASSERT_EQ(1, counts[i].load()) << i;
}

TEST(Kernels_ParallelFor, calls_from_two_threads_at_once_complete)
{
    NumThreadsGuard guard;
    setNumThreads(2);
    std::atomic<bool> ok[2] = {{true}, {true}};
    auto caller = [&](int id) {
        for (int rep = 0; rep < 200; rep++)
        {
            std::vector<std::atomic<int>> counts(64);
            parallelFor(
                cv::Range(0, 64),
                [&](const cv::Range& r) {
                    for (int i = r.start; i < r.end; i++)
                        counts[i]++;
                },
                8);
            for (auto& c : counts)
                if (c.load() != 1)
                    ok[id] = false;
        }
    };
    std::thread a(caller, 0), b(caller, 1);
    a.join();
    b.join();
    EXPECT_TRUE(ok[0].load());
    EXPECT_TRUE(ok[1].load());
}

TEST(Kernels_ParallelFor, stripes_run_on_more_than_one_thread)
{
    NumThreadsGuard guard;
    setNumThreads(2);
    if (getNumThreads() < 2)
        GTEST_SKIP() << "OpenCV runs one thread here";
    std::set<std::thread::id> ids;
    std::mutex m;
    for (int rep = 0; rep < 50 && ids.size() < 2; rep++)
        parallelFor(
            cv::Range(0, 8),
            [&](const cv::Range&) {
                // ~50 us of work per stripe, long enough for the other thread to take some
                const auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(50);
                while (std::chrono::steady_clock::now() < until)
                {}
                std::lock_guard<std::mutex> lock(m);
                ids.insert(std::this_thread::get_id());
            },
            8);
    EXPECT_EQ(2u, ids.size());
}

}}  // namespace
