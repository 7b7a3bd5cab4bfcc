// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Mesh building blocks of the room grammar: procedural textures, T-junction-free grids, floors,
// walls with openings and reveals, boxes, and the plan-view boxes used for collision tests.
#pragma once

#include "synth.hpp"

#include <array>
#include <memory>
#include <vector>

namespace synth {

Mat4 placeMatrix(const Vec3& pos, double yaw, double sx = 1, double sy = 1, double sz = 1);
// Tileable noise texture around a BGR colour (paint, carpet, frames).
cv::Mat paintTexture(cv::Vec3d bgr, double amp, double blur, uint64_t seed, int size = 256);

struct Surface
{  // room surface material
    cv::Mat texture;
    double tw = 1, th = 1;  // metres per texture repeat
    cv::Vec3f kd{0.8f, 0.8f, 0.8f};
    std::string name;
};

std::shared_ptr<Mesh> makeMesh(const Surface& s);
void addQuad(Mesh& m, const Vec3& a, const Vec3& b, const Vec3& c, const Vec3& d, const Vec3& n,
             const cv::Vec2d& ta, const cv::Vec2d& tb, const cv::Vec2d& tc, const cv::Vec2d& td);
void finish(Mesh& m);
// Sorted breakpoints 0..len every `step`, plus extra cuts inside (0, len).
std::vector<double> breaks(double len, double step, const std::vector<double>& extra = {});

// T-junction-free grid over origin + a*U + b*V (a in us, b in vs). Small cells also keep near-plane
// clipping local: clipped huge triangles crack on llvmpipe.
template <class Skip, class UV>
void addGrid(Mesh& m, const Vec3& origin, const Vec3& U, const Vec3& V, const std::vector<double>& us,
             const std::vector<double>& vs, const Vec3& n, Skip skip, UV uv)
{
    const uint32_t base = uint32_t(m.vertices.size() / 8), nu = uint32_t(us.size());
    for (double b : vs)
        for (double a : us)
        {
            cv::Vec2d t = uv(a, b);
            m.addVertex(origin + U * a + V * b, n, t[0], t[1]);
        }
    for (size_t j = 0; j + 1 < vs.size(); ++j)
        for (size_t i = 0; i + 1 < us.size(); ++i)
        {
            if (skip(0.5 * (us[i] + us[i + 1]), 0.5 * (vs[j] + vs[j + 1])))
                continue;
            uint32_t a = base + uint32_t(j) * nu + uint32_t(i), b = a + 1, c = a + nu + 1, d = a + nu;
            m.indices.insert(m.indices.end(), {a, b, c, a, c, d});
        }
}

const double kCell = 0.25;
const double kSeam = 0.01;  // surfaces overlap at the room's corners so no ray slips through a seam

// Horizontal plane over [x0, x0 + W] x [y0, y0 + L] at height z, facing up or down.
std::shared_ptr<Mesh> planeMesh(const Surface& s, double W, double L, double z, bool up, double x0 = 0,
                                double y0 = 0);

// A wall face: from `start` along `dir` for `len` metres, `n` its normal into the space it bounds.
struct WallDef
{
    Vec3 start, dir, n;
    double len;
};
// A rectangular hole in wall `wall`: [s0, s1] along it, [z0, z1] in height.
// `door`: it reaches the floor and keeps furniture away; `space`: index of the Scene::Space behind
// it (-1: a door leaf or a window closes it).
struct Opening
{
    int wall;
    double s0, s1, z0, z1;
    bool door;
    int space = -1;
};

// The four walls of the box [x0, x0 + W] x [y0, y0 + L], normals inwards: y = y0, x = x0 + W, y = y0 + L, x = x0.
std::array<WallDef, 4> wallDefs(double W, double L, double x0 = 0, double y0 = 0);
// Wall face with rectangular holes, plus reveals of thickness t (all on one shared grid; t <= 0: no reveals).
std::shared_ptr<Mesh> wallMesh(const Surface& s, const WallDef& w, double H, const std::vector<Opening>& ops,
                               double t);
std::shared_ptr<Mesh> boxMesh(const Surface& s, const Vec3& lo, const Vec3& hi);

// 2D footprint with a vertical extent, for collision tests.
struct Box2
{
    double x0, y0, x1, y1, z0, z1;
    bool overlaps(const Box2& o, double margin = 0) const
    {
        return x0 < o.x1 + margin && o.x0 < x1 + margin && y0 < o.y1 + margin && o.y0 < y1 + margin &&
               z0 < o.z1 && o.z0 < z1;
    }
};

Box2 footprint(const Vec3& c, double yaw, double w, double d, double z0, double h);

}  // namespace synth
