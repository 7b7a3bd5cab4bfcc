// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Tests for the street world: the AC3D and SGI readers against hand-written files, the road,
// camera, depth code and LiDAR pattern against hand-computed values, and the generator end to end
// on the TORCS tracks (torcs-data).
#include "ac3d_reader.hpp"
#include "sgi_image.hpp"
#include "street_world.hpp"

#include <gtest/gtest.h>

#include <opencv2/imgcodecs.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace fs = std::filesystem;
using namespace synth;

namespace {

const char* kTorcs = "/usr/share/games/torcs";

// A model with a material, a parent with `loc`, a child with a rotation and three textures (the
// first kept), a polygon and a triangle strip.
const char* kTinyAc3d = R"(AC3Db
MATERIAL "grey" rgb 0.5 0.25 1 amb 0.2 0.2 0.2 emis 0 0 0 spec 0.1 0.2 0.3 shi 12 trans 0
OBJECT world
kids 1
OBJECT group
name "parent"
loc 10 0 0
kids 1
OBJECT poly
name "TKMN0"
data 5
ab
c
texture "road.rgb" base
texture "shadow.rgb" tiled
texture empty_texture_no_mapping skids
texrep 2 1
rot 0 -1 0 1 0 0 0 0 1
loc 0 1 0
numvert 4
0 0 0 0 1 0
1 0 0 0 1 0
0 0 1 0 1 0
1 0 1 0 1 0
numsurf 2
SURF 0x34
mat 0
refs 4
0 0 0 9 9
1 1 0 9 9
2 0 1 9 9
3 1 1 9 9
SURF 0x20
mat 0
refs 3
0 0 0
1 1 0
3 1 1
kids 0
)";

std::string readFile(const fs::path& p)
{
    std::ifstream f(p, std::ios::binary);
    std::stringstream ss;
    ss << f.rdbuf();
    return ss.str();
}

void expectThrowsWith(const std::function<void()>& f, const std::string& part)
{
    try
    {
        f();
        ADD_FAILURE() << "no exception; expected one mentioning \"" << part << "\"";
    }
    catch (const std::runtime_error& e)
    {
        EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
}

// An SGI header for an 8-bit xsize x ysize x zsize image.
std::vector<uint8_t> sgiHeader(int storage, int xs, int ys, int zs)
{
    std::vector<uint8_t> h(512, 0);
    h[0] = 0x01, h[1] = 0xda, h[2] = uint8_t(storage), h[3] = 1;
    h[5] = 3;
    h[6] = uint8_t(xs >> 8), h[7] = uint8_t(xs), h[8] = uint8_t(ys >> 8), h[9] = uint8_t(ys);
    h[10] = uint8_t(zs >> 8), h[11] = uint8_t(zs);
    return h;
}
void put32(std::vector<uint8_t>& b, size_t at, uint32_t v)
{
    b[at] = uint8_t(v >> 24), b[at + 1] = uint8_t(v >> 16), b[at + 2] = uint8_t(v >> 8),
    b[at + 3] = uint8_t(v);
}

}  // namespace

