// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// tstdepth_synth: writes NYU-like synthetic RGB-D frames (BTS-style folder + list.txt).
#include "room_types.hpp"
#include "synth.hpp"

#include <opencv2/imgcodecs.hpp>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <string>

static void usage()
{
    std::cout
        << "Usage: tstdepth_synth --output=DIR [--count=N] [--seed=S] [--views-per-scene=K] [--size=HxW]\n"
           "                      [--threads=T] [--room=TYPE] [--appearance=2|3|4] [--jpeg] "
           "[--kinect-noise]\n"
           "                      [--noise=SIGMA] [--no-blur] [--no-ssao] [--no-shadows] [--msaa=N]\n"
           "                      [--shadow-size=N] [--furniture-dir=DIR] [--resume] "
           "[--allow-missing-assets]\n"
           "                      [--hardware] [--quiet]\n"
           "       tstdepth_synth --world=street --output=DIR [--count=N] [--seed=S] [--size=HxW] "
           "[--track=NAME]\n"
           "                      [--max-depth=M] [--lidar] [--torcs-dir=DIR] [--jpeg] [--noise=SIGMA] ...\n"
           "       tstdepth_synth --output=DIR --contact-sheet=OUT.png [--sheet-frames=N]\n"
           "Writes DIR/list.txt ('rgb_path depth_path' per line, relative to DIR), "
           "DIR/<scene>/rgb_*.png|jpg,\n"
           "sync_depth_*.png (uint16 millimetres, 0 = invalid), instance_*.png (uint16 ids), meta_*.json\n"
           "(intrinsics, camera pose, room, objects, credits), DIR/CREDITS.txt and DIR/info.json.\n"
           "Deterministic for a seed. Room types: "
        << synth::room::roomTypeNames()
        << ".\n"
           "list.txt grows as frames are written; after an interruption (Ctrl-C, kill) run the same command "
           "with\n"
           "--resume to continue. Needs the Debian packages sweethome3d-furniture (models), sweethome3d "
           "(textures),\n"
           "blender-data (window HDRIs), lomiri-wallpapers-16.04 lomiri-wallpapers-20.04 mate-backgrounds "
           "(photos),\n"
           "ufoai-textures (photo textures), libegl-mesa0 libgl1-mesa-dri (headless OpenGL); "
           "--allow-missing-assets\n"
           "renders without the optional ones.\n"
           "--appearance=3: the rooms' inter-reflected light, plainer and whiter paint; 4: 3 with unevenly\n"
           "bright lamps and a camera that meters to mid-grey (default 2: the v2 look as first rendered;\n"
           "the same rooms and views in every look).\n"
           "--world=street: KITTI-like driving frames on the TORCS road tracks (package torcs-data) with "
           "TORCS "
           "cars and\n"
           "HDRI skies: KITTI's camera scaled to --size (default 384x1280), 1.65 m above the road, depth "
           "PNGs in "
           "1/256 m\n"
           "as KITTI's (0 = sky or beyond --max-depth, default 80 m); --lidar adds lidar_depth_*.png "
           "(64-beam pattern)\n"
           "and list_lidar.txt.\n";
}

