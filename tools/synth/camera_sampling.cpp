// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Camera poses: the look-at matrix, and NYU-like hand-held poses sampled inside a built room.
#include "synth.hpp"

#include <algorithm>
#include <cmath>

namespace synth {

Mat4 cameraPose(const Vec3& p, double yaw, double pitch, double roll)
{
    Vec3 f(std::cos(pitch) * std::cos(yaw), std::cos(pitch) * std::sin(yaw), std::sin(pitch));
    Vec3 x = f.cross(Vec3(0, 0, 1));
    x /= cv::norm(x);
    Vec3 y = f.cross(x);
    double c = std::cos(roll), s = std::sin(roll);
    Vec3 xr = x * c + y * s, yr = -x * s + y * c;
    return Mat4(xr[0], yr[0], f[0], p[0], xr[1], yr[1], f[1], p[1], xr[2], yr[2], f[2], p[2], 0, 0, 0, 1);
}

// NYU's hand-held Kinect: 0.9-1.8 m high, pitch -35..+10 degrees, roll within +-5 degrees. 60 %
// of the poses stand near a wall looking across the room (as a person filming a room does); half of
// the poses in a room with a space beyond an opening look into that space.
Mat4 sampleCameraPose(const Scene& s, Rng& rng)
{
    const double maxPitch = 10.0 * CV_PI / 180, minPitch = -35.0 * CV_PI / 180, maxRoll = 5.0 * CV_PI / 180;
    for (int t = 0; t < 100; ++t)
    {
        const double m = 0.35;
        Vec3 p(rng.uniform(m, s.roomW - m), rng.uniform(m, s.roomL - m), rng.uniform(0.9, 1.8));
        Vec3 target(rng.uniform(0.2, s.roomW - 0.2), rng.uniform(0.2, s.roomL - 0.2), rng.uniform(0.2, 1.1));
        if (rng.chance(0.6))
        {  // near one wall, looking at the far half of the room
            const int w = rng.randint(4);
            const double d = rng.uniform(m, std::min(1.2, 0.5 * std::min(s.roomW, s.roomL)));
            const double fx = rng.uniform(0.5, 1.0) * s.roomW - 0.2,
                         fy = rng.uniform(0.5, 1.0) * s.roomL - 0.2;
            if (w == 0)
            {
                p[1] = d;
                target[1] = fy;
            }
            else if (w == 1)
            {
                p[0] = s.roomW - d;
                target[0] = s.roomW - fx;
            }
            else if (w == 2)
            {
                p[1] = s.roomL - d;
                target[1] = s.roomL - fy;
            }
            else
            {
                p[0] = d;
                target[0] = fx;
            }
        }
        bool inside = false;
        for (const Instance& in : s.instances)
        {
            if (in.item < 0 || in.label == "rug" || in.label == "door" || in.label == "window")
                continue;
            double r = 0.5 * std::max(in.size[0], in.size[1]) + 0.25;
            if (std::abs(p[0] - in.center[0]) < r && std::abs(p[1] - in.center[1]) < r &&
                in.center[2] < p[2] + 0.3 && in.center[2] + in.size[2] > p[2] - 1.2)
                inside = true;
        }
        if (inside)
            continue;
        if (!s.spaces.empty() && rng.chance(0.5))
        {  // through an opening, at a point inside the space
            const Scene::Space& sp = s.spaces[size_t(rng.randint(int(s.spaces.size())))];
            target = Vec3(sp.plan.x + sp.plan.width * rng.uniform(0.25, 0.75),
                          sp.plan.y + sp.plan.height * rng.uniform(0.25, 0.75), rng.uniform(0.4, 1.4));
        }
        Vec3 d = target - p;
        double horiz = std::hypot(d[0], d[1]);
        if (horiz < 1.5)
            continue;
        double yaw = std::atan2(d[1], d[0]) + rng.uniform(-0.15, 0.15);
        double pitch = std::atan2(d[2], horiz) + rng.uniform(-0.12, 0.12);
        pitch = std::clamp(pitch, minPitch, maxPitch);
        double roll = std::clamp(rng.normal() * 0.035, -maxRoll, maxRoll);
        return cameraPose(p, yaw, pitch, roll);
    }
    return cameraPose(Vec3(0.4, 0.4, 1.3), std::atan2(s.roomL, s.roomW), -0.2, 0);
}


}  // namespace synth
