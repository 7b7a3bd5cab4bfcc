// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Tests for tstdepth_synth: catalog parsing, exact metric depth, intrinsics, determinism, end to end.
#include "room_builder.hpp"
#include "room_types.hpp"
#include "synth.hpp"

#include <gtest/gtest.h>
#include <zip.h>

#include <csignal>
#include <sys/wait.h>
#include <unistd.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

namespace fs = std::filesystem;
using namespace synth;

namespace {

const char* kFurnitureDir = "/usr/share/sweethome3d/furniture";

fs::path tempDir(const std::string& name)
{
    fs::path p = fs::temp_directory_path() / ("tstdepth_synth_test_" + std::to_string(::getpid())) / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

bool glAvailable()
{
    static int state = -1;
    static std::string why;
    if (state < 0)
    {
        setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
        setenv("LP_NUM_THREADS", "2", 0);
        state = Renderer::available(&why) ? 1 : 0;
        if (state)
        {
            try
            {
                Renderer r(Intrinsics::nyu().scaled(64, 48));
            }
            catch (const std::exception& e)
            {
                why = e.what();
                state = 0;
            }
        }
    }
    if (!state)
        std::cerr << "[  SKIP    ] EGL/OpenGL unavailable: " << why << "\n";
    return state == 1;
}
#define REQUIRE_GL()                                                                                         \
    do                                                                                                       \
    {                                                                                                        \
        if (!glAvailable())                                                                                  \
            GTEST_SKIP()                                                                                     \
                << "EGL surfaceless OpenGL 4.5 is unavailable (install libegl-mesa0 libgl1-mesa-dri)";       \
    } while (0)

std::string readFile(const fs::path& p)
{
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// Analytic z-depth of the box room [0,W]x[0,L]x[0,H] seen from pose T for pixel (u, v).
double rayCastBox(const Intrinsics& K, const Mat4& T, double W, double L, double H, int u, int v)
{
    Vec3 dc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
    Vec3 o(T(0, 3), T(1, 3), T(2, 3));
    Vec3 d(T(0, 0) * dc[0] + T(0, 1) * dc[1] + T(0, 2), T(1, 0) * dc[0] + T(1, 1) * dc[1] + T(1, 2),
           T(2, 0) * dc[0] + T(2, 1) * dc[1] + T(2, 2));
    double best = 1e30;
    const double lo[3] = {0, 0, 0}, hi[3] = {W, L, H};
    for (int a = 0; a < 3; ++a)
    {
        if (std::abs(d[a]) < 1e-12)
            continue;
        for (double plane : {lo[a], hi[a]})
        {
            double t = (plane - o[a]) / d[a];
            if (t > 0 && t < best)
                best = t;  // inside a convex box: the nearest positive hit
        }
    }
    return best;  // along d with d_cam.z = 1, so t is the z-depth
}

void writeZip(const fs::path& path, const std::map<std::string, std::string>& entries)
{
    int err = 0;
    zip_t* z = zip_open(path.string().c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    ASSERT_NE(z, nullptr);
    std::vector<std::string> keep;
    keep.reserve(entries.size());
    for (auto& kv : entries)
    {
        keep.push_back(kv.second);
        zip_source_t* src = zip_source_buffer(z, keep.back().data(), keep.back().size(), 0);
        ASSERT_GE(zip_file_add(z, kv.first.c_str(), src, ZIP_FL_OVERWRITE), 0);
    }
    ASSERT_EQ(zip_close(z), 0);
}

}  // namespace

TEST(SynthCatalog, JavaProperties)
{
    std::string text =
        "# comment\n! also comment\nname=Chaise \\u00e0 bascule\nkey2 : caf\xe9\nlong=a\\\n    b\\\n  c\n"
        "sp\\ ace=x\nempty=\n";
    auto p = parseJavaProperties(text);
    EXPECT_EQ(p["name"], "Chaise \xc3\xa0 bascule");
    EXPECT_EQ(p["key2"], "caf\xc3\xa9");
    EXPECT_EQ(p["long"], "abc");
    EXPECT_EQ(p["sp ace"], "x");
    EXPECT_EQ(p.count("empty"), 1u);
    EXPECT_EQ(p.count("# comment"), 0u);
}

TEST(SynthCatalog, TinyHandMadeSh3f)
{
    fs::path dir = tempDir("sh3f");
    // A 2 x 1 x 4 (x, y, z) box OBJ in Sweet Home 3D's frame (y up), with a texture and an MTL.
    std::string obj = "mtllib box.mtl\nusemtl wood\n";
    const double X = 2, Y = 1, Z = 4;
    for (int i = 0; i < 8; ++i)
        obj += "v " + std::to_string((i & 1) * X) + " " + std::to_string(((i >> 1) & 1) * Y) + " " +
               std::to_string(((i >> 2) & 1) * Z) + "\n";
    obj += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
    const int faces[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5},
                             {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
    for (auto& f : faces)
        obj += "f " + std::to_string(f[0]) + "/1 " + std::to_string(f[1]) + "/2 " + std::to_string(f[2]) +
               "/3 " + std::to_string(f[3]) + "/4\n";
    std::string mtl =
        "newmtl wood\nKd 0.5 0.25 0.1\nKs 0.1 0.1 0.1\nNs 20\nd 1\nmap_Kd C:\\Users\\someone\\tex.png\n";
    cv::Mat tex(8, 8, CV_8UC3, cv::Scalar(10, 20, 30));
    std::vector<uint8_t> png;
    cv::imencode(".png", tex, png);
    std::string props =
        "# tiny test catalog\nid=test#tiny\nname=Tiny catalog\nlicense=Creative Commons Attribution 3.0 "
        "license\n"
        "id#1=test#box\nname#1=Rocking chair \\u00e0 bascule\ncategory#1=Living "
        "room\nmodel#1=/models/box/box.obj\n"
        "width#1=50\ndepth#1=40\nheight#1=100\nelevation#1=10\ndropOnTopElevation#1=45\ncreator#1="
        "Jos\xe9\nmovable#1=true\n"
        "doorOrWindow#1=false\nmodelRotation#1=1 0 0 0 0 1 0 -1 0\n"
        "id#2=test#table\nname#2=Dining "
        "table\ncategory#2=Kitchen\nmodel#2=/models/box/box.obj\nwidth#2=160\ndepth#2=90\nheight#2=75\n"
        "creator#2=me\n";
    writeZip(dir / "tiny.sh3f", {{"PluginFurnitureCatalog.properties", props},
                                 {"models/box/box.obj", obj},
                                 {"models/box/box.mtl", mtl},
                                 {"models/box/tex.png", std::string(png.begin(), png.end())}});
    auto items = loadFurnitureCatalog((dir / "tiny.sh3f").string());
    ASSERT_EQ(items.size(), 2u);
    const FurnitureItem& a = items[0];
    EXPECT_EQ(a.name, "Rocking chair \xc3\xa0 bascule");
    EXPECT_EQ(a.creator, "Jos\xc3\xa9");
    EXPECT_EQ(a.catalog, "Tiny catalog");
    EXPECT_TRUE(a.ccBy());
    EXPECT_EQ(a.model, "models/box/box.obj");
    EXPECT_NEAR(a.width, 0.5, 1e-12);
    EXPECT_NEAR(a.depth, 0.4, 1e-12);
    EXPECT_NEAR(a.height, 1.0, 1e-12);
    EXPECT_NEAR(a.elevation, 0.1, 1e-12);
    EXPECT_NEAR(a.dropOnTop, 0.45, 1e-12);
    EXPECT_TRUE(a.hasRotation);
    EXPECT_EQ(a.role, Role::Chair);
    EXPECT_EQ(items[1].role, Role::DiningTable);
    EXPECT_NEAR(items[1].dropOnTop, 0.75, 1e-12);  // default: the top of the box

    ZipArchive zip((dir / "tiny.sh3f").string());
    ASSERT_TRUE(zip.ok());
    auto mesh = loadFurnitureMesh(a, zip);
    ASSERT_TRUE(mesh);
    EXPECT_EQ(mesh->triangles(), 12u);
    // Object frame: x = width, y = depth (centred), z = height from 0.
    EXPECT_NEAR(mesh->bmin[0], -0.25, 1e-6);
    EXPECT_NEAR(mesh->bmax[0], 0.25, 1e-6);
    EXPECT_NEAR(mesh->bmin[1], -0.20, 1e-6);
    EXPECT_NEAR(mesh->bmax[1], 0.20, 1e-6);
    EXPECT_NEAR(mesh->bmin[2], 0.0, 1e-6);
    EXPECT_NEAR(mesh->bmax[2], 1.0, 1e-6);
    ASSERT_EQ(mesh->textures.size(), 1u);  // Windows absolute path resolved by basename
    EXPECT_EQ(mesh->textures[0].cols, 8);
    ASSERT_FALSE(mesh->materials.empty());
    EXPECT_NEAR(mesh->materials[0].kd[0], 0.5, 1e-6);
    // Normals are unit length and axis-aligned for a box.
    for (size_t i = 0; i < mesh->vertices.size(); i += 8)
    {
        cv::Vec3d n(mesh->vertices[i + 3], mesh->vertices[i + 4], mesh->vertices[i + 5]);
        EXPECT_NEAR(cv::norm(n), 1.0, 1e-4);
    }
}

TEST(SynthCatalog, RealCatalogs)
{
    if (!fs::exists(kFurnitureDir))
        GTEST_SKIP() << "sweethome3d-furniture not installed";
    AssetPaths ap = AssetPaths::discover(kFurnitureDir);
    ASSERT_GE(ap.furniture.size(), 4u);
    size_t total = 0, beds = 0, sofas = 0, windows = 0;
    for (const std::string& f : ap.furniture)
    {
        auto items = loadFurnitureCatalog(f);
        total += items.size();
        for (auto& i : items)
        {
            beds += i.role == Role::Bed;
            sofas += i.role == Role::Sofa;
            windows += i.role == Role::Window;
        }
    }
    EXPECT_GT(total, 800u);
    EXPECT_GT(beds, 5u);
    EXPECT_GT(sofas, 10u);
    EXPECT_GT(windows, 3u);
}

TEST(SynthDepth, MillimetreEncoding)
{
    cv::Mat d = (cv::Mat_<float>(1, 5) << 0.f, 1.2344f, 1.2346f, 70.f, -1.f);
    cv::Mat mm = depthToMillimetres(d);
    EXPECT_EQ(mm.type(), CV_16U);
    EXPECT_EQ(mm.at<uint16_t>(0), 0);
    EXPECT_EQ(mm.at<uint16_t>(1), 1234);
    EXPECT_EQ(mm.at<uint16_t>(2), 1235);
    EXPECT_EQ(mm.at<uint16_t>(3), 0);
    EXPECT_EQ(mm.at<uint16_t>(4), 0);
}

TEST(SynthRender, EmptyRoomDepthMatchesRayCasting)
{
    REQUIRE_GL();
    const Intrinsics K = Intrinsics::nyu();
    const double W = 4.3, L = 5.1, H = 2.7;
    Scene s = emptyRoom(W, L, H);
    Renderer r(K);
    r.setScene(s, nullptr);
    const Mat4 poses[] = {cameraPose({0.7, 0.9, 1.4}, 0.8, -0.25, 0.0),
                          cameraPose({3.6, 4.2, 1.1}, -2.2, -0.05, 0.04),
                          cameraPose({2.0, 0.4, 1.7}, 1.57, -0.6, -0.05),
                          cameraPose({0.3, 2.5, 0.9}, 0.05, 0.2, 0.1)};
    for (const Mat4& T : poses)
    {
        RenderOutput out;
        r.renderGeometry(T, out);
        double maxErr = 0;
        int bad = 0;
        for (int v = 0; v < K.height; ++v)
            for (int u = 0; u < K.width; ++u)
            {
                double ref = rayCastBox(K, T, W, L, H, u, v);
                double got = out.depth.at<float>(v, u);
                double e = std::abs(got - ref);
                maxErr = std::max(maxErr, e);
                if (e > 1e-3)
                    ++bad;
            }
        EXPECT_EQ(bad, 0);
        EXPECT_LE(maxErr, 1e-3) << "max depth error " << maxErr * 1000 << " mm";
        std::cout << "  empty room: max |depth - ray cast| = " << maxErr * 1e6 << " um\n";
        // Also after millimetre encoding: within half a millimetre of the ray-cast depth.
        cv::Mat mm = depthToMillimetres(out.depth);
        double maxMm = 0;
        for (int v = 0; v < K.height; v += 3)
            for (int u = 0; u < K.width; u += 3)
                maxMm = std::max(maxMm,
                                 std::abs(mm.at<uint16_t>(v, u) - 1000.0 * rayCastBox(K, T, W, L, H, u, v)));
        EXPECT_LE(maxMm, 0.5 + 1e-3);
    }
}

TEST(SynthRender, IntrinsicsRoundTrip)
{
    REQUIRE_GL();
    // Small camera-facing squares at known 3D points: their pixels' centroid must be the projection
    // of the centre, and the depth written there must be the point's z.
    const Intrinsics K = Intrinsics::nyu();
    Scene s = emptyRoom(6, 6, 3);
    const Mat4 T = cameraPose({0.5, 0.5, 1.3}, 0.7, -0.1, 0.03);
    const Mat3 R(T(0, 0), T(0, 1), T(0, 2), T(1, 0), T(1, 1), T(1, 2), T(2, 0), T(2, 1), T(2, 2));
    const Vec3 t(T(0, 3), T(1, 3), T(2, 3));
    std::vector<Vec3> pts = {{0.3, -0.2, 2.0},
                             {-0.6, 0.4, 3.1},
                             {0.05, 0.05, 1.2},
                             {0.9, -0.5, 2.6},
                             {-0.2, 0.3, 4.0}};
    uint32_t id = 100;
    for (const Vec3& pc : pts)
    {
        auto m = std::make_shared<Mesh>();
        m->materials.push_back(Material());
        const double h = 0.04;  // half size (camera frame, facing the camera)
        Vec3 c[4] = {pc + Vec3(-h, -h, 0), pc + Vec3(h, -h, 0), pc + Vec3(h, h, 0), pc + Vec3(-h, h, 0)};
        for (auto& q : c)
            m->addVertex(R * q + t, R * Vec3(0, 0, -1), 0, 0);
        m->indices = {0, 1, 2, 0, 2, 3};
        m->groups.push_back({0, 6, 0});
        m->computeBounds();
        Instance in;
        in.mesh = m;
        in.id = id++;
        s.instances.push_back(in);
    }
    Renderer r(K);
    r.setScene(s, nullptr);
    RenderOutput out;
    r.renderGeometry(T, out);
    for (size_t i = 0; i < pts.size(); ++i)
    {
        double su = 0, sv = 0, n = 0;
        for (int v = 0; v < K.height; ++v)
            for (int u = 0; u < K.width; ++u)
                if (out.instance.at<int>(v, u) == int(100 + i))
                {
                    su += u;
                    sv += v;
                    n += 1;
                }
        ASSERT_GT(n, 4) << "square " << i << " not visible";
        cv::Point2d p = K.project(pts[i]);
        EXPECT_NEAR(su / n, p.x, 0.5) << "square " << i;
        EXPECT_NEAR(sv / n, p.y, 0.5) << "square " << i;
        int u = int(std::lround(p.x)), v = int(std::lround(p.y));
        EXPECT_NEAR(out.depth.at<float>(v, u), pts[i][2], 1e-4);
        Vec3 back = K.backproject(u, v, out.depth.at<float>(v, u));
        EXPECT_NEAR(back[2], pts[i][2], 1e-4);
    }
    // Scaled intrinsics keep the same field of view.
    Intrinsics k2 = K.scaled(320, 240);
    EXPECT_NEAR(k2.fx, K.fx / 2, 1e-9);
    EXPECT_NEAR((k2.cx + 0.5) * 2 - 0.5, K.cx, 1e-9);
}

static int runSynth(const std::string& args)
{
    std::string cmd = std::string(TSTDEPTH_SYNTH_BIN) + " " + args + " --quiet";
    return std::system(cmd.c_str());
}

TEST(SynthEndToEnd, FewFramesListAndDeterminism)
{
    REQUIRE_GL();
    if (!fs::exists(kFurnitureDir))
        GTEST_SKIP() << "sweethome3d-furniture not installed (apt-get install sweethome3d-furniture)";
    fs::path a = tempDir("run_a"), b = tempDir("run_b"), c = tempDir("run_c");
    ASSERT_EQ(runSynth("--output=" + a.string() + " --count=3 --views-per-scene=2 --seed=11 --threads=2"), 0);
    ASSERT_EQ(runSynth("--output=" + b.string() + " --count=3 --views-per-scene=2 --seed=11 --threads=2"), 0);
    ASSERT_EQ(runSynth("--output=" + c.string() + " --count=1 --seed=12 --threads=2"), 0);
    // list.txt: 'rgb depth' per line, relative to the folder.
    std::ifstream lf(a / "list.txt");
    std::string rgbRel, depthRel;
    int lines = 0;
    while (lf >> rgbRel >> depthRel)
    {
        ++lines;
        cv::Mat rgb = cv::imread((a / rgbRel).string(), cv::IMREAD_UNCHANGED);
        cv::Mat d = cv::imread((a / depthRel).string(), cv::IMREAD_UNCHANGED);
        ASSERT_FALSE(rgb.empty()) << rgbRel;
        ASSERT_FALSE(d.empty()) << depthRel;
        EXPECT_EQ(rgb.type(), CV_8UC3);
        EXPECT_EQ(rgb.size(), cv::Size(640, 480));
        EXPECT_EQ(d.type(), CV_16U);
        EXPECT_EQ(d.size(), cv::Size(640, 480));
        double mn, mx;
        cv::minMaxLoc(d, &mn, &mx, nullptr, nullptr, d > 0);
        EXPECT_GT(cv::countNonZero(d), 0.8 * d.total());
        EXPECT_GE(mn, 200);
        EXPECT_LE(mx, 15000);
        cv::Scalar mean, sd;
        cv::meanStdDev(rgb, mean, sd);
        EXPECT_GT(sd[1], 10.0) << "flat image " << rgbRel;
        EXPECT_GT(mean[1], 30.0);
        EXPECT_LT(mean[1], 230.0);
        std::string stem = rgbRel.substr(rgbRel.find("rgb_") + 4);
        stem = stem.substr(0, stem.find('.'));
        std::string dirName = rgbRel.substr(0, rgbRel.find('/'));
        std::string meta = readFile(a / dirName / ("meta_" + stem + ".json"));
        EXPECT_NE(meta.find("\"intrinsics\""), std::string::npos);
        EXPECT_NE(meta.find("\"camera_to_world\""), std::string::npos);
        EXPECT_NE(meta.find("\"credits\""), std::string::npos);
        cv::Mat inst =
            cv::imread((a / dirName / ("instance_" + stem + ".png")).string(), cv::IMREAD_UNCHANGED);
        EXPECT_EQ(inst.type(), CV_16U);
    }
    EXPECT_EQ(lines, 3);
    // Same seed -> same bytes (every file); another seed -> other images.
    int files = 0;
    for (auto& e : fs::recursive_directory_iterator(a))
    {
        if (!e.is_regular_file())
            continue;
        fs::path rel = fs::relative(e.path(), a);
        ASSERT_TRUE(fs::exists(b / rel)) << rel;
        EXPECT_EQ(readFile(e.path()), readFile(b / rel)) << "differs: " << rel;
        ++files;
    }
    EXPECT_GE(files, 3 * 4 + 3);
    std::ifstream lc(c / "list.txt");
    std::string rgbC, depthC;
    ASSERT_TRUE(bool(lc >> rgbC >> depthC));
    std::ifstream la(a / "list.txt");
    std::string rgbA, depthA;
    la >> rgbA >> depthA;
    EXPECT_NE(readFile(a / rgbA), readFile(c / rgbC));
}

// ---------------------------------------------------------------------------------------------
// The v2 world's guarantees: NYU-like depth statistics, stop/resume, clear errors.

namespace {

struct RunResult
{
    int code;
    std::string err;
};
RunResult runSynthErr(const std::string& args)
{
    static int n = 0;
    const fs::path err = fs::temp_directory_path() /
                         ("tstdepth_synth_err_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    const std::string cmd = std::string(TSTDEPTH_SYNTH_BIN) + " " + args + " --quiet 2> " + err.string();
    const int st = std::system(cmd.c_str());
    RunResult r{WIFEXITED(st) ? WEXITSTATUS(st) : -1, readFile(err)};
    fs::remove(err);
    return r;
}

std::vector<std::string> listRows(const fs::path& dir)
{
    std::ifstream f(dir / "list.txt");
    std::vector<std::string> rows;
    for (std::string line; std::getline(f, line);)
        rows.push_back(line);
    return rows;
}

// Every regular file under a, byte for byte equal under b, and the same file set.
void expectSameTree(const fs::path& a, const fs::path& b)
{
    int files = 0;
    for (auto& e : fs::recursive_directory_iterator(a))
    {
        if (!e.is_regular_file())
            continue;
        const fs::path rel = fs::relative(e.path(), a);
        ASSERT_TRUE(fs::exists(b / rel)) << rel;
        EXPECT_EQ(readFile(e.path()), readFile(b / rel)) << "differs: " << rel;
        ++files;
    }
    for (auto& e : fs::recursive_directory_iterator(b))
        if (e.is_regular_file())
            EXPECT_TRUE(fs::exists(a / fs::relative(e.path(), b))) << "extra: " << fs::relative(e.path(), b);
    EXPECT_GT(files, 0);
}

bool assetsComplete()
{
    return AssetPaths::discover(kFurnitureDir).missingOptional().empty() && fs::exists(kFurnitureDir);
}

}  // namespace

TEST(SynthWorld, DepthStatisticsLikeNyu)
{
    // The generator's default frames must see as far as NYU's rooms do: per-frame median depths
    // centred on 2.2-3.5 m and at least 15 % of frames reaching beyond 6 m (99th percentile of the
    // frame's depths). 40 frames of one seed, at a small size (the statistics do not depend on it).
    REQUIRE_GL();
    if (!assetsComplete())
        GTEST_SKIP() << "asset packages missing (scripts/install_deps.sh installs them)";
    const fs::path d = tempDir("stats");
    ASSERT_EQ(runSynth("--output=" + d.string() + " --count=40 --views-per-scene=2 --seed=31 --size=120x160"),
              0);
    std::vector<double> medians;
    int far = 0;
    for (const std::string& row : listRows(d))
    {
        cv::Mat mm = cv::imread((d / row.substr(row.find(' ') + 1)).string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(mm.type(), CV_16U) << row;
        std::vector<uint16_t> v;
        for (auto it = mm.begin<uint16_t>(); it != mm.end<uint16_t>(); ++it)
            if (*it)
                v.push_back(*it);
        ASSERT_FALSE(v.empty());
        std::sort(v.begin(), v.end());
        medians.push_back(v[v.size() / 2] / 1000.0);
        if (v[size_t(0.99 * double(v.size() - 1))] > 6000)
            ++far;
    }
    ASSERT_EQ(medians.size(), 40u);
    std::sort(medians.begin(), medians.end());
    const double medianOfMedians = medians[medians.size() / 2];
    EXPECT_GE(medianOfMedians, 2.2);
    EXPECT_LE(medianOfMedians, 3.5);
    EXPECT_GE(far, 6) << "frames seeing beyond 6 m";
}

TEST(SynthWorld, ResumeAfterStopGivesTheSameFrames)
{
    REQUIRE_GL();
    if (!assetsComplete())
        GTEST_SKIP() << "asset packages missing (scripts/install_deps.sh installs them)";
    const std::string opts = " --views-per-scene=2 --seed=41 --size=60x80 --threads=2";
    const fs::path whole = tempDir("resume_whole"), parts = tempDir("resume_parts");
    ASSERT_EQ(runSynth("--output=" + whole.string() + " --count=5" + opts), 0);
    // A first run that stopped after 3 frames (mid-scene: 2 views per scene), its list.txt ending
    // in a half-written line as a kill -9 can leave it.
    ASSERT_EQ(runSynth("--output=" + parts.string() + " --count=3" + opts), 0);
    ASSERT_EQ(listRows(parts).size(), 3u);
    std::ofstream(parts / "list.txt", std::ios::app) << "bedroom_0009/rgb_000";
    // Without --resume a used folder is refused; with other options too.
    RunResult again = runSynthErr("--output=" + parts.string() + " --count=5" + opts);
    EXPECT_NE(again.code, 0);
    EXPECT_NE(again.err.find("--resume"), std::string::npos) << again.err;
    RunResult other = runSynthErr("--output=" + parts.string() +
                                  " --count=5 --resume --views-per-scene=3 --seed=41 --size=60x80");
    EXPECT_NE(other.code, 0);
    EXPECT_NE(other.err.find("other options"), std::string::npos) << other.err;
    ASSERT_EQ(runSynth("--output=" + parts.string() + " --count=5 --resume" + opts), 0);
    expectSameTree(whole, parts);
}

// Starts a 16-frame run, stops it with `sig` once two frames are listed, checks that every listed
// frame is complete on disk, resumes, and compares with an uninterrupted run of the same options.
static void stopMidRunThenResume(int sig, int seed, const std::string& name)
{
    const std::string opts =
        " --views-per-scene=3 --seed=" + std::to_string(seed) + " --size=60x80 --threads=2";
    const fs::path whole = tempDir(name + "_whole"), parts = tempDir(name + "_parts");
    ASSERT_EQ(runSynth("--output=" + whole.string() + " --count=16" + opts), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0)
    {
        const std::string out = "--output=" + parts.string(), seedArg = "--seed=" + std::to_string(seed);
        ::execl(TSTDEPTH_SYNTH_BIN, TSTDEPTH_SYNTH_BIN, out.c_str(), "--count=16", "--views-per-scene=3",
                seedArg.c_str(), "--size=60x80", "--threads=2", "--quiet", static_cast<char*>(nullptr));
        ::_exit(127);
    }
    for (int i = 0; i < 600 && listRows(parts).size() < 2; ++i)
        ::usleep(20000);
    ::kill(pid, sig);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    const std::vector<std::string> rows = listRows(parts);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0)
    {
        EXPECT_EQ(rows.size(), 16u) << "finished before the signal";
    }
    else if (sig == SIGTERM)
    {
        ASSERT_TRUE(WIFEXITED(status)) << "SIGTERM is handled: the generator exits, it is not killed";
        EXPECT_EQ(WEXITSTATUS(status), 3);
        EXPECT_LT(rows.size(), 16u);
    }
    else
    {
        EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == sig);
    }
    for (const std::string& row : rows)
    {  // every listed frame is complete on disk
        EXPECT_FALSE(cv::imread((parts / row.substr(0, row.find(' '))).string()).empty()) << row;
        EXPECT_FALSE(
            cv::imread((parts / row.substr(row.find(' ') + 1)).string(), cv::IMREAD_UNCHANGED).empty())
            << row;
    }
    ASSERT_EQ(runSynth("--output=" + parts.string() + " --count=16 --resume" + opts), 0);
    expectSameTree(whole, parts);
}

TEST(SynthWorld, SigtermLeavesAValidListAndResumes)
{
    REQUIRE_GL();
    if (!assetsComplete())
        GTEST_SKIP() << "asset packages missing (scripts/install_deps.sh installs them)";
    stopMidRunThenResume(SIGTERM, 43, "term");
}

TEST(SynthWorld, KillNineLosesNoListedFrameAndResumes)
{
    REQUIRE_GL();
    if (!assetsComplete())
        GTEST_SKIP() << "asset packages missing (scripts/install_deps.sh installs them)";
    stopMidRunThenResume(SIGKILL, 47, "kill");
}

TEST(SynthWorld, BadInputGivesAClearMessage)
{
    const fs::path d = tempDir("bad");
    struct Case
    {
        std::string args, says;
    };
    const std::vector<Case> cases = {
        {"--output=" + d.string() + "/a --count=0", "--count must be at least 1"},
        {"--output=" + d.string() + "/a --count=-3", "--count must be at least 1"},
        {"--output=" + d.string() + "/a --size=abc", "expected HxW"},
        {"--output=" + d.string() + "/a --size=240x", "expected HxW"},
        {"--output=" + d.string() + "/a --size=240x320x3", "expected HxW"},
        {"--output=" + d.string() + "/a --size=8x8", "--size must be HxW"},
        {"--count=3", "--output=DIR is required"},
        {"--output=" + d.string() + "/a --room=garage",
         "unknown room type 'garage': choose one of living_room bedroom"},
        {"--output=" + d.string() + "/a --furniture-dir=" + d.string() + "/none", "sweethome3d-furniture"},
        {"--output=" + d.string() + "/a --appearance=5", "--appearance: 5 is not an appearance: choose 2"},
        {"--output=" + d.string() + "/a --appearance=1", "--appearance: 1 is not an appearance: choose 2"},
        {"--output=" + d.string() + "/a --appearance=3x", "bad value in --appearance=3x"},
        {"--output=" + d.string() + "/a --appearance=", "bad value in --appearance="},
        {"--output=" + d.string() + "/a --world=street --appearance=3", "the street world has one look"},
    };
    for (const Case& c : cases)
    {
        RunResult r = runSynthErr(c.args);
        EXPECT_NE(r.code, 0) << c.args;
        EXPECT_NE(r.err.find(c.says), std::string::npos) << c.args << " said: " << r.err;
    }
    if (::geteuid() != 0)
    {  // root writes anywhere; a read-only folder then proves nothing
        fs::create_directories(d / "ro");
        fs::permissions(d / "ro", fs::perms::owner_read | fs::perms::owner_exec);
        RunResult r = runSynthErr("--output=" + (d / "ro" / "x").string() + " --count=1");
        EXPECT_NE(r.code, 0);
        EXPECT_NE(r.err.find("output folder"), std::string::npos) << r.err;
    }
    std::ofstream(d / "file") << "not a folder";
    RunResult r = runSynthErr("--output=" + (d / "file").string() + " --count=1");
    EXPECT_NE(r.code, 0);
    EXPECT_NE(r.err.find("output folder"), std::string::npos) << r.err;
}

// The world is defined by the order of its random draws: a seed must keep making the room it made
// when the v2 frames (training, validation, test) were rendered. One line per seed: room type, plan,
// instance and light counts, and a digest of every instance's label and placement (0.1 mm).
static std::string sceneSignature(const Scene& s)
{
    uint64_t h = 1469598103934665603ull;  // FNV-1a
    auto mix = [&](const std::string& t) {
        for (unsigned char c : t)
        {
            h ^= c;
            h *= 1099511628211ull;
        }
    };
    for (const Instance& in : s.instances)
    {
        char b[160];
        std::snprintf(b, sizeof(b), "%s %.4f %.4f %.4f %.4f|", in.label.c_str(), in.center[0], in.center[1],
                      in.center[2], in.yaw);
        mix(b);
    }
    char line[200];
    std::snprintf(line, sizeof(line), "%s %.4f x %.4f x %.4f, %zu instances, %zu lights, %016llx",
                  s.roomType.c_str(), s.roomW, s.roomL, s.roomH, s.instances.size(), s.lights.size(),
                  (unsigned long long)h);
    return line;
}

TEST(SynthWorld, SeedsMakeTheRoomsOfTheRenderedFrames)
{
    if (!assetsComplete())
        GTEST_SKIP() << "asset packages not installed";
    Library lib(AssetPaths::discover(kFurnitureDir));
    std::string got = sceneSignature(buildScene(lib, 3)) + "\n";  // a random type
    uint64_t seed = 5;
    for (const room::RoomType& t : room::roomTypes())
    {
        SceneOptions forced;
        forced.roomType = t.name;
        got += sceneSignature(buildScene(lib, seed++, forced)) + "\n";
    }
    EXPECT_EQ(got, "bathroom 2.5947 x 2.7356 x 2.8650, 25 instances, 1 lights, 8cfe9504d7bd1c96\n"
                   "living_room 5.3908 x 6.6981 x 2.5076, 64 instances, 4 lights, fbb78f96752a1d6e\n"
                   "bedroom 3.1109 x 3.7819 x 2.7910, 39 instances, 3 lights, 5b24d4b037573ccc\n"
                   "kitchen 2.6487 x 6.0874 x 2.7089, 29 instances, 3 lights, c9c28062fd7e8302\n"
                   "bathroom 2.7343 x 3.3957 x 2.4294, 22 instances, 2 lights, 8a8120ac1a9896f4\n"
                   "office 6.5443 x 4.8226 x 2.5608, 59 instances, 3 lights, e16853605b00a254\n"
                   "kids_room 4.0484 x 3.1965 x 3.0641, 37 instances, 2 lights, fa310112ad59b3db\n"
                   "dining_room 3.7871 x 5.5412 x 2.4922, 36 instances, 2 lights, 99ee808079cb1ef2\n")
        << "the room grammar draws its random numbers in another order: every seed now makes other rooms "
           "than the rendered "
           "v2 frames (doc/synthetic_data.md); if that is intended, it is a new world version";
}

TEST(SynthWorld, MissingAssetPackagesAreNamed)
{
    AssetPaths none;
    std::string all;
    for (const std::string& m : none.missingOptional())
        all += m + "\n";
    for (const char* pkg :
         {"sweethome3d", "blender-data", "lomiri-wallpapers-16.04", "mate-backgrounds", "ufoai-textures"})
        EXPECT_NE(all.find(pkg), std::string::npos) << pkg << " not named in:\n" << all;
}

TEST(SynthDepth, ToneMapSurvivesANonFinitePixel)
{
    // Degenerate model normals can shade a pixel NaN; exposure and white balance must ignore it
    // (a NaN channel mean once made such frames black).
    cv::Mat lin(48, 64, CV_32FC3, cv::Scalar(0.2, 0.3, 0.4));
    lin.at<cv::Vec3f>(10, 10) = cv::Vec3f(std::numeric_limits<float>::quiet_NaN(), 1.f, -5.f);
    lin.at<cv::Vec3f>(20, 20) = cv::Vec3f(std::numeric_limits<float>::infinity(), 0.3f, 0.4f);
    Rng rng(7);
    cv::Mat out = toneMap(lin, rng, 0.0, false);
    ASSERT_EQ(out.type(), CV_8UC3);
    const cv::Scalar m = cv::mean(out);
    for (int c = 0; c < 3; ++c)
        EXPECT_GT(m[c], 40.0) << "channel " << c;
}

// The camera's metering, by hand: a uniform grey frame (linear 0.5) with no spread, noise or blur
// is exposed to the key itself, so its centre pixel (no vignetting) is the filmic curve
// x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14) of the key, sRGB-encoded, times the camera's
// small random green cast (1 + 0.02 N: within 8 % here). Key 0.30 (appearances 2 and 3) gives
// sRGB 0.69, key 0.15 (appearance 4) 0.50.
TEST(SynthDepth, ToneMapExposesTheFramesLogAverageToTheMeteringKey)
{
    const cv::Mat lin(49, 65, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5));
    auto srgb8 = [](double key) {
        const double f = key * (2.51 * key + 0.03) / (key * (2.43 * key + 0.59) + 0.14);
        return 255 * (1.055 * std::pow(f, 1 / 2.4) - 0.055);
    };
    EXPECT_NEAR(srgb8(0.30), 0.69 * 255, 1.0);
    EXPECT_NEAR(srgb8(0.15), 0.50 * 255, 1.0);
    for (double key : {0.30, 0.15})
    {
        Metering m;
        m.key = key;
        m.spread = 0;
        Rng rng(5);
        const cv::Mat out = toneMap(lin, rng, 0.0, false, m);
        const double green = out.at<cv::Vec3b>(24, 32)[1];
        EXPECT_GE(green, srgb8(key * 0.92) - 0.5) << "key " << key;
        EXPECT_LE(green, srgb8(key * 1.08) + 0.5) << "key " << key;
    }
    EXPECT_EQ(meteringFor(2).key, 0.30);
    EXPECT_EQ(meteringFor(3).key, 0.30);
    EXPECT_EQ(meteringFor(4).key, 0.15);
    EXPECT_EQ(meteringFor(4).spread, 0.35);
}

// Appearances 3 and 4 change how a room looks, not what it is: a seed keeps its room, furniture,
// lights, window view and so its views, so that the validation and test seeds hold the same scenes
// in every look. Their bounce light raises the ambient by what an integrating sphere of the room's
// size and mean reflectance gives for the lamps inside it, E = F r / (A (1 - r)) per channel
// (F = 4 pi I: the lamps' flux), with r lowered by 55-90 % (appearance 4: 30-90 %) for openings and
// furniture. Appearance 3 keeps the lamps' intensities; appearance 4 scales each by its own factor,
// and has appearance 3's walls.
TEST(SynthWorld, AppearanceChangesTheLookNotTheRooms)
{
    if (!assetsComplete())
        GTEST_SKIP() << "asset packages not installed";
    Library lib(AssetPaths::discover(kFurnitureDir));
    for (int look : {3, 4})
        for (uint64_t seed : {3ull, 11ull, 900001ull})
        {
            SCOPED_TRACE("appearance " + std::to_string(look) + ", seed " + std::to_string(seed));
            SceneOptions so;
            so.appearance = look;
            const Scene a = buildScene(lib, seed), b = buildScene(lib, seed, so);
            EXPECT_EQ(sceneSignature(a), sceneSignature(b));
            EXPECT_EQ(a.hdri, b.hdri);
            ASSERT_EQ(a.lights.size(), b.lights.size());
            cv::Vec3d flux(0, 0, 0);
            int scaled = 0;
            for (size_t i = 0; i < a.lights.size(); ++i)
            {
                const Light &la = a.lights[i], &lb = b.lights[i];
                EXPECT_EQ(cv::norm(la.position - lb.position), 0.0);
                EXPECT_EQ(cv::norm(la.color - lb.color), 0.0);
                if (look == 3)
                    EXPECT_EQ(la.intensity, lb.intensity);
                else
                {  // exp(0.5 N): beyond 5 deviations (0.08-12x) is not a draw of it
                    EXPECT_GT(lb.intensity, la.intensity * 0.08f);
                    EXPECT_LT(lb.intensity, la.intensity * 12.f);
                    scaled += lb.intensity != la.intensity;
                }
                const bool inside = lb.position[0] > -0.1 && lb.position[1] > -0.1 &&
                                    lb.position[0] < b.roomW + 0.1 && lb.position[1] < b.roomL + 0.1;
                for (int c = 0; c < 3; ++c)
                    flux[c] += inside ? 4 * CV_PI * lb.intensity * lb.color[c] : 0.0;
            }
            if (look == 4)
            {
                EXPECT_EQ(scaled, int(a.lights.size())) << "every light gets its own factor";
                // the walls, floor and ceiling of appearance 3
                SceneOptions a3;
                a3.appearance = 3;
                const Scene c = buildScene(lib, seed, a3);
                for (size_t i = 0; i < c.instances.size() && i < b.instances.size(); ++i)
                    if (c.instances[i].id >= 1 && c.instances[i].id <= 3 && c.instances[i].mesh &&
                        !c.instances[i].mesh->textures.empty())
                        EXPECT_EQ(cv::norm(c.instances[i].mesh->textures[0], b.instances[i].mesh->textures[0],
                                           cv::NORM_INF),
                                  0.0);
            }
            // The shell's reflectance from the v3 scene's own floor (id 1), ceiling (2) and wall (3)
            // textures: sRGB means, linearised, weighted by area. The room's shell comes before the
            // shells of the spaces beyond its openings, which reuse the ids.
            std::map<uint32_t, cv::Vec3d> refl;
            for (const Instance& in : b.instances)
                if (in.id >= 1 && in.id <= 3 && in.mesh && !in.mesh->textures.empty())
                {
                    const cv::Scalar m = cv::mean(in.mesh->textures[0]);
                    refl.emplace(in.id, cv::Vec3d(std::pow(m[2] / 255, 2.2), std::pow(m[1] / 255, 2.2),
                                                  std::pow(m[0] / 255, 2.2)));
                }
            ASSERT_EQ(refl.size(), 3u) << "floor, ceiling and wall textures";
            const double flat = a.roomW * a.roomL, walls = 2 * (a.roomW + a.roomL) * a.roomH,
                         area = 2 * flat + walls;
            const cv::Vec3d r = (refl[1] * flat + refl[2] * flat + refl[3] * walls) / area;
            for (int c = 0; c < 3; ++c)
            {
                auto sphere = [&](double kept) {
                    const double rr = std::min(0.8, r[c] * kept);
                    return flux[c] * rr / (area * (1 - rr));
                };
                const double rise = double(b.ambientSky[c]) - double(a.ambientSky[c]);
                EXPECT_GE(rise, sphere(look == 4 ? 0.3 : 0.55) * 0.999) << "channel " << c;
                EXPECT_LE(rise, sphere(0.9) * 1.001) << "channel " << c;
                const double riseBelow = double(b.ambientGround[c]) - double(a.ambientGround[c]);
                EXPECT_GT(riseBelow, 0.0);
                EXPECT_LE(riseBelow, rise * 1.0001)
                    << "light from below comes off the floor, the darker surface";
            }
        }
}

// The bounce light as rendered: in an empty 4.3 x 5.1 x 2.7 m room, grey 200 everywhere (linear
// reflectance 0.586), lit by one lamp (I = 10) under its ceiling, the integrating sphere with 75 %
// of the reflectance kept (r = 0.44) adds E = 4 pi I r / (A (1 - r)) = 1.04 (A = 94.6 m2) to the
// ambient from above and below alike. Every surface must then brighten by its reflectance times E
// (linear colour), a little less where ambient occlusion darkens corners and edges.
TEST(SynthRender, BounceLightAddsTheIntegratingSpheresIrradiance)
{
    REQUIRE_GL();
    const double W = 4.3, L = 5.1, H = 2.7, albedo = std::pow(200.0 / 255, 2.2);
    const Intrinsics K = Intrinsics::nyu().scaled(160, 120);
    Renderer r(K);
    const Mat4 T = cameraPose(Vec3(0.6, 0.6, 1.4), std::atan2(L, W), 20 * CV_PI / 180, 0.0);
    double ceiling[2] = {0, 0}, walls[2] = {0, 0};
    for (int bounce = 0; bounce < 2; ++bounce)
    {
        Scene s = emptyRoom(W, L, H);
        if (bounce)
            room::addBounceLight(s, cv::Vec3d::all(albedo), cv::Vec3d::all(albedo), 0.75);
        r.setScene(s, nullptr);
        RenderOutput out;
        r.renderGeometry(T, out);
        r.renderColor(T, out);
        double sum[2] = {0, 0};
        int n[2] = {0, 0};
        for (int y = 0; y < out.instance.rows; ++y)
            for (int x = 0; x < out.instance.cols; ++x)
            {
                const int id = out.instance.at<int>(y, x);
                const int k = id == 2 ? 0 : (id >= 3 && id <= 6) ? 1 : -1;
                if (k >= 0)
                {
                    sum[k] += out.color.at<cv::Vec3f>(y, x)[1];
                    ++n[k];
                }
            }
        ASSERT_GT(n[0], 1000) << "the pose must see the ceiling";
        ASSERT_GT(n[1], 1000) << "the pose must see the walls";
        ceiling[bounce] = sum[0] / n[0];
        walls[bounce] = sum[1] / n[1];
    }
    const double r0 = 0.586 * 0.75, e = 4 * CV_PI * 10 * r0 / ((2 * W * L + 2 * (W + L) * H) * (1 - r0));
    EXPECT_NEAR(e, 1.04, 0.01);
    const double riseCeiling = ceiling[1] - ceiling[0], riseWalls = walls[1] - walls[0];
    std::cout << "  brightening (linear green): ceiling " << riseCeiling << ", walls " << riseWalls
              << "; reflectance x E = " << albedo * e << "\n";
    EXPECT_GT(riseCeiling, 0.85 * albedo * e);
    EXPECT_LT(riseCeiling, 1.0 * albedo * e);
    EXPECT_GT(riseWalls, 0.85 * albedo * e);
    EXPECT_LT(riseWalls, 1.0 * albedo * e);
}
