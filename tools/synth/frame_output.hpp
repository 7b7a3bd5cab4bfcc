// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What every world of tstdepth_synth writes the same way: the writer threads, list.txt in frame
// order, the camera's JSON members, resuming an interrupted run, the stop request.
#pragma once

#include "json_writer.hpp"
#include "synth.hpp"

#include <condition_variable>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace synth { namespace output {

namespace fs = std::filesystem;

// A number with `prec` decimals (for the options key and metadata).
std::string num(double v, int prec = 6);

// Writer threads: push() blocks while 8 jobs wait; finish() joins and rethrows a job's error.

class WorkQueue
{
public:
    explicit WorkQueue(int n)
    {
        for (int i = 0; i < std::max(1, n); ++i)
            th_.emplace_back([this] { loop(); });
    }
    ~WorkQueue()
    {
        try
        {
            finish();
        }
        catch (...)
        {}
    }
    void push(std::function<void()> f)
    {
        std::unique_lock<std::mutex> lk(mu_);
        cvFull_.wait(lk, [&] { return q_.size() < 8; });
        q_.push_back(std::move(f));
        cv_.notify_one();
    }
    void finish()
    {
        {
            std::lock_guard<std::mutex> lk(mu_);
            if (done_)
                return;
            done_ = true;
        }
        cv_.notify_all();
        for (auto& t : th_)
            t.join();
        if (!error_.empty())
            throw std::runtime_error(error_);
    }

private:
    void loop()
    {
        for (;;)
        {
            std::function<void()> f;
            {
                std::unique_lock<std::mutex> lk(mu_);
                cv_.wait(lk, [&] { return done_ || !q_.empty(); });
                if (q_.empty())
                    return;
                f = std::move(q_.front());
                q_.pop_front();
                cvFull_.notify_one();
            }
            try
            {
                f();
            }
            catch (const std::exception& e)
            {
                std::lock_guard<std::mutex> lk(mu_);
                error_ = e.what();
            }
        }
    }
    std::vector<std::thread> th_;
    std::deque<std::function<void()>> q_;
    std::mutex mu_;
    std::condition_variable cv_, cvFull_;
    bool done_ = false;
    std::string error_;
};

// list.txt, written as frames finish: a row is appended (and flushed) only once its frame's files
// are on disk and every earlier frame's row is, so an interrupted run leaves a valid list of the
// frames written so far, in frame order.
class FrameList
{
public:
    FrameList(const fs::path& path, bool append, int firstFrame)
        : path_(path), out_(path, append ? std::ios::app : std::ios::trunc), next_(firstFrame)
    {
        if (!out_)
            throw std::runtime_error("cannot write " + path.string() + ": choose a writable --output folder");
    }
    // Frame `frame`'s files are on disk: its row, and those of the finished frames after it, go out in order.
    void done(int frame, const std::string& rgb, const std::string& depth)
    {
        std::lock_guard<std::mutex> lk(mu_);
        waiting_[frame] = rgb + " " + depth + "\n";
        for (auto it = waiting_.find(next_); it != waiting_.end(); it = waiting_.find(++next_))
        {
            out_ << it->second;
            waiting_.erase(it);
        }
        out_.flush();
        if (!out_)
            throw std::runtime_error("cannot write " + path_.string() + " (disk full?)");
    }

private:
    fs::path path_;
    std::ofstream out_;
    std::mutex mu_;
    std::map<int, std::string> waiting_;  // finished frames whose predecessors are not yet all written
    int next_;  // the next frame list.txt needs
};

// Everything that changes the frames except --count (a longer run starts with the same frames).

// The camera's size and intrinsics as members of the JSON object being written.
void writeIntrinsics(tstdepth_samples::JsonWriter& js, const Intrinsics& K);

// Where an interrupted run stopped: the frames listed, and the scene and view of the last one.
struct ResumePoint
{
    int frames = 0;  // rows in list.txt
    int sceneIndex = 0;  // scene of the last listed frame
    int lastView = -1;  // its view index
    int sceneFirstFrame = 0;  // the frame count when that scene began
};

// Reads an interrupted run's folder: refuses one made with another options key (info.json),
// trims list.txt to its last complete line, collects the listed frames' credits.
ResumePoint findResumePoint(const fs::path& dir, const std::string& optionsKey,
                            std::map<std::string, std::string>& credits);

// Camera height, pitch and roll (degrees) of a pose from cameraPose().
cv::Vec3d poseAngles(const Mat4& T);

// Creates `dir` and checks it is writable; without `resume`, refuses a folder that holds frames.
void prepareOutputFolder(const fs::path& dir, bool resume);

// Writes `img` as dir / rel: JPEG of quality 95 when `jpeg`, else PNG at compression 1 (fast);
// throws naming the file when it cannot.
void writeImage(const fs::path& dir, const std::string& rel, const cv::Mat& img, bool jpeg);
// Writes `text` to `path`; throws naming the file when it cannot.
void writeText(const fs::path& path, const std::string& text);

// Set by requestStop() (a signal handler): the generators stop after the frame in progress.
bool stopRequested();

}  // namespace output
}  // namespace synth
