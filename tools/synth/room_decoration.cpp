// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// What makes a room lived in: clutter on furniture tops and the floor, piles of books, framed
// pictures (photos, HDRI crops, abstract prints), curtains and blinds at windows.
#include "room_builder.hpp"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

namespace synth { namespace room {

// NYU's rooms are cluttered: small objects on every table, counter, desk and shelf top, books in
// piles, things on the floor. Extra objects per furniture top and on the floor, by room type.
void Builder::clutter(const RoomType& type)
{
    const std::vector<Role> small = {Role::Small,       Role::Small, Role::Small,
                                     Role::Electronics, Role::Plant, Role::TableLamp};
    const size_t n0 = placed_.size();
    for (size_t i = 0; i < n0; ++i)
    {
        const FurnitureItem& f = lib_.items[size_t(placed_[i].item)];
        if (f.dropOnTop <= 0.2 || f.dropOnTop > 1.9)
            continue;
        onTop(int(i), small, int(rng_.uniform(0.0, 2.0 * type.clutterPerTop) + 0.5));
        if (rng_.chance(type.bookPileChance))
            bookStack(int(i));
    }
    floorClutter({Role::Box, Role::Small, Role::Toy, Role::Plant}, rng_.randint(type.floorItems + 1));
}

// A pile of 1-6 books (plain coloured boxes of book sizes) at a free spot on a furniture top.
void Builder::bookStack(int parent)
{
    const Placed p = placed_[size_t(parent)];
    const FurnitureItem& pf = lib_.items[size_t(p.item)];
    const double bw = rng_.uniform(0.14, 0.26), bd = rng_.uniform(0.18, 0.3);
    const double ax = pf.width / 2 - bd / 2 - 0.03, ay = pf.depth / 2 - bd / 2 - 0.03;
    if (ax < 0 || ay < 0)
        return;
    const double ox = rng_.uniform(-ax, ax), oy = rng_.uniform(-ay, ay), c = std::cos(p.yaw),
                 sn = std::sin(p.yaw);
    const double top = p.pos[2] + pf.dropOnTop, yaw = p.yaw + rng_.uniform(-0.5, 0.5);
    const Vec3 base(p.pos[0] + c * ox - sn * oy, p.pos[1] + sn * ox + c * oy, top);
    const int books = 1 + rng_.randint(6);
    Box2 all = footprint(base, yaw, bd, bd, top, 0.06 * books);  // a square around any of the books' turns
    for (const Box2& o : onTopBoxes_)
        if (o.overlaps(all, 0.01))
            return;
    onTopBoxes_.push_back(all);
    static const cv::Vec3d covers[] = {{40, 40, 150},   {140, 60, 30},  {30, 110, 40},  {200, 200, 200},
                                       {30, 30, 30},    {60, 160, 200}, {120, 40, 110}, {20, 90, 170},
                                       {170, 150, 120}, {60, 60, 90}};
    double z = top;
    for (int b = 0; b < books; ++b)
    {
        const double w = bw * rng_.uniform(0.85, 1.1), dd = bd * rng_.uniform(0.85, 1.05),
                     h = rng_.uniform(0.015, 0.055);
        Surface cover;
        cover.texture =
            paintTexture(covers[rng_.randint(10)] * rng_.uniform(0.7, 1.2), 0.04, 1.0, texSeed_++, 16);
        const Vec3 pos(base[0], base[1], z);
        addObject(boxMesh(cover, Vec3(-w / 2, -dd / 2, 0), Vec3(w / 2, dd / 2, h)),
                  placeMatrix(pos, yaw + rng_.uniform(-0.25, 0.25)), "books", pos, Vec3(w, dd, h), yaw);
        z += h;
    }
}

cv::Mat Builder::pictureImage()
{
    const int w = 256, h = 192;
    cv::Mat img;
    const double u = rng_.uniform();
    const int kind = u < 0.45 ? 1 : u < 0.7 ? 0 : 2;  // 0 HDRI crop, 1 wallpaper photo, 2 abstract print
    if (kind == 1 && lib_.photoCount() > 0)
    {  // a photograph: a random crop of a wallpaper photo
        const int pi = rng_.randint(int(lib_.photoCount()));
        cv::Mat ph = lib_.photo(pi);
        if (!ph.empty())
        {
            const double aspect = double(w) / h;
            int cw = int(ph.cols * rng_.uniform(0.4, 1.0)), ch = int(cw / aspect);
            if (ch > ph.rows)
            {
                ch = ph.rows;
                cw = int(ch * aspect);
            }
            const int x = rng_.randint(std::max(1, ph.cols - cw + 1)),
                      y = rng_.randint(std::max(1, ph.rows - ch + 1));
            cv::resize(ph(cv::Rect(x, y, cw, ch)), img, cv::Size(w, h), 0, 0, cv::INTER_AREA);
            sc_.assetCredits.push_back(Library::photoCredit(lib_.photoPath(pi)));
        }
    }
    if (kind == 0 && lib_.hdriCount() > 0)
    {  // a "photo": crop of a (CC0) HDRI panorama
        cv::Mat pano = lib_.hdri(rng_.randint(int(lib_.hdriCount())));
        if (!pano.empty())
        {
            int cw = int(pano.cols * rng_.uniform(0.12, 0.3)), ch = std::min(int(cw * 0.75), pano.rows / 3);
            int x = rng_.randint(std::max(1, pano.cols - cw)), y = int(pano.rows * rng_.uniform(0.28, 0.5));
            y = std::min(y, pano.rows - ch);
            cv::Mat crop;
            cv::resize(pano(cv::Rect(x, y, cw, ch)), crop, cv::Size(w, h), 0, 0, cv::INTER_AREA);
            cv::Scalar m = cv::mean(crop);
            double e = 0.45 / std::max(1e-4, (m[0] + m[1] + m[2]) / 3);
            crop.convertTo(crop, CV_32FC3, e);
            cv::min(crop, 1.0, crop);
            cv::pow(crop, 1.0 / 2.2, crop);
            crop.convertTo(img, CV_8UC3, 255.0);
            cv::cvtColor(img, img, cv::COLOR_RGB2BGR);
        }
    }
    if (img.empty())
    {  // abstract print
        cv::RNG r(rng_.next());
        img =
            cv::Mat(h, w, CV_8UC3, cv::Scalar(r.uniform(120, 250), r.uniform(120, 250), r.uniform(120, 250)));
        int n = 3 + r.uniform(0, 8);
        for (int i = 0; i < n; ++i)
        {
            cv::Scalar c(r.uniform(0, 255), r.uniform(0, 255), r.uniform(0, 255));
            cv::Point p(r.uniform(0, w), r.uniform(0, h));
            if (r.uniform(0, 2) == 0)
                cv::circle(img, p, r.uniform(8, 70), c, -1, cv::LINE_AA);
            else
                cv::rectangle(img, p, p + cv::Point(r.uniform(10, 120), r.uniform(10, 90)), c, -1,
                              cv::LINE_AA);
        }
        cv::GaussianBlur(img, img, cv::Size(0, 0), 1.2);
    }
    return img;
}

void Builder::decorate(const RoomType& type)
{
    // Framed pictures on free wall space (above low furniture).
    int nPic = rng_.randint(type.pictureDraws);
    for (int k = 0; k < nPic; ++k)
    {
        double pw = rng_.chance(0.2) ? rng_.uniform(1.0, 1.6) : rng_.uniform(0.3, 1.0),
               ph = pw * rng_.uniform(0.6, 1.1), depth = 0.025;
        for (int t = 0; t < 15; ++t)
        {
            int wi = rng_.randint(4);
            const WallDef& wd = walls_[size_t(wi)];
            if (wd.len < pw + 0.4)
                continue;
            double sPos = rng_.uniform(0.2 + pw / 2, wd.len - 0.2 - pw / 2);
            double zc = rng_.uniform(1.3, 1.75), z0 = zc - ph / 2;
            if (z0 + ph > H_ - 0.15)
                continue;
            double yaw = std::atan2(wd.n[0], -wd.n[1]);
            Vec3 pos = wd.start + wd.dir * sPos + wd.n * (depth / 2 + 0.003) + Vec3(0, 0, z0);
            Box2 b = footprint(pos, yaw, pw, depth, z0, ph);
            if (!freeAt(b, -1, 0.05))
                continue;
            bool clash = false;
            for (const Opening& o : openings_)
                clash = clash || (o.wall == wi && sPos + pw / 2 > o.s0 - 0.1 && sPos - pw / 2 < o.s1 + 0.1);
            if (clash)
                continue;
            reserved_.push_back(b);
            Surface frame;
            static const cv::Vec3d frames[] = {{30, 30, 30},
                                               {235, 235, 235},
                                               {40, 70, 110},
                                               {60, 110, 160},
                                               {170, 170, 170}};
            frame.texture = paintTexture(frames[rng_.randint(5)], 0.03, 1.0, rng_.next(), 16);
            auto m = boxMesh(frame, Vec3(-pw / 2, -depth / 2, 0), Vec3(pw / 2, depth / 2, ph));
            // The print, inset in the frame, 1 mm in front of its face (front = -y).
            const double border = std::min(pw, ph) * rng_.uniform(0.04, 0.15);
            Material pm;
            pm.texture = int(m->textures.size());
            pm.ns = 30;
            pm.ks = cv::Vec3f(0.08f, 0.08f, 0.08f);
            m->textures.push_back(pictureImage());
            m->materials.push_back(pm);
            uint32_t first = uint32_t(m->indices.size());
            const double y = -depth / 2 - 0.001;
            addQuad(*m, {-pw / 2 + border, y, border}, {pw / 2 - border, y, border},
                    {pw / 2 - border, y, ph - border}, {-pw / 2 + border, y, ph - border}, {0, -1, 0}, {0, 1},
                    {1, 1}, {1, 0}, {0, 0});
            m->groups.clear();
            m->groups.push_back({0, first, 0});
            m->groups.push_back({first, uint32_t(m->indices.size()) - first, 1});
            m->computeBounds();
            addObject(m, placeMatrix(pos, yaw), "picture", pos, Vec3(pw, depth, ph), yaw);
            break;
        }
    }
    // Curtains or blinds at windows.
    for (const Opening& o : openings_)
    {
        if (o.door || !rng_.chance(type.curtainChance))
            continue;
        int item = pickItem(Role::Curtain);
        if (item < 0)
            continue;
        const FurnitureItem& f = lib_.items[size_t(item)];
        const WallDef& wd = walls_[size_t(o.wall)];
        const double yaw = std::atan2(wd.n[0], -wd.n[1]);
        const bool blind = f.name.find("lind") != std::string::npos;
        std::vector<std::pair<double, double>> pieces;  // (s centre, width)
        double top = std::min(H_ - 0.03, o.z1 + 0.15), bottom;
        if (blind)
        {
            pieces.push_back({0.5 * (o.s0 + o.s1), o.s1 - o.s0 + 0.05});
            bottom = std::max(o.z0, top - rng_.uniform(0.3, 0.9) * (o.z1 - o.z0));
        }
        else
        {
            double cw = rng_.uniform(0.35, 0.7);
            pieces.push_back({o.s0 - cw / 2 + 0.12, cw});
            pieces.push_back({o.s1 + cw / 2 - 0.12, cw});
            bottom = rng_.chance(0.6) ? 0.01 : std::max(0.01, o.z0 - 0.15);
        }
        for (auto& pc : pieces)
        {
            const double dz = 0.06 + f.depth / 2;
            Vec3 pos = wd.start + wd.dir * pc.first + wd.n * dz + Vec3(0, 0, bottom);
            Box2 b = footprint(pos, yaw, pc.second, f.depth, bottom, top - bottom);
            if (!freeAt(b, -1, 0.0))
                continue;
            reserved_.push_back(b);
            std::shared_ptr<Mesh> mesh = lib_.mesh(item);
            if (!mesh)
                continue;
            addObject(mesh, placeMatrix(pos, yaw, pc.second / f.width, 1.0, (top - bottom) / f.height),
                      "curtain", pos, Vec3(pc.second, f.depth, top - bottom), yaw, item);
        }
    }
}

}  // namespace room
}  // namespace synth
