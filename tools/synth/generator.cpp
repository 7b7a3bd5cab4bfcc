// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Frame generation loop, post-processing and the BTS-style writer (list.txt + per-frame JSON).
#include "frame_loop.hpp"
#include "synth.hpp"
#include "room_types.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdio>
#include <deque>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <iostream>
#include <set>
#include <sstream>
#include <stdexcept>
#include <thread>

namespace synth {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
cv::Mat depthToMillimetres(const cv::Mat& d)
{
    CV_Assert(d.type() == CV_32F);
    cv::Mat out(d.size(), CV_16U);
    for (int y = 0; y < d.rows; ++y)
    {
        const float* s = d.ptr<float>(y);
        uint16_t* o = out.ptr<uint16_t>(y);
        for (int x = 0; x < d.cols; ++x)
        {
            double mm = double(s[x]) * 1000.0;
            o[x] = (s[x] > 0 && mm < 65535.0) ? uint16_t(std::lround(mm)) : uint16_t(0);
        }
    }
    return out;
}

static inline double srgbEncode(double v)
{
    v = std::clamp(v, 0.0, 1.0);
    return v <= 0.0031308 ? 12.92 * v : 1.055 * std::pow(v, 1.0 / 2.4) - 0.055;
}

Metering meteringFor(int appearance)
{
    Metering m;
    if (appearance >= 4)
    {
        m.key = 0.15;
        m.spread = 0.35;
    }
    return m;
}

cv::Mat toneMap(const cv::Mat& lin, Rng& rng, double sensorNoise, bool blur, const Metering& metering)
{
    CV_Assert(lin.type() == CV_32FC3);
    // Auto-exposure on the log-average luminance (camera-like, with a little random bias), and the
    // channel means for the white balance, from one pass over every other pixel. Values that are
    // NaN, infinite or negative (degenerate model normals) count as 0: one such pixel must not
    // turn the whole frame's exposure or balance into NaN (a black frame).
    double sumLog = 0;
    cv::Vec3d sumRgb(0, 0, 0);
    size_t n = 0;
    for (int y = 0; y < lin.rows; y += 2)
    {
        const cv::Vec3f* p = lin.ptr<cv::Vec3f>(y);
        for (int x = 0; x < lin.cols; x += 2)
        {
            double Y = 0.2126 * p[x][0] + 0.7152 * p[x][1] + 0.0722 * p[x][2];
            if (!(Y >= 0))
                Y = 0;
            sumLog += std::log(1e-4 + std::min(Y, 50.0));
            for (int c = 0; c < 3; ++c)
                if (std::isfinite(p[x][c]) && p[x][c] > 0)
                    sumRgb[c] += std::min(double(p[x][c]), 50.0);
            ++n;
        }
    }
    double logAvg = std::exp(sumLog / std::max<size_t>(n, 1));
    double key = metering.key * std::exp(rng.normal() * metering.spread);
    double exposure = key / std::max(logAvg, 1e-4);
    // Auto white balance: a camera corrects the lamps' colour temperature towards grey, but only in
    // part (strength 0.4-0.9 of a grey-world correction), then leaves a small random cast.
    const cv::Vec3d mean = sumRgb * (1.0 / double(std::max<size_t>(n, 1)));
    const double grey = (mean[0] + mean[1] + mean[2]) / 3, awb = rng.uniform(0.4, 0.9);
    cv::Vec3d cast(1 + 0.035 * rng.normal(), 1 + 0.02 * rng.normal(), 1 + 0.035 * rng.normal());
    for (int c = 0; c < 3; ++c)
        cast[c] *= std::pow(std::clamp(grey / std::max(mean[c], 1e-6), 0.25, 4.0), awb);
    const double vign = rng.uniform(0.05, 0.35);
    const double cxn = lin.cols * 0.5, cyn = lin.rows * 0.5, rmax2 = cxn * cxn + cyn * cyn;
    // 1024-entry LUT for the filmic curve + sRGB (input clamped to 16x white).
    std::vector<float> lut(4097);
    for (int i = 0; i <= 4096; ++i)
    {
        double x = i / 4096.0 * 16.0;
        double f = (x * (2.51 * x + 0.03)) / (x * (2.43 * x + 0.59) + 0.14);
        lut[size_t(i)] = float(255.0 * srgbEncode(f));
    }
    cv::Mat f(lin.size(), CV_32FC3);
    for (int y = 0; y < lin.rows; ++y)
    {
        const cv::Vec3f* p = lin.ptr<cv::Vec3f>(y);
        cv::Vec3f* o = f.ptr<cv::Vec3f>(y);
        for (int x = 0; x < lin.cols; ++x)
        {
            double dx = x - cxn, dy = y - cyn;
            double v = exposure * (1.0 - vign * (dx * dx + dy * dy) / rmax2);
            for (int c = 0; c < 3; ++c)
            {
                double in = double(p[x][c]) * v * cast[c];
                if (!(in >= 0))
                    in = 0;  // also catches NaN
                double val = std::min(in, 16.0) / 16.0 * 4096.0;
                int i0 = int(val);
                double t = val - i0;
                o[x][2 - c] = i0 >= 4096
                                  ? lut[4096]
                                  : float(lut[size_t(i0)] * (1 - t) + lut[size_t(i0) + 1] * t);  // RGB -> BGR
            }
        }
    }
    if (blur)
    {
        double s = rng.uniform(0.45, 0.8);
        cv::GaussianBlur(f, f, cv::Size(0, 0), s, s, cv::BORDER_REPLICATE);
        if (rng.chance(0.15))
        {  // hand shake: a short linear motion blur
            const int len = 2 + rng.randint(5);
            const double ang = rng.uniform(0, CV_PI);
            cv::Mat k = cv::Mat::zeros(2 * len + 1, 2 * len + 1, CV_32F);
            cv::line(k, cv::Point(int(len - len * std::cos(ang)), int(len - len * std::sin(ang))),
                     cv::Point(int(len + len * std::cos(ang)), int(len + len * std::sin(ang))), cv::Scalar(1),
                     1, cv::LINE_AA);
            k /= cv::sum(k)[0];
            cv::filter2D(f, f, -1, k, cv::Point(-1, -1), 0, cv::BORDER_REPLICATE);
        }
    }
    if (sensorNoise > 0)
    {
        cv::Mat noise(f.size(), CV_32FC3);
        cv::RNG cr(rng.next());
        cr.fill(noise, cv::RNG::NORMAL, 0.0, 255.0 * sensorNoise);
        // Signal-dependent (shot-like) component: brighter pixels get a bit more noise.
        cv::Mat scale;
        f.convertTo(scale, CV_32F, 1.0 / 255.0, 0.25);
        cv::sqrt(scale, scale);
        cv::multiply(noise, scale, noise);
        f += noise;
    }
    cv::Mat out;
    f.convertTo(out, CV_8UC3);
    return out;
}

cv::Mat kinectDepth(const cv::Mat& d, const cv::Mat& inst, Rng& rng)
{
    CV_Assert(d.type() == CV_32F);
    const double bf = 0.075 * 580.0;  // baseline x focal (m px)
    cv::Mat out = d.clone();
    cv::RNG cr(rng.next());
    // Edge holes: large depth jumps, spread sideways like the Kinect's projector shadow.
    cv::Mat edges(d.size(), CV_8U, cv::Scalar(0));
    for (int y = 1; y < d.rows - 1; ++y)
        for (int x = 1; x < d.cols - 1; ++x)
        {
            float z = d.at<float>(y, x);
            float zx = d.at<float>(y, x + 1), zy = d.at<float>(y + 1, x);
            if (z <= 0)
                continue;
            if (std::abs(zx - z) > 0.08f * z || std::abs(zy - z) > 0.08f * z ||
                (inst.at<int>(y, x) != inst.at<int>(y, x + 1) && std::abs(zx - z) > 0.04f * z))
                edges.at<uint8_t>(y, x) = 255;
        }
    cv::Mat k = cv::getStructuringElement(cv::MORPH_ELLIPSE, cv::Size(5, 3));
    cv::dilate(edges, edges, k);
    for (int y = 0; y < d.rows; ++y)
        for (int x = 0; x < d.cols; ++x)
        {
            float& z = out.at<float>(y, x);
            if (z <= 0)
                continue;
            if ((edges.at<uint8_t>(y, x) && cr.uniform(0.f, 1.f) < 0.7f) || z < 0.45f || z > 8.0f)
            {
                z = 0;
                continue;
            }
            double disp = bf / z + cr.gaussian(0.05);
            disp = std::round(disp * 8.0) / 8.0;  // 1/8 px quantisation
            z = disp > 0 ? float(bf / disp) : 0.f;
        }
    // A few random dropout blobs (dark / specular surfaces).
    int blobs = int(rng.uniform(0, 6));
    for (int i = 0; i < blobs; ++i)
    {
        cv::Point c(int(rng.uniform(0, d.cols)), int(rng.uniform(0, d.rows)));
        cv::ellipse(out, c, cv::Size(int(rng.uniform(3, 18)), int(rng.uniform(3, 12))), rng.uniform(0, 180),
                    0, 360, cv::Scalar(0), -1);
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
namespace {

bool acceptView(const RenderOutput& o, const Scene& s, int objectsInScene)
{
    const int N = o.depth.rows * o.depth.cols;
    int valid = 0, nearPx = 0, shell = 0;
    std::map<int, int> counts;
    std::vector<float> zs;
    zs.reserve(size_t(N / 16 + 1));
    for (int y = 0; y < o.depth.rows; ++y)
    {
        const float* d = o.depth.ptr<float>(y);
        const int* id = o.instance.ptr<int>(y);
        for (int x = 0; x < o.depth.cols; ++x)
        {
            if (d[x] > 0)
                ++valid;
            if (d[x] > 0 && d[x] < 0.5f)
                ++nearPx;
            if (id[x] > 0 && id[x] < 10)
                ++shell;
            if (id[x] >= 10)
                ++counts[id[x]];
            if (((x | y) & 3) == 0 && d[x] > 0)
                zs.push_back(d[x]);
        }
    }
    if (valid < 0.85 * N || nearPx > 0.04 * N || zs.empty())
        return false;
    std::nth_element(zs.begin(), zs.begin() + long(zs.size() / 2), zs.end());
    const room::RoomType* type = room::findRoomType(s.roomType);
    if (zs[zs.size() / 2] < (type ? type->minMedianDepth : 1.2f))
        return false;
    int objects = 0;
    for (auto& kv : counts)
        if (kv.second > N * 0.004)
            ++objects;
    if (objects < std::min(2, objectsInScene))
        return false;
    if (objectsInScene > 2 && shell > 0.8 * N)
        return false;
    return true;
}

}  // namespace

cv::Mat contactSheet(const std::string& dir, int maxFrames, int pairsPerRow)
{
    // Indoor frames: millimetres, coloured over 0-8 m, 320x240 tiles; street frames (info.json's
    // depth_unit "1/256 m"): KITTI's code, 0-80 m, tiles 320 wide at the frames' aspect.
    bool kitti = false;
    {
        cv::FileStorage info((fs::path(dir) / "info.json").string(),
                             cv::FileStorage::READ | cv::FileStorage::FORMAT_JSON);
        kitti =
            info.isOpened() && info["depth_unit"].isString() && std::string(info["depth_unit"]) == "1/256 m";
    }
    const double codePerColour = kitti ? 80.0 * 256 / 255 : 8000.0 / 255;
    std::ifstream lf(fs::path(dir) / "list.txt");
    std::string a, b;
    std::vector<cv::Mat> tiles;
    while ((int)tiles.size() < maxFrames && (lf >> a >> b))
    {
        cv::Mat rgb = cv::imread((fs::path(dir) / a).string(), cv::IMREAD_COLOR);
        cv::Mat d = cv::imread((fs::path(dir) / b).string(), cv::IMREAD_UNCHANGED);
        if (rgb.empty() || d.empty())
            continue;
        cv::Mat d8, dc;
        d.convertTo(d8, CV_8U, 1.0 / codePerColour);
        cv::applyColorMap(d8, dc, cv::COLORMAP_TURBO);
        dc.setTo(cv::Scalar(0, 0, 0), d == 0);
        const cv::Size ts(320, kitti ? std::max(1, int(std::lround(320.0 * rgb.rows / rgb.cols))) : 240);
        cv::resize(rgb, rgb, ts, 0, 0, cv::INTER_AREA);
        cv::resize(dc, dc, ts, 0, 0, cv::INTER_NEAREST);
        cv::Mat pair;
        cv::hconcat(rgb, dc, pair);
        tiles.push_back(pair);
    }
    if (tiles.empty())
        return cv::Mat();
    pairsPerRow = std::max(1, pairsPerRow);
    while (tiles.size() % size_t(pairsPerRow))
        tiles.push_back(cv::Mat::zeros(tiles[0].size(), CV_8UC3));
    std::vector<cv::Mat> rowsM;
    for (size_t i = 0; i < tiles.size(); i += size_t(pairsPerRow))
    {
        cv::Mat r;
        cv::hconcat(std::vector<cv::Mat>(tiles.begin() + long(i), tiles.begin() + long(i) + pairsPerRow), r);
        rowsM.push_back(r);
    }
    cv::Mat sheet;
    cv::vconcat(rowsM, sheet);
    return sheet;
}

namespace {

using output::num;
using output::poseAngles;
using output::writeIntrinsics;

// Everything that changes the frames except --count (a longer run starts with the same frames).
std::string optionsKey(const GeneratorOptions& o)
{
    std::ostringstream s;
    s << "world=indoor-v2 seed=" << o.seed << " size=" << o.height << "x" << o.width
      << " views=" << o.viewsPerScene << " jpeg=" << o.jpeg << " kinect=" << o.kinectNoise
      << " noise=" << num(o.sensorNoise) << " blur=" << o.blur
      << " room=" << (o.roomType.empty() ? "any" : o.roomType) << " msaa=" << o.render.msaa
      << " shadows=" << o.render.shadows << " shadow_size=" << o.render.shadowSize
      << " ssao=" << o.render.ssao << " assets=" << (o.allowMissingAssets ? "any" : "all");
    if (o.appearance != 2)  // appearance 2's key is the one written before appearances existed
        s << " appearance=" << o.appearance;
    return s.str();
}

void writeInfo(const fs::path& dir, const GeneratorOptions& opt, const Intrinsics& K, int frames)
{
    using J = tstdepth_samples::JsonWriter;
    J js;
    js.beginObject(std::string(), true)
        .value("generator", "tstdepth_synth")
        .value("world", "indoor-v2")
        .value("appearance", opt.appearance)
        .value("seed", (unsigned long long)opt.seed)
        .value("count", opt.count)
        .value("frames", frames)
        .value("views_per_scene", opt.viewsPerScene);
    writeIntrinsics(js, K);
    js.value("depth_unit", "mm")
        .value("kinect_noise", opt.kinectNoise)
        .value("options", optionsKey(opt))
        .end();
    std::ofstream(dir / "info.json", std::ios::binary) << js.str();
}

// The per-frame metadata (meta_*.json); fills `creditLines` with the attributions the frame needs.
std::string frameMetadata(const Scene& scene, Library& lib, const Intrinsics& K, const GeneratorOptions& opt,
                          const Mat4& pose, const cv::Mat& instance, int frame, int sceneIndex, int view,
                          const std::string& sceneName, const std::string& rgbRel,
                          const std::string& depthRel, const std::string& instName,
                          std::vector<std::string>& creditLines)
{
    std::map<int, int> pix;
    for (int y = 0; y < instance.rows; ++y)
    {
        const int* p = instance.ptr<int>(y);
        for (int x = 0; x < instance.cols; ++x)
            ++pix[p[x]];
    }
    const cv::Vec3d hpr = poseAngles(pose);
    using J = tstdepth_samples::JsonWriter;
    const auto m4 = [](double v) { return J::fixed(v, 4); };
    J js;
    js.beginObject()
        .value("frame", frame)
        .value("scene", sceneName)
        .value("scene_index", sceneIndex)
        .value("view", view)
        .value("world", "indoor-v2")
        .value("appearance", opt.appearance)
        .value("room_type", scene.roomType);
    js.beginArray("room_size_m", true)
        .element(m4(scene.roomW))
        .element(m4(scene.roomL))
        .element(m4(scene.roomH))
        .end();
    js.beginArray("spaces", true);
    for (const Scene::Space& sp : scene.spaces)
    {
        js.beginObject()
            .value("kind", sp.kind)
            .beginArray("plan_m")
            .element(m4(sp.plan.x))
            .element(m4(sp.plan.y))
            .element(m4(sp.plan.width))
            .element(m4(sp.plan.height))
            .end()
            .end();
    }
    js.end();
    js.value("rgb", rgbRel)
        .value("depth", depthRel)
        .value("depth_unit", "millimetre, z along the optical axis, 0 = invalid")
        .value("depth_noise", opt.kinectNoise ? "kinect" : "none")
        .value("instance", instName)
        .value("instance_encoding", "uint16 id, 0 = background/outside, 1 floor, 2 ceiling, 3-6 walls, 7 "
                                    "baseboard, 8 corridor, >= 10 objects");
    js.beginObject("intrinsics", true);
    writeIntrinsics(js, K);
    js.end();
    js.value("camera_height_m", m4(hpr[0]))
        .value("camera_pitch_deg", J::fixed(hpr[1], 3))
        .value("camera_roll_deg", J::fixed(hpr[2], 3))
        .value("camera_frame", "OpenCV: x right, y down, z forward")
        .value("world_frame", "metres, z up, floor at z = 0, room spans [0, W] x [0, L]");
    js.beginArray("camera_to_world", true);
    for (int r = 0; r < 4; ++r)
    {
        js.beginArray();
        for (int c = 0; c < 4; ++c)
            js.element(J::fixed(pose(r, c), 7));
        js.end();
    }
    js.end();
    js.beginArray("lights", true);
    for (const Light& L : scene.lights)
    {
        js.beginObject()
            .beginArray("position")
            .element(m4(L.position[0]))
            .element(m4(L.position[1]))
            .element(m4(L.position[2]))
            .end()
            .beginArray("color")
            .element(J::fixed(L.color[0], 3))
            .element(J::fixed(L.color[1], 3))
            .element(J::fixed(L.color[2], 3))
            .end()
            .value("intensity", J::fixed(L.intensity, 3))
            .end();
    }
    js.end();
    js.value("window_view", scene.hdri >= 0 ? fs::path(lib.hdriPath(scene.hdri)).filename().string() +
                                                  " (Blender studio light, CC0, Greg Zaal / HDRI Haven)"
                                            : std::string("none"));
    js.beginArray("objects");
    for (const Instance& in : scene.instances)
    {
        if (in.item < 0)
            continue;
        const FurnitureItem& f = lib.items[size_t(in.item)];
        const int px = pix.count(int(in.id)) ? pix[int(in.id)] : 0;
        js.beginObject(std::string(), true)
            .value("id", int(in.id))
            .value("label", in.label)
            .value("name", f.name)
            .value("catalog", f.catalog)
            .value("category", f.category)
            .value("creator", f.creator)
            .value("license", f.license)
            .beginArray("position")
            .element(m4(in.center[0]))
            .element(m4(in.center[1]))
            .element(m4(in.center[2]))
            .end()
            .value("yaw", m4(in.yaw))
            .beginArray("size")
            .element(m4(in.size[0]))
            .element(m4(in.size[1]))
            .element(m4(in.size[2]))
            .end()
            .value("pixels", px)
            .end();
        std::string line = f.name + " by " + (f.creator.empty() ? std::string("unknown") : f.creator) + " (" +
                           f.catalog + "; " + f.license + ")";
        if (f.ccBy() && std::find(creditLines.begin(), creditLines.end(), line) == creditLines.end())
            creditLines.push_back(line);
    }
    js.end();
    js.beginArray("credits", true);
    for (const std::string& c : creditLines)
        js.element(c);
    js.end();
    std::vector<std::string> assets;
    for (const std::string& a : scene.assetCredits)
        if (std::find(assets.begin(), assets.end(), a) == assets.end())
            assets.push_back(a);
    js.beginArray("asset_credits", true);
    for (const std::string& a : assets)
        js.element(a);
    js.end().end();
    creditLines.insert(creditLines.end(), assets.begin(), assets.end());
    return js.str();
}

}  // namespace

namespace {

// The indoor world: Sweet Home 3D rooms, NYU's camera and Kinect-like depth.
class IndoorWorld : public output::World
{
public:
    IndoorWorld(const GeneratorOptions& opt, Library& lib, const Intrinsics& K) : opt_(opt), lib_(lib), K_(K)
    {}
    std::string optionsKey() const override { return synth::optionsKey(opt_); }
    void writeInfo(const fs::path& dir, int frames) const override
    {
        synth::writeInfo(dir, opt_, K_, frames);
    }
    std::string creditsHeader() const override
    {
        return "Attribution for the assets in this data set (tstdepth_synth):\n"
               "  furniture: Sweet Home 3D catalogs (Debian package sweethome3d-furniture); CC0 models "
               "(BlendSwap-CC-0) need no credit;\n"
               "  window views and some prints: Blender studio-light HDRIs (blender-data; CC0, Greg Zaal, "
               "HDRI Haven);\n"
               "  floor/wall textures: Sweet Home 3D default textures (sweethome3d; eTeks, GPL / CC-BY 3.0) "
               "where used.\n"
               "Models, photos and textures used (attribution required):\n";
    }
    std::string banner(const Renderer& R) const override
    {
        return "tstdepth_synth: " + std::to_string(lib_.items.size()) + " furniture models, renderer " +
               R.glRenderer();
    }
    std::string beginScene(int index, uint64_t seed, Renderer& R) override
    {
        SceneOptions so;
        so.roomType = opt_.roomType;
        so.appearance = opt_.appearance;
        scene_ = std::make_shared<Scene>(buildScene(lib_, seed, so));
        char name[96];
        std::snprintf(name, sizeof(name), "%s_%04d", scene_->roomType.c_str(), index);
        R.setScene(*scene_, &lib_);
        objectsInScene_ = 0;
        for (const Instance& in : scene_->instances)
            if (in.id >= 10 && in.label != "door" && in.label != "window")
                ++objectsInScene_;
        return name;
    }
    bool findView(int, Rng& rng, Renderer& R, Mat4& pose, RenderOutput& out, int& rejected) override
    {
        for (int attempt = 0; attempt < 20; ++attempt)
        {
            pose = sampleCameraPose(*scene_, rng);
            R.renderGeometry(pose, out);
            if (acceptView(out, *scene_, objectsInScene_))
                return true;
            ++rejected;
        }
        return false;
    }
    std::function<std::vector<std::string>()> writer(const output::Frame& f) override
    {
        const fs::path dir = opt_.output;
        return [this, dir, f, scene = scene_]() {
            const RenderOutput& out = f.render;
            Rng fr(f.seed);
            cv::Mat rgb = toneMap(out.color, fr, opt_.sensorNoise, opt_.blur, meteringFor(opt_.appearance));
            cv::Mat depthM = opt_.kinectNoise ? kinectDepth(out.depth, out.instance, fr) : out.depth;
            cv::Mat ids;
            out.instance.convertTo(ids, CV_16U);
            const std::string instName = f.sceneName + "/instance_" + f.stem + ".png";
            output::writeImage(dir, f.rgbRel, rgb, opt_.jpeg);
            output::writeImage(dir, f.depthRel, depthToMillimetres(depthM), false);
            output::writeImage(dir, instName, ids, false);
            std::vector<std::string> creditLines;
            output::writeText(dir / (f.sceneName + "/meta_" + f.stem + ".json"),
                              frameMetadata(*scene, lib_, K_, opt_, f.pose, out.instance, f.index,
                                            f.sceneIndex, f.view, f.sceneName, f.rgbRel, f.depthRel, instName,
                                            creditLines));
            return creditLines;
        };
    }
    std::string noViewsMessage() const override
    {
        return "no acceptable views found; the scene grammar or assets look broken";
    }

private:
    const GeneratorOptions& opt_;
    Library& lib_;
    Intrinsics K_;
    std::shared_ptr<Scene> scene_;
    int objectsInScene_ = 0;
};

}  // namespace

GeneratorStats runGenerator(const GeneratorOptions& opt)
{
    if (opt.world == "street" && opt.appearance != 2)
        throw std::runtime_error(
            "--appearance: the street world has one look; --appearance=3 and 4 are for the indoor rooms");
    if (opt.world == "street")
        return runStreetGenerator(opt);
    if (opt.world != "indoor")
        throw std::runtime_error("--world: unknown world '" + opt.world + "': choose indoor or street");
    output::checkCommonOptions(opt);
    if (opt.appearance < 2 || opt.appearance > 4)
        throw std::runtime_error("--appearance: " + std::to_string(opt.appearance) +
                                 " is not an appearance: choose 2 (the v2 look), 3 (bounce light, plainer "
                                 "paint) or 4 (3 with uneven lamps and a camera metering to mid-grey)");
    if (!opt.roomType.empty() && !room::findRoomType(opt.roomType))
        throw std::runtime_error("--room: unknown room type '" + opt.roomType + "': choose one of " +
                                 room::roomTypeNames());
    AssetPaths paths = AssetPaths::discover(opt.furnitureDir);
    if (paths.furniture.empty())
        throw std::runtime_error("no Sweet Home 3D furniture catalogs (*.sh3f) in " + opt.furnitureDir +
                                 ": install the Debian package sweethome3d-furniture");
    const std::vector<std::string> missing = paths.missingOptional();
    if (!missing.empty())
    {
        std::string list;
        for (const std::string& m : missing)
            list += "\n  " + m;
        if (!opt.allowMissingAssets)
            throw std::runtime_error("asset packages missing (install them with apt-get, or pass "
                                     "--allow-missing-assets for frames "
                                     "without them):" +
                                     list);
        if (opt.progress)
            std::cerr << "tstdepth_synth: rendering without:" << list << "\n";
    }
    Library lib(paths);
    if (lib.items.empty())
        throw std::runtime_error("furniture catalogs could not be parsed");
    const Intrinsics K = Intrinsics::nyu().scaled(opt.width, opt.height);
    IndoorWorld world(opt, lib, K);
    return output::runFrameLoop(opt, K, world);
}

}  // namespace synth
