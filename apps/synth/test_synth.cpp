// Tests for tstdepth_synth: catalog parsing, exact metric depth, intrinsics, determinism, end to end.
#include "synth.hpp"

#include <gtest/gtest.h>
#include <zip.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;
using namespace synth;

namespace {

const char* kFurnitureDir = "/usr/share/sweethome3d/furniture";

fs::path tempDir(const std::string& name) {
    fs::path p = fs::temp_directory_path() / ("tstdepth_synth_test_" + std::to_string(::getpid())) / name;
    fs::remove_all(p);
    fs::create_directories(p);
    return p;
}

bool glAvailable() {
    static int state = -1;
    static std::string why;
    if (state < 0) {
        setenv("LIBGL_ALWAYS_SOFTWARE", "1", 0);
        setenv("LP_NUM_THREADS", "2", 0);
        state = Renderer::available(&why) ? 1 : 0;
        if (state) {
            try { Renderer r(Intrinsics::nyu().scaled(64, 48)); } catch (const std::exception& e) { why = e.what(); state = 0; }
        }
    }
    if (!state) std::cerr << "[  SKIP    ] EGL/OpenGL unavailable: " << why << "\n";
    return state == 1;
}
#define REQUIRE_GL() do { if (!glAvailable()) GTEST_SKIP() << "EGL surfaceless OpenGL 4.5 is unavailable (install libegl-mesa0 libgl1-mesa-dri)"; } while (0)

std::string readFile(const fs::path& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

// Analytic z-depth of the box room [0,W]x[0,L]x[0,H] seen from pose T for pixel (u, v).
double rayCastBox(const Intrinsics& K, const Mat4& T, double W, double L, double H, int u, int v) {
    Vec3 dc((u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0);
    Vec3 o(T(0, 3), T(1, 3), T(2, 3));
    Vec3 d(T(0, 0) * dc[0] + T(0, 1) * dc[1] + T(0, 2), T(1, 0) * dc[0] + T(1, 1) * dc[1] + T(1, 2),
           T(2, 0) * dc[0] + T(2, 1) * dc[1] + T(2, 2));
    double best = 1e30;
    const double lo[3] = {0, 0, 0}, hi[3] = {W, L, H};
    for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) < 1e-12) continue;
        for (double plane : {lo[a], hi[a]}) {
            double t = (plane - o[a]) / d[a];
            if (t > 0 && t < best) best = t;  // inside a convex box: the nearest positive hit
        }
    }
    return best;  // along d with d_cam.z = 1, so t is the z-depth
}

void writeZip(const fs::path& path, const std::map<std::string, std::string>& entries) {
    int err = 0;
    zip_t* z = zip_open(path.string().c_str(), ZIP_CREATE | ZIP_TRUNCATE, &err);
    ASSERT_NE(z, nullptr);
    std::vector<std::string> keep;
    keep.reserve(entries.size());
    for (auto& kv : entries) {
        keep.push_back(kv.second);
        zip_source_t* src = zip_source_buffer(z, keep.back().data(), keep.back().size(), 0);
        ASSERT_GE(zip_file_add(z, kv.first.c_str(), src, ZIP_FL_OVERWRITE), 0);
    }
    ASSERT_EQ(zip_close(z), 0);
}

}  // namespace

TEST(SynthCatalog, JavaProperties) {
    std::string text = "# comment\n! also comment\nname=Chaise \\u00e0 bascule\nkey2 : caf\xe9\nlong=a\\\n    b\\\n  c\n"
                       "sp\\ ace=x\nempty=\n";
    auto p = parseJavaProperties(text);
    EXPECT_EQ(p["name"], "Chaise \xc3\xa0 bascule");
    EXPECT_EQ(p["key2"], "caf\xc3\xa9");
    EXPECT_EQ(p["long"], "abc");
    EXPECT_EQ(p["sp ace"], "x");
    EXPECT_EQ(p.count("empty"), 1u);
    EXPECT_EQ(p.count("# comment"), 0u);
}