TEST(Ac3dReader, ReadsTransformsTheFirstTextureAndBothSurfaceKinds)
{
    const Ac3dModel m = parseAc3d(kTinyAc3d, "tiny.ac");
    ASSERT_EQ(m.materials.size(), 1u);
    EXPECT_EQ(m.materials[0].name, "grey");
    EXPECT_EQ(m.materials[0].rgb, cv::Vec3f(0.5f, 0.25f, 1.f));
    EXPECT_EQ(m.materials[0].specular, cv::Vec3f(0.1f, 0.2f, 0.3f));
    EXPECT_FLOAT_EQ(m.materials[0].shininess, 12.f);
    ASSERT_EQ(m.objects.size(), 1u);  // the groups have no vertices
    const Ac3dObject& o = m.objects[0];
    EXPECT_EQ(o.name, "TKMN0");
    EXPECT_EQ(o.texture, "road.rgb");  // the first of three, not the last
    EXPECT_EQ(o.texrep, cv::Vec2f(2, 1));
    ASSERT_EQ(o.vertices.size(), 4u);
    // Own rotation (x -> y) and loc (0 1 0), then the parent's loc (10 0 0): (1,0,0) -> (10, 2, 0).
    EXPECT_EQ(o.vertices[0], cv::Vec3f(10, 1, 0));
    EXPECT_EQ(o.vertices[1], cv::Vec3f(10, 2, 0));
    EXPECT_EQ(o.vertices[2], cv::Vec3f(10, 1, 1));
    ASSERT_EQ(o.normals.size(), 4u);
    EXPECT_EQ(o.normals[0], cv::Vec3f(-1, 0, 0));  // (0 1 0) rotated
    ASSERT_EQ(o.surfaces.size(), 2u);
    EXPECT_EQ(o.surfaces[0].kind, Ac3dSurface::TriangleStrip);
    EXPECT_TRUE(o.surfaces[0].smooth);
    EXPECT_TRUE(o.surfaces[0].twoSided);
    EXPECT_EQ(o.surfaces[0].uv[1], cv::Vec2f(1, 0));  // the first pair of each reference
    EXPECT_EQ(o.surfaces[1].kind, Ac3dSurface::Polygon);
    EXPECT_FALSE(o.surfaces[1].smooth);
    // A strip's second triangle is reversed to keep the winding; a polygon is a fan.
    const std::vector<cv::Vec3i> strip = surfaceTriangles(o.surfaces[0]);
    ASSERT_EQ(strip.size(), 2u);
    EXPECT_EQ(strip[0], cv::Vec3i(0, 1, 2));
    EXPECT_EQ(strip[1], cv::Vec3i(2, 1, 3));
    EXPECT_EQ(surfaceTriangles(o.surfaces[1]), std::vector<cv::Vec3i>{cv::Vec3i(0, 1, 2)});
}

TEST(Ac3dReader, DropsDegenerateStripTrianglesAndDrawsNoLines)
{
    Ac3dSurface s;
    s.kind = Ac3dSurface::TriangleStrip;
    s.refs = {0, 1, 1, 2, 3};  // a repeated vertex joins two strips
    s.uv.resize(5);
    EXPECT_EQ(surfaceTriangles(s), std::vector<cv::Vec3i>{cv::Vec3i(2, 3, 4)});
    s.kind = Ac3dSurface::Line;
    EXPECT_TRUE(surfaceTriangles(s).empty());
}

TEST(Ac3dReader, TheEndOfTheFileEndsATreeThatDeclaredMoreKids)
{
    // TORCS's track generator writes fewer objects than "kids" declares.
    const std::string text =
        "AC3Db\nMATERIAL \"m\" rgb 1 1 1\nOBJECT world\nkids 3\nOBJECT poly\nname \"a\"\n"
        "numvert 1\n0 0 0\nkids 0\n";
    const Ac3dModel m = parseAc3d(text);
    ASSERT_EQ(m.objects.size(), 1u);
    EXPECT_EQ(m.objects[0].name, "a");
}

