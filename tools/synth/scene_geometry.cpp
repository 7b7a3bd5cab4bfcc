// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Mesh building blocks of the room grammar (see scene_geometry.hpp).
#include "scene_geometry.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace synth {

Mat4 placeMatrix(const Vec3& pos, double yaw, double sx, double sy, double sz)
{
    double c = std::cos(yaw), s = std::sin(yaw);
    return Mat4(c * sx, -s * sy, 0, pos[0], s * sx, c * sy, 0, pos[1], 0, 0, sz, pos[2], 0, 0, 0, 1);
}

cv::Mat paintTexture(cv::Vec3d bgr, double amp, double blur, uint64_t seed, int size)
{
    cv::RNG rng(seed);
    cv::Mat n(size, size, CV_32F);
    rng.fill(n, cv::RNG::NORMAL, 0.0, 1.0);
    if (blur > 0)
    {  // tileable: blur a 3x3 tiling and keep the centre
        cv::Mat big;
        cv::repeat(n, 3, 3, big);
        cv::GaussianBlur(big, big, cv::Size(0, 0), blur, blur);
        big(cv::Rect(size, size, size, size)).copyTo(n);
    }
    cv::Scalar m, sd;
    cv::meanStdDev(n, m, sd);
    n = (n - m[0]) / std::max(sd[0], 1e-6);
    cv::Mat fine(size, size, CV_32F);
    rng.fill(fine, cv::RNG::NORMAL, 0.0, 1.0);
    n = n * amp + fine * (amp * 0.35);
    cv::Mat out(size, size, CV_8UC3);
    for (int y = 0; y < size; ++y)
        for (int x = 0; x < size; ++x)
        {
            double f = 1.0 + n.at<float>(y, x);
            out.at<cv::Vec3b>(y, x) =
                cv::Vec3b(cv::saturate_cast<uchar>(bgr[0] * f), cv::saturate_cast<uchar>(bgr[1] * f),
                          cv::saturate_cast<uchar>(bgr[2] * f));
        }
    return out;
}


std::shared_ptr<Mesh> makeMesh(const Surface& s)
{
    auto m = std::make_shared<Mesh>();
    Material mat;
    mat.kd = s.kd;
    mat.ns = 8;
    mat.ks = cv::Vec3f(0.03f, 0.03f, 0.03f);
    if (!s.texture.empty())
    {
        mat.texture = 0;
        m->textures.push_back(s.texture);
    }
    m->materials.push_back(mat);
    return m;
}

void addQuad(Mesh& m, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& n,
             const cv::Vec2d& ta, const cv::Vec2d& tb, const cv::Vec2d& tc, const cv::Vec2d& td)
{
    uint32_t base = uint32_t(m.vertices.size() / 8);
    m.addVertex(a, n, ta[0], ta[1]);
    m.addVertex(b, n, tb[0], tb[1]);
    m.addVertex(c, n, tc[0], tc[1]);
    m.addVertex(d, n, td[0], td[1]);
    m.indices.insert(m.indices.end(), {base, base + 1, base + 2, base, base + 2, base + 3});
}

void finish(Mesh& m)
{
    m.groups.clear();
    if (!m.indices.empty())
        m.groups.push_back({0, uint32_t(m.indices.size()), 0});
    m.computeBounds();
}

// Sorted breakpoints 0..len every `step`, plus extra cuts inside (0, len).
std::vector<double> breaks(double len, double step, const std::vector<double>& extra)
{
    std::vector<double> v;
    int n = std::max(1, int(std::ceil(len / step - 1e-9)));
    for (int i = 0; i <= n; ++i)
        v.push_back(len * i / n);
    for (double e : extra)
        if (e > 1e-6 && e < len - 1e-6)
            v.push_back(e);
    std::sort(v.begin(), v.end());
    v.erase(std::unique(v.begin(), v.end(), [](double a, double b) { return std::abs(a - b) < 1e-7; }),
            v.end());
    return v;
}

static std::vector<double> seamBreaks(double len)
{
    std::vector<double> v = breaks(len, kCell);
    v.insert(v.begin(), -kSeam);
    v.push_back(len + kSeam);
    return v;
}

std::shared_ptr<Mesh> planeMesh(const Surface& s, double W, double L, double z, bool up, double x0, double y0)
{
    auto m = makeMesh(s);
    addGrid(
        *m, Vec3(x0, y0, z), Vec3(1, 0, 0), Vec3(0, 1, 0), seamBreaks(W), seamBreaks(L),
        Vec3(0, 0, up ? 1 : -1), [](double, double) { return false; },
        [&](double a, double b) { return cv::Vec2d(a / s.tw, (L - b) / s.th); });
    finish(*m);
    return m;
}


