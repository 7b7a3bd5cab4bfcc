// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The asset library: furniture catalogs, Sweet Home 3D and photo textures, wallpaper photos and HDRI
// skies found in the Debian packages (doc/synthetic_data.md), loaded lazily and cached.
#include "synth.hpp"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <iostream>

namespace synth {

Library::Library(const AssetPaths& paths) : paths_(paths)
{
    for (const std::string& f : paths.furniture)
    {
        try
        {
            auto v = loadFurnitureCatalog(f);
            items.insert(items.end(), v.begin(), v.end());
        }
        catch (const std::exception& e)
        {
            std::cerr << "tstdepth_synth: skipping " << f << ": " << e.what() << "\n";
        }
    }
    byRole.assign(size_t(Role::Count), {});
    for (size_t i = 0; i < items.size(); ++i)
        byRole[size_t(items[i].role)].push_back(int(i));
    if (!paths.jar.empty())
    {
        for (const TextureItem& t : loadTextureCatalog(paths.jar))
        {
            // Outdoor textures (grass, pebbles, paving, hedges, rough stone) do not belong in NYU-like rooms.
            const std::string& n = t.name;
            if (n == "Grass" || n == "Pebbles" || n == "Paving stone" || n == "Box tree" || n == "Stone")
                continue;
            if (t.category == "Floor")
                floorTextures.push_back(t);
            else if (t.category == "Wall")
                wallTextures.push_back(t);
        }
    }
    if (!paths.photoTextures.empty())
        classifyPhotoTextures(zip(paths.photoTextures));
}

// ufoai-textures' interior building textures, by file name: carpets, floors, tiles and parquet for
// floors; wallpapers, plaster, wood panels, brick and concrete for walls; ceiling boards. Their
// normal/specular/gloss maps (_nm, _sm, _gm) and the sci-fi and outdoor folders are left out.
void Library::classifyPhotoTextures(const ZipArchive& pk3)
{
    const std::string folder = "textures/tex_buildings/";
    auto starts = [](const std::string& s, const char* p) { return s.compare(0, std::strlen(p), p) == 0; };
    for (const std::string& name : pk3.names())
    {
        if (name.compare(0, folder.size(), folder) != 0)
            continue;
        std::string base = name.substr(folder.size());
        if (base.find('/') != std::string::npos || base.size() < 5)
            continue;
        const std::string ext = base.substr(base.size() - 4);
        if (ext != ".jpg" && ext != ".png")
            continue;
        const std::string stem = base.substr(0, base.size() - 4);
        if (stem.size() > 3 && stem[stem.size() - 3] == '_' &&
            (stem.compare(stem.size() - 2, 2, "nm") == 0 || stem.compare(stem.size() - 2, 2, "sm") == 0 ||
             stem.compare(stem.size() - 2, 2, "gm") == 0))
            continue;
        TextureItem t;
        t.name = stem;
        t.image = name;
        t.archive = pk3.path();
        if (starts(stem, "carpet") || starts(stem, "floor0") || starts(stem, "floor_wood") ||
            starts(stem, "tile0"))
        {
            t.category = "Floor";
            t.width = t.height = starts(stem, "carpet") ? 1.0 : 1.2;
            photoFloors.push_back(t);
        }
        else if (starts(stem, "wallpaper") || starts(stem, "wall0") || starts(stem, "wall_wood") ||
                 starts(stem, "wall_brick") || starts(stem, "japwall") || starts(stem, "concrete0"))
        {
            t.category = "Wall";
            t.width = t.height = 1.5;
            photoWalls.push_back(t);
        }
        else if (starts(stem, "ceiling") || starts(stem, "woodceiling"))
        {
            t.category = "Ceiling";
            t.width = t.height = 1.5;
            photoCeilings.push_back(t);
        }
    }
}

cv::Mat Library::photo(int i)
{
    auto it = photos_.find(i);
    if (it != photos_.end())
        return it->second;
    cv::Mat img = cv::imread(paths_.photos[size_t(i)], cv::IMREAD_COLOR);
    if (!img.empty() && img.cols > 1024)
        cv::resize(img, img, cv::Size(1024, std::max(1, img.rows * 1024 / img.cols)), 0, 0, cv::INTER_AREA);
    photos_[i] = img;
    return img;
}

std::string Library::photoCredit(const std::string& path)
{
    const std::string file = std::filesystem::path(path).filename().string();
    if (path.find("/mate/") != std::string::npos)
        return "photo " + file + " (mate-backgrounds, GPL-2+)";
    return "photo " + file + " (lomiri-wallpapers, CC-BY-SA 4.0 / CC-BY 4.0; author in the file name)";
}

const ZipArchive& Library::zip(const std::string& path)
{
    auto it = zips_.find(path);
    if (it != zips_.end())
        return *it->second;
    auto z = std::make_unique<ZipArchive>(path);
    const ZipArchive& r = *z;
    zips_[path] = std::move(z);
    return r;
}

std::shared_ptr<Mesh> Library::mesh(int item)
{
    auto it = meshes_.find(item);
    if (it != meshes_.end())
        return it->second;
    std::shared_ptr<Mesh> m;
    try
    {
        const FurnitureItem& f = items[size_t(item)];
        m = loadFurnitureMesh(f, zip(f.archive));
    }
    catch (const std::exception& e)
    {
        std::cerr << "tstdepth_synth: cannot load " << items[size_t(item)].name << ": " << e.what() << "\n";
    }
    if (meshes_.size() > 600)
        meshes_.clear();  // bound memory; reload on demand
    meshes_[item] = m;
    return m;
}

cv::Mat Library::texture(const TextureItem& t)
{
    const std::string key = t.archive + ":" + t.image;
    auto it = textures_.find(key);
    if (it != textures_.end())
        return it->second;
    std::vector<uint8_t> bytes;
    cv::Mat img;
    if (zip(t.archive).read(t.image, bytes))
        img = cv::imdecode(bytes, cv::IMREAD_COLOR);
    textures_[key] = img;
    return img;
}

cv::Mat loadHdriRgb(const std::string& path, int maxWidth)
{
    cv::Mat img = cv::imread(path, cv::IMREAD_UNCHANGED);
    if (img.empty())
        return img;
    if (img.channels() == 4)
        cv::cvtColor(img, img, cv::COLOR_BGRA2RGB);
    else if (img.channels() == 3)
        cv::cvtColor(img, img, cv::COLOR_BGR2RGB);
    img.convertTo(img, CV_32FC3);
    if (maxWidth > 0 && img.cols > maxWidth)
        cv::resize(img, img, cv::Size(maxWidth, maxWidth / 2), 0, 0, cv::INTER_AREA);
    return img;
}

// Indoor rooms see the sky through windows only: 1024 px across the panorama is plenty.
cv::Mat Library::hdri(int i)
{
    auto it = hdris_.find(i);
    if (it != hdris_.end())
        return it->second;
    cv::Mat img = loadHdriRgb(paths_.hdris[size_t(i)], 1024);
    hdris_[i] = img;
    return img;
}

}  // namespace synth