TEST(Ac3dReader, DamagedFilesNameTheLineAndTheProblem)
{
    const std::string head = "AC3Db\nMATERIAL \"m\" rgb 1 1 1\nOBJECT world\nkids 1\nOBJECT poly\n";
    const auto parse = [](const std::string& t) { return [t] { parseAc3d(t, "bad.ac"); }; };
    expectThrowsWith(parse("OBJECT world\n"), "bad.ac:1: no AC3D header");
    expectThrowsWith(parse(""), "no AC3D header");
    expectThrowsWith(parse("AC3Db\nMATERIAL \"m\" rgb 1 1 1\n"), "no OBJECT");
    expectThrowsWith(parse("AC3Db\nMATERIAL \"m\" rgb 1 x 1\n"), "bad.ac:2: \"x\" is not a finite number");
    expectThrowsWith(parse("AC3Db\nMATERIAL \"m\" glow 1\n"), "unknown MATERIAL field \"glow\"");
    expectThrowsWith(parse("AC3Db\nMATERIAL \"m rgb 1 1 1\n"), "quoted string is not closed");
    expectThrowsWith(parse(head + "numvert 2\n0 0 0\n"), "ends inside a vertex list");
    expectThrowsWith(parse(head + "numvert -1\n"), "expected a whole number");
    expectThrowsWith(parse(head + "numvert 99999999999\n"), "expected a whole number");
    expectThrowsWith(parse(head + "numvert 1\n0 0 nan\n"), "is not a finite number");
    expectThrowsWith(parse(head + "numvert 2\n0 0 0 0 1 0\n1 0 0\n"), "only some vertices carry normals");
    expectThrowsWith(parse(head + "numvert 1\n0 0 0\nnumsurf 1\nSURF 0x10\nmat 0\nrefs 1\n5 0 0\n"),
                     "reference to vertex 5 of 1");
    // found by fuzz_ac3d_model (2026-12-23): a second vertex list would leave the surfaces'
    // references pointing past it
    expectThrowsWith(parse(head + "numvert 2\n0 0 0\n1 0 0\nnumsurf 1\nSURF 0x10\nmat 0\nrefs 1\n1 0 0\n"
                                  "numvert 1\n0 0 0\n"),
                     "bad.ac:14: numvert after the object's surfaces");
    expectThrowsWith(parse(head + "numvert 1\n0 0 0\nnumsurf 1\nSURF 0x10\nmat 3\n"),
                     "material 3 does not exist");
    expectThrowsWith(parse(head + "numvert 1\n0 0 0\nnumsurf 1\nSURF 0x07\n"), "unknown surface type 7");
    expectThrowsWith(parse(head + "numvert 1\n0 0 0\nnumsurf 1\nSURF zz\n"), "SURF flags \"zz\"");
    expectThrowsWith(parse(head + "numvert 1\n0 0 0\nnumsurf 1\nfoo\n"), "expected \"SURF flags\"");
    expectThrowsWith(parse(head + "wobble 1\n"), "unknown object field \"wobble\"");
    expectThrowsWith(
        parse("AC3Db\nOBJECT world\nkids 1\nOBJECT poly\nnumvert 1\n0 0 0\nnumsurf 1\nSURF 0\nrefs 1\n0\n"),
        "a surface without a material, and the file defines none");
    expectThrowsWith(parse(head + "data 1000\nab\n"), "runs past the end of the file");
    expectThrowsWith(parse(head + "kids 1\nMATERIAL \"m\"\n"), "expected a child OBJECT");
    expectThrowsWith(parse(head + "kids 0\nOBJECT poly\nkids 0\n"), "a second top-level OBJECT");
    std::string deep = "AC3Db\nOBJECT world\n";
    for (int i = 0; i < 70; ++i)
        deep += "kids 1\nOBJECT group\n";
    expectThrowsWith(parse(deep), "nested deeper than 64");
    expectThrowsWith([] { readAc3dFile("/nonexistent/x.ac"); }, "cannot read /nonexistent/x.ac");
}

TEST(SgiImage, DecodesVerbatimAndRunLengthImagesTopRowFirst)
{
    // 2x2 RGB, verbatim: planes R, G, B, each bottom row first.
    std::vector<uint8_t> v = sgiHeader(0, 2, 2, 3);
    const uint8_t planes[12] = {1, 2, 3, 4, 10, 20, 30, 40, 100, 110, 120, 130};
    v.insert(v.end(), planes, planes + 12);
    const cv::Mat a = decodeSgiImage(v);
    ASSERT_EQ(a.type(), CV_8UC3);
    EXPECT_EQ(a.at<cv::Vec3b>(1, 0), cv::Vec3b(100, 10, 1));  // bottom-left: B G R
    EXPECT_EQ(a.at<cv::Vec3b>(0, 1), cv::Vec3b(130, 40, 4));  // top-right
    // 3x1 grey + alpha, run-length: grey "repeat 7 three times", alpha "literal 0 128 255".
    std::vector<uint8_t> r = sgiHeader(1, 3, 1, 2);
    const size_t tables = r.size();
    r.resize(tables + 16);
    const uint8_t grey[] = {0x03, 7, 0x00}, alpha[] = {0x83, 0, 128, 255, 0x00};
    put32(r, tables, uint32_t(r.size()));
    put32(r, tables + 8, 3);
    r.insert(r.end(), grey, grey + 3);
    put32(r, tables + 4, uint32_t(r.size()));
    put32(r, tables + 12, 5);
    r.insert(r.end(), alpha, alpha + 5);
    const cv::Mat b = decodeSgiImage(r);
    ASSERT_EQ(b.type(), CV_8UC4);
    EXPECT_EQ(b.at<cv::Vec4b>(0, 0), cv::Vec4b(7, 7, 7, 0));
    EXPECT_EQ(b.at<cv::Vec4b>(0, 2), cv::Vec4b(7, 7, 7, 255));
}

