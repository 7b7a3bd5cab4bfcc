// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The room's lights: ceiling lamps, a light in each space beyond an opening, daylight at a window,
// colour temperatures, ambient light; with appearance 3, the light the room reflects onto itself;
// with appearance 4, lamps of uneven brightness.
#include "room_builder.hpp"

#include <algorithm>
#include <cmath>

namespace synth { namespace room {

// Linear-RGB colour of a light of colour temperature `kelvin` (2700-6500 K), normalised to a red of 1:
// the blackbody colours of the usual 8-bit sRGB table (2700 K: 255,169,87 ... 6500 K: 255,249,253),
// linearised and interpolated.
cv::Vec3f kelvinColor(double kelvin)
{
    static const double K[] = {2700, 3000, 3500, 4000, 5000, 6500};
    static const double G[] = {169, 180, 196, 209, 228, 249}, B[] = {87, 107, 137, 163, 206, 253};
    kelvin = std::clamp(kelvin, K[0], K[5]);
    int i = 0;
    while (i < 4 && kelvin > K[i + 1])
        ++i;
    const double t = (kelvin - K[i]) / (K[i + 1] - K[i]);
    return cv::Vec3f(1.f, float(linearFromSrgb8(G[i] + t * (G[i + 1] - G[i]))),
                     float(linearFromSrgb8(B[i] + t * (B[i + 1] - B[i]))));
}

void Builder::lights()
{
    // Ceiling lamps along the room's long side, a light in each space behind an opening, daylight
    // at a window; at most kMaxLights in all. Colour temperatures vary by lamp (2700-4500 K).
    const double area = W_ * L_;
    bool window = false;
    for (const Opening& o : openings_)
        window = window || !o.door;
    int nCeil = area > 40 ? 2 + (rng_.chance(0.4) ? 1 : 0) : (area > 16 && rng_.chance(0.5)) ? 2 : 1;
    nCeil = std::max(1, std::min(nCeil, kMaxLights - int(spaces_.size()) - (window ? 1 : 0)));
    const double lampKelvin = rng_.uniform(2700, 4500);
    const bool alongX = W_ > L_;
    for (int i = 0; i < nCeil; ++i)
    {
        const double f = (i + 0.5) / nCeil;
        Vec3 pos(alongX ? W_ * f : W_ / 2, alongX ? L_ / 2 : L_ * f, 0);
        pos[0] += rng_.uniform(-0.3, 0.3);
        pos[1] += rng_.uniform(-0.3, 0.3);
        int item = rng_.chance(0.85) ? pickItem(Role::CeilingLamp, 1.2, 1.2, std::min(0.9, H_ - 1.9)) : -1;
        double bottom = H_ - 0.05;
        if (item >= 0)
        {
            const FurnitureItem& fi = lib_.items[size_t(item)];
            bottom = H_ - fi.height;
            const Vec3 p(pos[0], pos[1], bottom);
            // yaw 0 in the metadata: a ceiling lamp's turn is only its look
            Instance& lamp = addObject(lib_.mesh(item), placeMatrix(p, rng_.uniform(0, CV_PI)),
                                       "ceiling_lamp", p, Vec3(fi.width, fi.depth, fi.height), 0.0, item);
            lamp.castShadow = false;
        }
        Light L;
        L.position = Vec3(pos[0], pos[1], std::max(1.7, bottom - 0.08));
        L.color = kelvinColor(lampKelvin + rng_.uniform(-200, 200));
        L.intensity = float(rng_.uniform(5.0, 9.0) * std::sqrt(std::max(1.0, area / 16.0)) / nCeil);
        sc_.lights.push_back(L);
    }
    for (const SpacePlan& sp : spaces_)
    {
        if (int(sc_.lights.size()) >= kMaxLights - (window ? 1 : 0))
            break;
        Light L;
        L.position = Vec3(sp.x0 + sp.W / 2, sp.y0 + sp.L / 2, H_ - 0.1);
        L.color = kelvinColor(rng_.uniform(2700, 5000));
        L.intensity = float(rng_.uniform(2.0, 7.0));
        sc_.lights.push_back(L);
    }
    // Daylight through a window, if any: a cool light just inside the opening.
    for (const Opening& o : openings_)
    {
        if (o.door || int(sc_.lights.size()) >= kMaxLights)
            continue;
        const WallDef& wd = walls_[size_t(o.wall)];
        Light L;
        L.position =
            wd.start + wd.dir * (0.5 * (o.s0 + o.s1)) + wd.n * 0.25 + Vec3(0, 0, 0.5 * (o.z0 + o.z1) + 0.2);
        L.color = kelvinColor(rng_.uniform(5500, 6500));
        L.color[2] *= 1.05f;
        L.intensity = float(rng_.uniform(2.0, 7.0));
        sc_.lights.push_back(L);
        break;
    }
    double amb = rng_.uniform(0.12, 0.35);
    sc_.ambientSky = cv::Vec3f(float(amb * 1.0), float(amb * 1.0), float(amb * 1.05));
    sc_.ambientGround = cv::Vec3f(float(amb * 0.55), float(amb * 0.5), float(amb * 0.45));
}

// A closed room is an integrating sphere: the flux F that its lamps emit reaches every surface,
// after the first bounce, as a nearly uniform irradiance E = F r / (A (1 - r)) (A: the room's
// surface, r: its mean reflectance, per colour channel). In rooms with light walls this is about as
// much as the lamps' direct light, which is why real ceilings, corners and far walls are not dark;
// appearance 2's ambient (0.12-0.35) is a fraction of it (E is 0.7-1.4 in validation seed 900001's
// room), so its images darken with the distance from the lamp. Openings let part of the light out and
// furniture is darker than the shell: r is lowered by a random 55-90 %. Only the lights inside the
// room count (the spaces beyond openings have their own). Upward-facing surfaces see the ceiling
// and walls, downward-facing ones the floor: the shader's sky / ground split.
// (addBounceLight: the sphere for given reflectances; bounceAmbient: the room's, with its draw.)
void addBounceLight(Scene& s, const cv::Vec3d& shellReflectance, const cv::Vec3d& floorReflectance,
                    double kept)
{
    cv::Vec3d flux(0, 0, 0);
    for (const Light& L : s.lights)
    {
        const Vec3& p = L.position;
        if (p[0] < -0.1 || p[1] < -0.1 || p[0] > s.roomW + 0.1 || p[1] > s.roomL + 0.1)
            continue;
        for (int c = 0; c < 3; ++c)
            flux[c] += 4 * CV_PI * double(L.intensity) * double(L.color[c]);
    }
    const double area = 2 * s.roomW * s.roomL + 2 * (s.roomW + s.roomL) * s.roomH;
    for (int c = 0; c < 3; ++c)
    {
        const double r = std::min(0.8, shellReflectance[c] * kept);
        const double e = flux[c] * r / (area * (1 - r));
        const double floorShare =
            std::clamp(floorReflectance[c] / std::max(shellReflectance[c], 1e-3), 0.4, 1.0);
        s.ambientSky[c] += float(e);
        s.ambientGround[c] += float(e * floorShare);
    }
}

// Appearance 4 widens the share of the reflectance kept to 30-90 %: rooms with dark furniture and
// wide openings, whose far corners stay darker.
void Builder::bounceAmbient()
{
    addBounceLight(sc_, shellReflectance_, floorReflectance_,
                   look_.uniform(appearance_ >= 4 ? 0.3 : 0.55, 0.9));
}

// Real rooms are rarely lit evenly: one lamp is brighter than another, the daylight at a window
// ranges from dusk to sun, a space beyond a door is darker or brighter than the room. Appearance 4
// scales every light by exp(0.5 N(0, 1)) (0.37-2.7x within two deviations), drawn from the look's
// stream, before the bounce light sums them.
void Builder::unevenLamps()
{
    for (Light& L : sc_.lights)
        L.intensity = float(double(L.intensity) * std::exp(0.5 * look_.normal()));
}

}  // namespace room
}  // namespace synth