std::array<WallDef, 4> wallDefs(double W, double L, double x0, double y0)
{
    const double x1 = x0 + W, y1 = y0 + L;
    return {WallDef{{x0, y0, 0}, {1, 0, 0}, {0, 1, 0}, W}, WallDef{{x1, y0, 0}, {0, 1, 0}, {-1, 0, 0}, L},
            WallDef{{x1, y1, 0}, {-1, 0, 0}, {0, -1, 0}, W}, WallDef{{x0, y1, 0}, {0, -1, 0}, {1, 0, 0}, L}};
}

// Wall face with rectangular holes, plus reveals of thickness t (all on one shared grid).
std::shared_ptr<Mesh> wallMesh(const Surface& s, const WallDef& w, double H, const std::vector<Opening>& ops,
                               double t)
{
    auto m = makeMesh(s);
    std::vector<double> sx, zx;
    for (const Opening& o : ops)
    {
        sx.push_back(o.s0);
        sx.push_back(o.s1);
        zx.push_back(o.z0);
        zx.push_back(o.z1);
    }
    std::vector<double> us = breaks(w.len, kCell, sx), vs = breaks(H, kCell, zx);
    us.insert(us.begin(), -kSeam);
    us.push_back(w.len + kSeam);
    vs.insert(vs.begin(), -kSeam);
    vs.push_back(H + kSeam);
    auto inside = [&](double a, double b) {
        for (const Opening& o : ops)
            if (a > o.s0 && a < o.s1 && b > o.z0 && b < o.z1)
                return true;
        return false;
    };
    addGrid(*m, w.start, w.dir, Vec3(0, 0, 1), us, vs, w.n, inside,
            [&](double a, double b) { return cv::Vec2d(a / s.tw, (H - b) / s.th); });
    auto sub = [](const std::vector<double>& v, double lo, double hi) {
        std::vector<double> r;
        for (double x : v)
            if (x >= lo - 1e-7 && x <= hi + 1e-7)
                r.push_back(x);
        return r;
    };
    const std::vector<double> ts = {0.0, t};
    const auto never = [](double, double) { return false; };
    for (const Opening& o : ops)
    {
        if (t <= 0)
            break;
        const std::vector<double> oz = sub(vs, o.z0, o.z1), os = sub(us, o.s0, o.s1);
        const Vec3 out = -w.n;
        auto uvS = [&](double a, double b) { return cv::Vec2d(a / s.tw, b / s.th); };
        addGrid(*m, w.start + w.dir * o.s0, out, Vec3(0, 0, 1), ts, oz, w.dir, never, uvS);
        addGrid(*m, w.start + w.dir * o.s1, out, Vec3(0, 0, 1), ts, oz, -w.dir, never, uvS);
        addGrid(*m, w.start + Vec3(0, 0, o.z1), w.dir, out, os, ts, Vec3(0, 0, -1), never, uvS);
        addGrid(*m, w.start + Vec3(0, 0, o.z0), w.dir, out, os, ts, Vec3(0, 0, 1), never, uvS);
    }
    finish(*m);
    return m;
}

std::shared_ptr<Mesh> boxMesh(const Surface& s, const Vec3& lo, const Vec3& hi)
{
    auto m = makeMesh(s);
    const Vec3 c[8] = {{lo[0], lo[1], lo[2]}, {hi[0], lo[1], lo[2]}, {hi[0], hi[1], lo[2]},
                       {lo[0], hi[1], lo[2]}, {lo[0], lo[1], hi[2]}, {hi[0], lo[1], hi[2]},
                       {hi[0], hi[1], hi[2]}, {lo[0], hi[1], hi[2]}};
    const cv::Vec2d a(0, 0), b(1, 0), d(1, 1), e(0, 1);
    addQuad(*m, c[0], c[1], c[5], c[4], {0, -1, 0}, a, b, d, e);
    addQuad(*m, c[1], c[2], c[6], c[5], {1, 0, 0}, a, b, d, e);
    addQuad(*m, c[2], c[3], c[7], c[6], {0, 1, 0}, a, b, d, e);
    addQuad(*m, c[3], c[0], c[4], c[7], {-1, 0, 0}, a, b, d, e);
    addQuad(*m, c[4], c[5], c[6], c[7], {0, 0, 1}, a, b, d, e);
    addQuad(*m, c[0], c[3], c[2], c[1], {0, 0, -1}, a, b, d, e);
    finish(*m);
    return m;
}


Box2 footprint(const Vec3& c, double yaw, double w, double d, double z0, double h)
{
    double cs = std::abs(std::cos(yaw)), sn = std::abs(std::sin(yaw));
    double ex = 0.5 * (w * cs + d * sn), ey = 0.5 * (w * sn + d * cs);
    return {c[0] - ex, c[1] - ey, c[0] + ex, c[1] + ey, z0, z0 + h};
}

}  // namespace synth