TEST(SgiImage, DamagedFilesAreRefusedWithTheReason)
{
    const auto decode = [](std::vector<uint8_t> b) { return [b] { decodeSgiImage(b, "t.rgb"); }; };
    expectThrowsWith(decode({1, 2, 3}), "t.rgb: shorter than the 512-byte SGI header");
    std::vector<uint8_t> h = sgiHeader(0, 2, 2, 3);
    h[0] = 0;
    expectThrowsWith(decode(h), "no magic number");
    h = sgiHeader(0, 2, 2, 3);
    h[3] = 2;
    expectThrowsWith(decode(h), "only 8-bit");
    expectThrowsWith(decode(sgiHeader(0, 0, 2, 3)), "outside 1..16384");
    expectThrowsWith(decode(sgiHeader(0, 2, 2, 5)), "5 channels");
    expectThrowsWith(decode(sgiHeader(1, 8192, 8192, 1)), "over the 16 M pixel limit");
    expectThrowsWith(decode(sgiHeader(2, 2, 2, 3)), "unknown storage 2");
    expectThrowsWith(decode(sgiHeader(0, 2, 2, 3)), "truncated");
    expectThrowsWith(decode(sgiHeader(1, 2, 2, 3)), "truncated inside the run-length offset tables");
    // A run-length row pointing outside the file, one that overflows its row, one that falls short.
    std::vector<uint8_t> r = sgiHeader(1, 2, 1, 1);
    r.resize(520);
    put32(r, 512, 9999);
    put32(r, 516, 4);
    expectThrowsWith(decode(r), "outside the file");
    put32(r, 512, 520);
    r.insert(r.end(), {0x05, 1, 0x00});
    put32(r, 516, 3);
    expectThrowsWith(decode(r), "longer than the image row");
    r[520] = 0x01;
    expectThrowsWith(decode(r), "decodes to 1 pixels instead of 2");
    r[520] = 0x82;  // two literal bytes, one left in the row's data
    put32(r, 516, 2);
    expectThrowsWith(decode(r), "literal run ends past");
    expectThrowsWith([] { readSgiImage("/nonexistent.rgb"); }, "cannot read");
}

TEST(StreetWorld, RoadCrossSectionsComeFromTheMainRoadStrips)
{
    // A straight road along world +x (AC3D: x east, y up, z south), 10 m wide, 3 cross-sections,
    // rising 1 m per 5 m, its left side (world +y) 0.5 m higher than its right.
    Ac3dModel m;
    m.materials.resize(1);
    Ac3dObject road;
    road.name = "TKMN12";
    for (float x : {0.f, 5.f, 10.f})
    {
        road.vertices.push_back(cv::Vec3f(x, 2.5f + x / 5, -5));  // world (x, 5, 2.5 + x/5)
        road.vertices.push_back(cv::Vec3f(x, 2 + x / 5, 5));  // world (x, -5, 2 + x/5)
    }
    Ac3dSurface s;
    s.kind = Ac3dSurface::TriangleStrip;
    s.refs = {0, 1, 2, 3, 4, 5};
    s.uv.resize(6);
    road.surfaces.push_back(s);
    Ac3dObject other = road;
    other.name = "TERR1";  // terrain: not road
    m.objects = {road, other};
    const std::vector<street::RoadSection> r = street::roadSections(m);
    ASSERT_EQ(r.size(), 3u);
    for (int i = 0; i < 3; ++i)
    {
        EXPECT_NEAR(cv::norm(r[size_t(i)].center - Vec3(5.0 * i, 0, 2.25 + i)), 0, 1e-6);
        EXPECT_NEAR(r[size_t(i)].width, std::sqrt(100.25), 1e-6);
        EXPECT_NEAR(r[size_t(i)].slope, std::atan(1.0 / 5), 1e-6);
        EXPECT_NEAR(r[size_t(i)].camber, std::atan(0.5 / 10), 1e-6);
        EXPECT_NEAR(cv::norm(r[size_t(i)].along - Vec3(1, 0, 0)), 0, 1e-9);
        EXPECT_NEAR(cv::norm(r[size_t(i)].across - Vec3(0, 1, 0)), 0, 1e-9);
    }
    // The track's lookup finds the nearest cross-section.
    street::Track t;
    t.road = r;
    for (size_t k = 0; k < r.size(); ++k)
        t.grid[{int(std::floor(r[k].center[0] / 20)), int(std::floor(r[k].center[1] / 20))}].push_back(
            int(k));
    EXPECT_EQ(t.nearestSection(Vec3(6, 3, 0)), 1);
    EXPECT_EQ(t.nearestSection(Vec3(60, -30, 0)), 2);
}

