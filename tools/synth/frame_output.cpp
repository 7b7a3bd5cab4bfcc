// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The output pieces every world of tstdepth_synth shares (frame_output.hpp).
#include "frame_output.hpp"

#include <opencv2/core/persistence.hpp>
#include <opencv2/imgcodecs.hpp>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <iterator>
#include <sstream>

namespace synth {

namespace {
std::atomic<bool> gStop{false};
}  // namespace

void requestStop()
{
    gStop = true;
}

namespace output {

bool stopRequested()
{
    return gStop;
}

std::string num(double v, int prec)
{
    char b[64];
    std::snprintf(b, sizeof(b), "%.*f", prec, v);
    return b;
}

void writeIntrinsics(tstdepth_samples::JsonWriter& js, const Intrinsics& K)
{
    using J = tstdepth_samples::JsonWriter;
    js.value("width", K.width)
        .value("height", K.height)
        .value("fx", J::fixed(K.fx, 6))
        .value("fy", J::fixed(K.fy, 6))
        .value("cx", J::fixed(K.cx, 6))
        .value("cy", J::fixed(K.cy, 6));
}

std::string readMetaString(const cv::FileStorage& fsr, const char* key)
{
    cv::FileNode n = fsr[key];
    return n.isString() ? std::string(n) : std::string();
}

ResumePoint findResumePoint(const fs::path& dir, const std::string& optionsKey,
                            std::map<std::string, std::string>& credits)
{
    ResumePoint rp;
    const fs::path info = dir / "info.json";
    if (!fs::exists(info))
        return rp;  // nothing written yet: start afresh
    {
        cv::FileStorage fsr(info.string(), cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
        if (!fsr.isOpened())
            throw std::runtime_error(info.string() +
                                     " is not readable JSON: remove the folder or choose another --output");
        const std::string was = readMetaString(fsr, "options");
        if (was != optionsKey)
            throw std::runtime_error("--resume: " + dir.string() + " was made with other options (" +
                                     (was.empty() ? "unknown" : was) + "), not " + optionsKey +
                                     ": repeat the first run's options");
    }
    // Rows up to the last complete line (a kill -9 can leave a partial last line).
    std::ifstream lf(dir / "list.txt", std::ios::binary);
    std::string text((std::istreambuf_iterator<char>(lf)), std::istreambuf_iterator<char>());
    text.resize(text.rfind('\n') == std::string::npos ? 0 : text.rfind('\n') + 1);
    std::vector<std::string> rows;
    std::istringstream ss(text);
    for (std::string line; std::getline(ss, line);)
        if (!line.empty())
            rows.push_back(line);
    std::ofstream(dir / "list.txt", std::ios::binary | std::ios::trunc) << text;
    rp.frames = int(rows.size());
    std::string lastScene;
    int lastSceneFrames = 0;
    for (size_t i = 0; i < rows.size(); ++i)
    {
        const std::string rgb = rows[i].substr(0, rows[i].find(' '));
        const std::string scene = rgb.substr(0, rgb.find('/'));
        const std::string stem = rgb.substr(rgb.find("rgb_") + 4, 5);
        cv::FileStorage meta((dir / scene / ("meta_" + stem + ".json")).string(),
                             cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
        if (!meta.isOpened())
            throw std::runtime_error("--resume: the metadata of listed frame " + rgb +
                                     " is missing: the folder is damaged");
        for (const char* key : {"credits", "asset_credits"})
            for (const auto& n : meta[key])
                if (n.isString())
                    credits[std::string(n)] = std::string(n);
        lastSceneFrames = scene == lastScene ? lastSceneFrames + 1 : 1;
        lastScene = scene;
        if (i + 1 == rows.size())
        {
            rp.sceneIndex = int(meta["scene_index"]);
            rp.lastView = int(meta["view"]);
        }
    }
    rp.sceneFirstFrame = rp.frames - lastSceneFrames;
    return rp;
}

cv::Vec3d poseAngles(const Mat4& T)
{
    const Vec3 f(T(0, 2), T(1, 2), T(2, 2)), x(T(0, 0), T(1, 0), T(2, 0));
    Vec3 h = f.cross(Vec3(0, 0, 1));
    h /= std::max(1e-12, cv::norm(h));
    const Vec3 y0 = f.cross(h);
    return {T(2, 3), std::asin(std::clamp(f[2], -1.0, 1.0)) * 180 / CV_PI,
            std::atan2(x.dot(y0), x.dot(h)) * 180 / CV_PI};
}


void prepareOutputFolder(const fs::path& dir, bool resume)
{
    std::error_code ec;
    fs::create_directories(dir, ec);
    if (ec || !fs::is_directory(dir))
        throw std::runtime_error("cannot create the output folder " + dir.string() + ": " + ec.message());
    {
        const fs::path probe = dir / ".tstdepth_synth_write_test";
        if (!std::ofstream(probe))
            throw std::runtime_error("the output folder " + dir.string() +
                                     " is not writable: choose another --output");
        fs::remove(probe, ec);
    }
    if (!resume && fs::exists(dir / "list.txt") && fs::file_size(dir / "list.txt", ec) > 0)
        throw std::runtime_error(dir.string() + " already holds frames (list.txt): pass --resume to continue "
                                                "that run, or choose an empty --output");
}

void writeImage(const fs::path& dir, const std::string& rel, const cv::Mat& img, bool jpeg)
{
    const std::vector<int> params = jpeg ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 95}
                                         : std::vector<int>{cv::IMWRITE_PNG_COMPRESSION, 1};
    if (!cv::imwrite((dir / rel).string(), img, params))
        throw std::runtime_error("cannot write " + rel);
}

void writeText(const fs::path& path, const std::string& text)
{
    std::ofstream f(path);
    f << text;
    f.close();
    if (!f)
        throw std::runtime_error("cannot write " + path.string());
}

}  // namespace output
}  // namespace synth