TEST(SynthCatalog, TinyHandMadeSh3f) {
    fs::path dir = tempDir("sh3f");
    // A 2 x 1 x 4 (x, y, z) box OBJ in Sweet Home 3D's frame (y up), with a texture and an MTL.
    std::string obj = "mtllib box.mtl\nusemtl wood\n";
    const double X = 2, Y = 1, Z = 4;
    for (int i = 0; i < 8; ++i)
        obj += "v " + std::to_string((i & 1) * X) + " " + std::to_string(((i >> 1) & 1) * Y) + " " + std::to_string(((i >> 2) & 1) * Z) + "\n";
    obj += "vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n";
    const int faces[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
    for (auto& f : faces) obj += "f " + std::to_string(f[0]) + "/1 " + std::to_string(f[1]) + "/2 " + std::to_string(f[2]) + "/3 " + std::to_string(f[3]) + "/4\n";
    std::string mtl = "newmtl wood\nKd 0.5 0.25 0.1\nKs 0.1 0.1 0.1\nNs 20\nd 1\nmap_Kd C:\\Users\\someone\\tex.png\n";
    cv::Mat tex(8, 8, CV_8UC3, cv::Scalar(10, 20, 30));
    std::vector<uint8_t> png;
    cv::imencode(".png", tex, png);
    std::string props =
        "# tiny test catalog\nid=test#tiny\nname=Tiny catalog\nlicense=Creative Commons Attribution 3.0 license\n"
        "id#1=test#box\nname#1=Rocking chair \\u00e0 bascule\ncategory#1=Living room\nmodel#1=/models/box/box.obj\n"
        "width#1=50\ndepth#1=40\nheight#1=100\nelevation#1=10\ndropOnTopElevation#1=45\ncreator#1=Jos\xe9\nmovable#1=true\n"
        "doorOrWindow#1=false\nmodelRotation#1=1 0 0 0 0 1 0 -1 0\n"
        "id#2=test#table\nname#2=Dining table\ncategory#2=Kitchen\nmodel#2=/models/box/box.obj\nwidth#2=160\ndepth#2=90\nheight#2=75\n"
        "creator#2=me\n";
    writeZip(dir / "tiny.sh3f", {{"PluginFurnitureCatalog.properties", props}, {"models/box/box.obj", obj},
                                 {"models/box/box.mtl", mtl}, {"models/box/tex.png", std::string(png.begin(), png.end())}});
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
    EXPECT_NEAR(mesh->bmin[0], -0.25, 1e-6); EXPECT_NEAR(mesh->bmax[0], 0.25, 1e-6);
    EXPECT_NEAR(mesh->bmin[1], -0.20, 1e-6); EXPECT_NEAR(mesh->bmax[1], 0.20, 1e-6);
    EXPECT_NEAR(mesh->bmin[2], 0.0, 1e-6);   EXPECT_NEAR(mesh->bmax[2], 1.0, 1e-6);
    ASSERT_EQ(mesh->textures.size(), 1u);  // Windows absolute path resolved by basename
    EXPECT_EQ(mesh->textures[0].cols, 8);
    ASSERT_FALSE(mesh->materials.empty());
    EXPECT_NEAR(mesh->materials[0].kd[0], 0.5, 1e-6);
    // Normals are unit length and axis-aligned for a box.
    for (size_t i = 0; i < mesh->vertices.size(); i += 8) {
        cv::Vec3d n(mesh->vertices[i + 3], mesh->vertices[i + 4], mesh->vertices[i + 5]);
        EXPECT_NEAR(cv::norm(n), 1.0, 1e-4);
    }
}

TEST(SynthCatalog, RealCatalogs) {
    if (!fs::exists(kFurnitureDir)) GTEST_SKIP() << "sweethome3d-furniture not installed";
    AssetPaths ap = AssetPaths::discover(kFurnitureDir);
    ASSERT_GE(ap.furniture.size(), 4u);
    size_t total = 0, beds = 0, sofas = 0, windows = 0;
    for (const std::string& f : ap.furniture) {
        auto items = loadFurnitureCatalog(f);
        total += items.size();
        for (auto& i : items) { beds += i.role == Role::Bed; sofas += i.role == Role::Sofa; windows += i.role == Role::Window; }
    }
    EXPECT_GT(total, 800u);
    EXPECT_GT(beds, 5u);
    EXPECT_GT(sofas, 10u);
    EXPECT_GT(windows, 3u);
}

TEST(SynthDepth, MillimetreEncoding) {
    cv::Mat d = (cv::Mat_<float>(1, 5) << 0.f, 1.2344f, 1.2346f, 70.f, -1.f);
    cv::Mat mm = depthToMillimetres(d);
    EXPECT_EQ(mm.type(), CV_16U);
    EXPECT_EQ(mm.at<uint16_t>(0), 0);
    EXPECT_EQ(mm.at<uint16_t>(1), 1234);
    EXPECT_EQ(mm.at<uint16_t>(2), 1235);
    EXPECT_EQ(mm.at<uint16_t>(3), 0);
    EXPECT_EQ(mm.at<uint16_t>(4), 0);
}

TEST(SynthRender, EmptyRoomDepthMatchesRayCasting) {
    REQUIRE_GL();
    const Intrinsics K = Intrinsics::nyu();
    const double W = 4.3, L = 5.1, H = 2.7;
    Scene s = emptyRoom(W, L, H);
    Renderer r(K);
    r.setScene(s, nullptr);
    const Mat4 poses[] = {cameraPose({0.7, 0.9, 1.4}, 0.8, -0.25, 0.0), cameraPose({3.6, 4.2, 1.1}, -2.2, -0.05, 0.04),
                          cameraPose({2.0, 0.4, 1.7}, 1.57, -0.6, -0.05), cameraPose({0.3, 2.5, 0.9}, 0.05, 0.2, 0.1)};
    for (const Mat4& T : poses) {
        RenderOutput out;
        r.renderGeometry(T, out);
        double maxErr = 0;
        int bad = 0;
        for (int v = 0; v < K.height; ++v)
            for (int u = 0; u < K.width; ++u) {
                double ref = rayCastBox(K, T, W, L, H, u, v);
                double got = out.depth.at<float>(v, u);
                double e = std::abs(got - ref);
                maxErr = std::max(maxErr, e);
                if (e > 1e-3) ++bad;
            }
        EXPECT_EQ(bad, 0);
        EXPECT_LE(maxErr, 1e-3) << "max depth error " << maxErr * 1000 << " mm";
        std::cout << "  empty room: max |depth - ray cast| = " << maxErr * 1e6 << " um\n";
        // Also after millimetre encoding: within half a millimetre of the ray-cast depth.
        cv::Mat mm = depthToMillimetres(out.depth);
        double maxMm = 0;
        for (int v = 0; v < K.height; v += 3)
            for (int u = 0; u < K.width; u += 3)
                maxMm = std::max(maxMm, std::abs(mm.at<uint16_t>(v, u) - 1000.0 * rayCastBox(K, T, W, L, H, u, v)));
        EXPECT_LE(maxMm, 0.5 + 1e-3);
    }
}

TEST(SynthRender, IntrinsicsRoundTrip) {
    REQUIRE_GL();
    // Small camera-facing squares at known 3D points: their pixels' centroid must be the projection
    // of the centre, and the depth written there must be the point's z.
    const Intrinsics K = Intrinsics::nyu();
    Scene s = emptyRoom(6, 6, 3);
    const Mat4 T = cameraPose({0.5, 0.5, 1.3}, 0.7, -0.1, 0.03);
    const Mat3 R(T(0, 0), T(0, 1), T(0, 2), T(1, 0), T(1, 1), T(1, 2), T(2, 0), T(2, 1), T(2, 2));
    const Vec3 t(T(0, 3), T(1, 3), T(2, 3));
    std::vector<Vec3> pts = {{0.3, -0.2, 2.0}, {-0.6, 0.4, 3.1}, {0.05, 0.05, 1.2}, {0.9, -0.5, 2.6}, {-0.2, 0.3, 4.0}};
    uint32_t id = 100;
    for (const Vec3& pc : pts) {
        auto m = std::make_shared<Mesh>();
        m->materials.push_back(Material());
        const double h = 0.04;  // half size (camera frame, facing the camera)
        Vec3 c[4] = {pc + Vec3(-h, -h, 0), pc + Vec3(h, -h, 0), pc + Vec3(h, h, 0), pc + Vec3(-h, h, 0)};
        for (auto& q : c) m->addVertex(R * q + t, R * Vec3(0, 0, -1), 0, 0);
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
    for (size_t i = 0; i < pts.size(); ++i) {
        double su = 0, sv = 0, n = 0;
        for (int v = 0; v < K.height; ++v)
            for (int u = 0; u < K.width; ++u)
                if (out.instance.at<int>(v, u) == int(100 + i)) { su += u; sv += v; n += 1; }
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

static int runSynth(const std::string& args) {
    std::string cmd = std::string(TSTDEPTH_SYNTH_BIN) + " " + args + " --quiet";
    return std::system(cmd.c_str());
}

TEST(SynthEndToEnd, FewFramesListAndDeterminism) {
    REQUIRE_GL();
    if (!fs::exists(kFurnitureDir)) GTEST_SKIP() << "sweethome3d-furniture not installed (apt-get install sweethome3d-furniture)";
    fs::path a = tempDir("run_a"), b = tempDir("run_b"), c = tempDir("run_c");
    ASSERT_EQ(runSynth("--output=" + a.string() + " --count=3 --views-per-scene=2 --seed=11 --threads=2"), 0);
    ASSERT_EQ(runSynth("--output=" + b.string() + " --count=3 --views-per-scene=2 --seed=11 --threads=2"), 0);
    ASSERT_EQ(runSynth("--output=" + c.string() + " --count=1 --seed=12 --threads=2"), 0);
    // list.txt: 'rgb depth' per line, relative to the folder.
    std::ifstream lf(a / "list.txt");
    std::string rgbRel, depthRel;
    int lines = 0;
    while (lf >> rgbRel >> depthRel) {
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
        cv::Mat inst = cv::imread((a / dirName / ("instance_" + stem + ".png")).string(), cv::IMREAD_UNCHANGED);
        EXPECT_EQ(inst.type(), CV_16U);
    }
    EXPECT_EQ(lines, 3);
    // Same seed -> same bytes (every file); another seed -> other images.
    int files = 0;
    for (auto& e : fs::recursive_directory_iterator(a)) {
        if (!e.is_regular_file()) continue;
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