TEST(StreetWorld, MeshesAreZUpWithTheFirstTextureAndAlphaCutOut)
{
    Ac3dModel m = parseAc3d(kTinyAc3d);
    int asked = 0;
    std::string name;
    const auto mesh = street::meshFromAc3d(m, [&](const std::string& n) {
        ++asked;
        name = n;
        cv::Mat img(4, 4, CV_8UC4, cv::Scalar(50, 60, 70, 255));
        img.at<cv::Vec4b>(0, 0)[3] = 0;  // a cut-out pixel
        return img;
    });
    EXPECT_EQ(asked, 1);
    EXPECT_EQ(name, "road.rgb");
    EXPECT_EQ(mesh->triangles(), 3u);
    ASSERT_EQ(mesh->materials.size(), 1u);
    EXPECT_TRUE(mesh->materials[0].alphaTest);
    EXPECT_EQ(mesh->materials[0].texture, 0);
    // AC3D (10, 1, 1) (y up) -> world (10, -1, 1) (z up); v flipped for top-first images, u x texrep.
    EXPECT_FLOAT_EQ(mesh->bmin[1], -1.f);
    EXPECT_FLOAT_EQ(mesh->bmax[2], 2.f);
    EXPECT_FLOAT_EQ(mesh->vertices[7], 1.f);  // first vertex: uv (0, 0) -> (0, 1)
    EXPECT_FLOAT_EQ(mesh->vertices[8 + 6], 2.f);  // second: u 1 x texrep 2
}

TEST(StreetWorld, KittiCameraScalesToEachSize)
{
    const Intrinsics k = street::kittiCamera(640, 192);
    EXPECT_NEAR(k.fx, 721.5377 * 640 / 1242, 1e-9);
    EXPECT_NEAR(k.fy, 721.5377 * 192 / 375, 1e-9);
    EXPECT_NEAR(k.cx, (609.5593 + 0.5) * 640 / 1242 - 0.5, 1e-9);
    EXPECT_NEAR(k.cy, (172.854 + 0.5) * 192 / 375 - 0.5, 1e-9);
    const Intrinsics full = street::kittiCamera(1242, 375);
    EXPECT_DOUBLE_EQ(full.fx, 721.5377);
    EXPECT_DOUBLE_EQ(full.cy, 172.854);
}

TEST(StreetWorld, DepthIsWrittenInKittisCodeUpToTheRange)
{
    cv::Mat d = (cv::Mat_<float>(1, 6) << 0.f, 1.f, 12.3456f, 80.f, 80.01f, -1.f);
    const cv::Mat c = street::depthToKitti(d, 80);
    ASSERT_EQ(c.type(), CV_16U);
    EXPECT_EQ(c.at<uint16_t>(0, 0), 0);
    EXPECT_EQ(c.at<uint16_t>(0, 1), 256);
    EXPECT_EQ(c.at<uint16_t>(0, 2), 3160);  // 12.3456 x 256 = 3160.47
    EXPECT_EQ(c.at<uint16_t>(0, 3), 20480);
    EXPECT_EQ(c.at<uint16_t>(0, 4), 0);  // beyond the range: invalid, as KITTI's LiDAR
    EXPECT_EQ(c.at<uint16_t>(0, 5), 0);
    EXPECT_THROW(street::depthToKitti(d, 300), cv::Exception);  // past the 16-bit code
}