int main(int argc, char** argv)
{
    synth::GeneratorOptions o;
    bool hardware = false;
    std::string sheetOut;
    int sheetFrames = 12;
    bool sizeGiven = false;
    for (int i = 1; i < argc; ++i)
    {
        std::string a = argv[i];
        auto val = [&](const char* key) -> const char* {
            size_t n = std::strlen(key);
            if (a.compare(0, n, key) == 0 && a.size() > n && a[n] == '=')
                return argv[i] + n + 1;
            return nullptr;
        };
        const char* v;
        try
        {
            if (a == "-h" || a == "--help")
            {
                usage();
                return 0;
            }
            else if ((v = val("--output")))
                o.output = v;
            else if ((v = val("--count")))
                o.count = std::stoi(v);
            else if ((v = val("--seed")))
                o.seed = std::stoull(v);
            else if ((v = val("--views-per-scene")))
                o.viewsPerScene = std::max(1, std::stoi(v));
            else if ((v = val("--size")))
            {
                std::string s = v;
                size_t x = s.find_first_of("xX"), end1 = 0, end2 = 0;
                if (x == std::string::npos)
                    throw std::invalid_argument("size");
                o.height = std::stoi(s.substr(0, x), &end1);
                o.width = std::stoi(s.substr(x + 1), &end2);
                if (end1 != x || end2 != s.size() - x - 1)
                    throw std::invalid_argument("size");
                sizeGiven = true;
            }
            else if ((v = val("--world")))
                o.world = v;
            else if ((v = val("--track")))
                o.track = v;
            else if ((v = val("--torcs-dir")))
                o.torcsDir = v;
            else if ((v = val("--max-depth")))
                o.maxDepth = std::stod(v);
            else if (a == "--lidar")
                o.lidar = true;
            else if ((v = val("--threads")))
                o.threads = std::max(1, std::stoi(v));
            else if ((v = val("--room")))
                o.roomType = v;
            else if ((v = val("--appearance")))
            {
                size_t end = 0;
                o.appearance = std::stoi(v, &end);
                if (end != std::strlen(v))
                    throw std::invalid_argument("appearance");
            }
            else if ((v = val("--noise")))
                o.sensorNoise = std::stod(v);
            else if ((v = val("--msaa")))
                o.render.msaa = std::stoi(v);
            else if ((v = val("--shadow-size")))
                o.render.shadowSize = std::stoi(v);
            else if ((v = val("--furniture-dir")))
                o.furnitureDir = v;
            else if ((v = val("--contact-sheet")))
                sheetOut = v;
            else if ((v = val("--sheet-frames")))
                sheetFrames = std::stoi(v);
            else if (a == "--jpeg")
                o.jpeg = true;
            else if (a == "--kinect-noise")
                o.kinectNoise = true;
            else if (a == "--no-blur")
                o.blur = false;
            else if (a == "--no-ssao")
                o.render.ssao = false;
            else if (a == "--no-shadows")
                o.render.shadows = false;
            else if (a == "--hardware")
                hardware = true;
            else if (a == "--resume")
                o.resume = true;
            else if (a == "--allow-missing-assets")
                o.allowMissingAssets = true;
            else if (a == "--quiet")
                o.progress = false;
            else
            {
                std::cerr << "unknown argument: " << a << "\n";
                usage();
                return 2;
            }
        }
        catch (const std::exception&)
        {
            std::cerr << "tstdepth_synth: bad value in " << a
                      << (a.compare(0, 7, "--size=") == 0 ? " (expected HxW, e.g. 240x320)" : "") << "\n";
            return 2;
        }
    }
    if (!sheetOut.empty())
    {  // --contact-sheet=PNG --output=DIR: montage of an existing folder
        cv::Mat sheet = synth::contactSheet(o.output, sheetFrames, 2);
        if (sheet.empty() || !cv::imwrite(sheetOut, sheet, {cv::IMWRITE_PNG_COMPRESSION, 9}))
        {
            std::cerr << "cannot make a contact sheet of " << o.output << "\n";
            return 1;
        }
        return 0;
    }
    if (o.world != "indoor" && o.world != "street")
    {
        std::cerr << "tstdepth_synth: --world must be indoor or street (got " << o.world << ")\n";
        return 2;
    }
    if (o.world == "street" && !sizeGiven)
    {  // the paper's larger KITTI size
        o.height = 384;
        o.width = 1280;
    }
    if (o.output.empty())
    {
        std::cerr << "tstdepth_synth: --output=DIR is required\n";
        usage();
        return 2;
    }
    if (o.count < 1)
    {
        std::cerr << "tstdepth_synth: --count must be at least 1 (got " << o.count << ")\n";
        return 2;
    }
    if (o.width < 16 || o.height < 16 || o.width > 8192 || o.height > 8192)
    {
        std::cerr << "tstdepth_synth: --size must be HxW with both sides in [16, 8192], e.g. 240x320 (got "
                  << o.height << "x" << o.width << ")\n";
        return 2;
    }
    // SIGTERM / SIGINT: finish the frame in progress, leave a valid list.txt, exit 3 (--resume continues).
    std::signal(SIGTERM, [](int) { synth::requestStop(); });
    std::signal(SIGINT, [](int) { synth::requestStop(); });
    // Before any EGL/OpenCV call: llvmpipe thread count, software rendering (reproducible bytes), EXR.
    setenv("LP_NUM_THREADS", std::to_string(o.threads).c_str(), 0);
    if (!hardware)
        setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
    setenv("OPENCV_IO_ENABLE_OPENEXR", "1", 0);
    try
    {
        synth::GeneratorStats st = synth::runGenerator(o);
        if (st.interrupted)
        {
            std::cerr << "tstdepth_synth: stopped after " << st.frames << " of " << o.count
                      << " frames; run the same command with --resume to continue\n";
            return 3;
        }
        if (o.progress)
            std::cerr << "tstdepth_synth: " << st.frames << " frames from " << st.scenes << " scenes ("
                      << st.rejected << " views rejected) in " << st.seconds
                      << " s = " << st.frames / std::max(st.seconds, 1e-9) << " frames/s\n";
    }
    catch (const std::exception& e)
    {
        std::cerr << "tstdepth_synth: error: " << e.what() << "\n";
        return 1;
    }
    return 0;
}