TEST(StreetWorld, TheLidarSamplesEveryBeamOnAFlatRoad)
{
    const Intrinsics K = street::kittiCamera(1242, 375);
    cv::Mat depth(K.height, K.width, CV_32F);
    for (int v = 0; v < K.height; ++v)  // flat ground 1.65 m below a level camera; sky above
        depth.row(v).setTo(v > K.cy + 1 ? float(K.fy * street::kCameraHeight / (v - K.cy)) : 0.f);
    const cv::Mat s = street::lidarSample(depth, K);
    // Beam e reaches the image's centre column at row cy + fy tan(-e); the sample is that pixel's depth.
    const std::vector<double> beams = street::lidarBeamElevations();
    ASSERT_EQ(beams.size(), 64u);
    EXPECT_DOUBLE_EQ(beams.front(), 2.0);
    EXPECT_DOUBLE_EQ(beams.back(), -24.33);
    const int cx = int(std::lround(K.cx));
    std::set<int> expectRows, rows;
    for (double e : beams)
    {
        const double row = K.cy + K.fy * std::tan(-e * CV_PI / 180);
        if (row > K.cy + 1 && row < K.height - 0.5)
            expectRows.insert(int(std::lround(row)));
    }
    for (int v = 0; v < K.height; ++v)
        for (int u = cx - 3; u <= cx + 3; ++u)
            if (s.at<float>(v, u) > 0)
            {
                rows.insert(v);
                EXPECT_EQ(s.at<float>(v, u), depth.at<float>(v, u));
            }
    EXPECT_EQ(rows, expectRows);
    EXPECT_LT(cv::countNonZero(s), 0.1 * double(s.total()));  // sparse, as a scan is
}

TEST(StreetWorld, ViewsNeedDepthTheRoadAndNoWallInFront)
{
    cv::Mat d(40, 90, CV_32F, cv::Scalar(12.f));
    EXPECT_TRUE(street::acceptStreetView(d, 80));
    d.rowRange(0, 20).setTo(0);  // sky over half the image: still fine
    EXPECT_TRUE(street::acceptStreetView(d, 80));
    cv::Mat far(40, 90, CV_32F, cv::Scalar(120.f));  // everything beyond the range
    EXPECT_FALSE(street::acceptStreetView(far, 80));
    cv::Mat wall(40, 90, CV_32F, cv::Scalar(1.f));
    EXPECT_FALSE(street::acceptStreetView(wall, 80));
    cv::Mat noRoad(40, 90, CV_32F, cv::Scalar(12.f));
    noRoad.rowRange(36, 40).setTo(0);
    EXPECT_FALSE(street::acceptStreetView(noRoad, 80));
}

// ---------------------------------------------------------------------------------------------
// End to end on the TORCS tracks.

namespace {

int runStreet(const std::string& args, std::string* err = nullptr)
{
    static int n = 0;
    const fs::path errPath =
        fs::temp_directory_path() /
        ("tstdepth_street_err_" + std::to_string(::getpid()) + "_" + std::to_string(n++));
    const std::string cmd =
        std::string(TSTDEPTH_SYNTH_BIN) + " --world=street " + args + " --quiet 2> " + errPath.string();
    const int st = std::system(cmd.c_str());
    if (err)
        *err = readFile(errPath);
    fs::remove(errPath);
    return WIFEXITED(st) ? WEXITSTATUS(st) : -1;
}

fs::path freshDir(const std::string& name)
{
    const fs::path p =
        fs::temp_directory_path() / ("tstdepth_street_test_" + std::to_string(::getpid())) / name;
    fs::remove_all(p);
    return p;
}

bool streetAssets()
{
    return fs::exists(fs::path(kTorcs) / "tracks" / "road" / "street-1" / "street-1.acc");
}

}  // namespace

TEST(StreetEndToEnd, KittiLikeFramesDeterministicWithRoadDepthAndLidar)
{
    if (!streetAssets())
        GTEST_SKIP() << "torcs-data not installed (scripts/install_deps.sh installs it)";
    const fs::path a = freshDir("a"), b = freshDir("b");
    const std::string args =
        " --count=3 --views-per-scene=2 --seed=5 --size=192x640 --lidar --threads=2 --track=street-1";
    std::string err;
    ASSERT_EQ(runStreet("--output=" + a.string() + args, &err), 0) << err;
    ASSERT_EQ(runStreet("--output=" + b.string() + args, &err), 0) << err;
    const Intrinsics K = street::kittiCamera(640, 192);
    std::ifstream lf(a / "list.txt");
    int frames = 0;
    for (std::string rgbRel, depthRel; lf >> rgbRel >> depthRel; ++frames)
    {
        const cv::Mat rgb = cv::imread((a / rgbRel).string(), cv::IMREAD_UNCHANGED);
        const cv::Mat d = cv::imread((a / depthRel).string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(rgb.size(), cv::Size(640, 192));
        ASSERT_EQ(d.type(), CV_16U);
        double mx = 0;
        cv::minMaxLoc(d, nullptr, &mx);
        EXPECT_LE(mx, 80.0 * 256);  // the 80 m range
        // Sky: the top rows are mostly without depth; the road below the camera has the depth of a
        // plane 1.65 m down (street-1 is flat; pitch and roll jitter of about a degree: 25 %).
        EXPECT_GT(cv::countNonZero(d.row(0) == 0), d.cols / 4) << rgbRel;
        const int v = d.rows - 3, u = int(std::lround(K.cx));
        const double expect = K.fy * street::kCameraHeight / (v - K.cy);
        EXPECT_NEAR(d.at<uint16_t>(v, u) / 256.0, expect, 0.25 * expect) << rgbRel;
        // The LiDAR-like depth: sparse, and where it has a value, the dense depth's.
        const std::string lidarRel = depthRel.substr(0, depthRel.find("sync_depth_")) + "lidar_depth_" +
                                     depthRel.substr(depthRel.find("sync_depth_") + 11);
        const cv::Mat l = cv::imread((a / lidarRel).string(), cv::IMREAD_UNCHANGED);
        ASSERT_EQ(l.size(), d.size()) << lidarRel;
        EXPECT_GT(cv::countNonZero(l), 500);
        EXPECT_LT(cv::countNonZero(l), 0.2 * double(l.total()));
        EXPECT_EQ(cv::countNonZero((l != d) & (l > 0)), 0);
        cv::Scalar mean, sd;
        cv::meanStdDev(rgb, mean, sd);
        EXPECT_GT(sd[1], 10.0) << "flat image " << rgbRel;
        const std::string stem = rgbRel.substr(rgbRel.find("rgb_") + 4, 5);
        const std::string meta =
            readFile(a / rgbRel.substr(0, rgbRel.find('/')) / ("meta_" + stem + ".json"));
        EXPECT_NE(meta.find("\"world\": \"street-v1\""), std::string::npos) << meta;
        EXPECT_NE(meta.find("\"track\""), std::string::npos);
        EXPECT_NE(meta.find("\"vehicles\""), std::string::npos);
    }
    EXPECT_EQ(frames, 3);
    EXPECT_NE(readFile(a / "info.json").find("\"depth_unit\": \"1/256 m\""), std::string::npos);
    std::ifstream ll(a / "list_lidar.txt");
    int lidarRows = 0;
    for (std::string x, y; ll >> x >> y; ++lidarRows)
        EXPECT_NE(y.find("lidar_depth_"), std::string::npos);
    EXPECT_EQ(lidarRows, 3);
    // The contact sheet keeps the frames' aspect: 2 pairs of 320x96 tiles per row, 2 rows for 3 frames.
    const cv::Mat sheet = contactSheet(a.string(), 12, 2);
    EXPECT_EQ(sheet.size(), cv::Size(4 * 320, 2 * 96));
    // The same seed writes the same bytes.
    for (auto& e : fs::recursive_directory_iterator(a))
        if (e.is_regular_file())
            EXPECT_EQ(readFile(e.path()), readFile(b / fs::relative(e.path(), a)))
                << fs::relative(e.path(), a);
}

TEST(StreetEndToEnd, BadOptionsGiveAClearMessage)
{
    const fs::path out = freshDir("bad");
    std::string err;
    EXPECT_EQ(runStreet("--output=" + out.string() + " --max-depth=300", &err), 1);
    EXPECT_NE(err.find("--max-depth must be in (0, 255]"), std::string::npos) << err;
    EXPECT_EQ(runStreet("--output=" + out.string() + " --kinect-noise", &err), 1);
    EXPECT_NE(err.find("--kinect-noise is for the indoor world"), std::string::npos) << err;
    EXPECT_EQ(runStreet("--output=" + out.string() + " --torcs-dir=/nonexistent", &err), 1);
    EXPECT_NE(err.find("install the Debian package torcs-data"), std::string::npos) << err;
    if (streetAssets())
    {
        EXPECT_EQ(runStreet("--output=" + out.string() + " --track=nowhere", &err), 1);
        EXPECT_NE(err.find("no road track 'nowhere'"), std::string::npos) << err;
        EXPECT_NE(err.find("street-1"), std::string::npos) << err;
    }
    const std::string cmd =
        std::string(TSTDEPTH_SYNTH_BIN) + " --world=moon --output=" + out.string() + " --quiet 2>/dev/null";
    const int st = std::system(cmd.c_str());
    EXPECT_EQ(WIFEXITED(st) ? WEXITSTATUS(st) : -1, 2);
}
