// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Sweet Home 3D catalogs: Java .properties parsing, zip access, furniture classification.
#include "synth.hpp"

#include <zip.h>

#include <algorithm>
#include <cctype>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace synth {

uint64_t hashCombine(uint64_t a, uint64_t b)
{
    Rng r(a ^ (b * 0xD6E8FEB86659FD93ull + 0x632BE59BD9B4E019ull));
    return r.next();
}

Intrinsics Intrinsics::scaled(int w, int h) const
{
    Intrinsics k = *this;
    double sx = double(w) / width, sy = double(h) / height;
    k.width = w;
    k.height = h;
    k.fx = fx * sx;
    k.fy = fy * sy;
    k.cx = (cx + 0.5) * sx - 0.5;
    k.cy = (cy + 0.5) * sy - 0.5;
    return k;
}

// ---------------------------------------------------------------------------------------------
static void appendUtf8(std::string& s, uint32_t cp)
{
    if (cp < 0x80)
        s += char(cp);
    else if (cp < 0x800)
    {
        s += char(0xC0 | (cp >> 6));
        s += char(0x80 | (cp & 0x3F));
    }
    else if (cp < 0x10000)
    {
        s += char(0xE0 | (cp >> 12));
        s += char(0x80 | ((cp >> 6) & 0x3F));
        s += char(0x80 | (cp & 0x3F));
    }
    else
    {
        s += char(0xF0 | (cp >> 18));
        s += char(0x80 | ((cp >> 12) & 0x3F));
        s += char(0x80 | ((cp >> 6) & 0x3F));
        s += char(0x80 | (cp & 0x3F));
    }
}

std::map<std::string, std::string> parseJavaProperties(const std::string& text)
{
    // Logical lines: join physical lines ending with an odd number of backslashes.
    std::map<std::string, std::string> out;
    std::vector<std::string> logical;
    {
        std::string cur;
        bool cont = false;
        size_t i = 0, n = text.size();
        while (i <= n)
        {
            size_t e = text.find_first_of("\r\n", i);
            if (e == std::string::npos)
                e = n;
            std::string line = text.substr(i, e - i);
            i = e + 1;
            if (e < n && text[e] == '\r' && e + 1 < n && text[e + 1] == '\n')
                ++i;
            size_t b = 0;
            if (cont)
                while (b < line.size() && (line[b] == ' ' || line[b] == '\t' || line[b] == '\f'))
                    ++b;
            line = line.substr(b);
            size_t bs = 0;
            while (bs < line.size() && line[line.size() - 1 - bs] == '\\')
                ++bs;
            bool more = (bs % 2) == 1;
            if (more)
                line.pop_back();
            cur += line;
            cont = more;
            if (!more)
            {
                logical.push_back(cur);
                cur.clear();
            }
            if (e >= n)
                break;
        }
        if (!cur.empty())
            logical.push_back(cur);
    }
    auto unescape = [](const std::string& s) {
        std::string r;
        for (size_t i = 0; i < s.size(); ++i)
        {
            unsigned char c = (unsigned char)s[i];
            if (c == '\\' && i + 1 < s.size())
            {
                char d = s[++i];
                if (d == 'u' && i + 4 < s.size())
                {
                    uint32_t cp = uint32_t(std::strtoul(s.substr(i + 1, 4).c_str(), nullptr, 16));
                    i += 4;
                    if (cp >= 0xD800 && cp < 0xDC00 && i + 6 < s.size() && s.compare(i + 1, 2, "\\u") == 0)
                    {
                        uint32_t lo = uint32_t(std::strtoul(s.substr(i + 3, 4).c_str(), nullptr, 16));
                        if (lo >= 0xDC00 && lo < 0xE000)
                        {
                            cp = 0x10000 + ((cp - 0xD800) << 10) + (lo - 0xDC00);
                            i += 6;
                        }
                    }
                    appendUtf8(r, cp);
                }
                else if (d == 't')
                    r += '\t';
                else if (d == 'n')
                    r += '\n';
                else if (d == 'r')
                    r += '\r';
                else if (d == 'f')
                    r += '\f';
                else
                    appendUtf8(r, (unsigned char)d);
            }
            else
            {
                appendUtf8(r, c);  // Latin-1 byte -> code point
            }
        }
        return r;
    };
    for (const std::string& l : logical)
    {
        size_t b = 0;
        while (b < l.size() && (l[b] == ' ' || l[b] == '\t' || l[b] == '\f'))
            ++b;
        if (b >= l.size() || l[b] == '#' || l[b] == '!')
            continue;
        size_t k = b;
        while (k < l.size())
        {
            char c = l[k];
            if (c == '\\')
            {
                k += 2;
                continue;
            }
            if (c == '=' || c == ':' || c == ' ' || c == '\t' || c == '\f')
                break;
            ++k;
        }
        std::string key = l.substr(b, std::min(k, l.size()) - b);
        size_t v = k;
        while (v < l.size() && (l[v] == ' ' || l[v] == '\t' || l[v] == '\f'))
            ++v;
        if (v < l.size() && (l[v] == '=' || l[v] == ':'))
            ++v;
        while (v < l.size() && (l[v] == ' ' || l[v] == '\t' || l[v] == '\f'))
            ++v;
        out[unescape(key)] = unescape(v < l.size() ? l.substr(v) : std::string());
    }
    return out;
}

// ---------------------------------------------------------------------------------------------
static std::string lowerStr(std::string s)
{
    for (char& c : s)
        c = char(std::tolower((unsigned char)c));
    return s;
}

ZipArchive::ZipArchive(const std::string& path) : path_(path)
{
    int err = 0;
    zip_t* z = zip_open(path.c_str(), ZIP_RDONLY, &err);
    if (!z)
        return;
    za_ = z;
    zip_int64_t n = zip_get_num_entries(z, 0);
    for (zip_int64_t i = 0; i < n; ++i)
    {
        const char* nm = zip_get_name(z, zip_uint64_t(i), 0);
        if (!nm)
            continue;
        names_.emplace_back(nm);
        lower_[lowerStr(nm)] = nm;
    }
}

ZipArchive::~ZipArchive()
{
    if (za_)
        zip_discard(static_cast<zip_t*>(za_));
}

static std::string normalizePath(const std::string& p)
{
    std::string s = p;
    std::replace(s.begin(), s.end(), '\\', '/');
    std::vector<std::string> parts;
    std::stringstream ss(s);
    std::string part;
    while (std::getline(ss, part, '/'))
    {
        if (part.empty() || part == ".")
            continue;
        if (part == "..")
        {
            if (!parts.empty())
                parts.pop_back();
            continue;
        }
        parts.push_back(part);
    }
    std::string r;
    for (size_t i = 0; i < parts.size(); ++i)
    {
        if (i)
            r += '/';
        r += parts[i];
    }
    return r;
}

std::string ZipArchive::resolve(const std::string& name, const std::string& dir) const
{
    std::vector<std::string> cands;
    std::string n = name;
    std::replace(n.begin(), n.end(), '\\', '/');
    bool absWin = n.size() > 2 && n[1] == ':';
    if (!absWin)
    {
        if (!dir.empty())
            cands.push_back(normalizePath(dir + "/" + n));
        cands.push_back(normalizePath(n));
    }
    std::string base = n.substr(n.find_last_of('/') == std::string::npos ? 0 : n.find_last_of('/') + 1);
    if (!dir.empty())
        cands.push_back(normalizePath(dir + "/" + base));
    for (const std::string& c : cands)
    {
        auto it = lower_.find(lowerStr(c));
        if (it != lower_.end())
            return it->second;
    }
    return std::string();
}

bool ZipArchive::read(const std::string& name, std::vector<uint8_t>& out) const
{
    out.clear();
    if (!za_)
        return false;
    std::string r = resolve(name);
    if (r.empty())
        return false;
    std::lock_guard<std::mutex> lk(mu_);
    zip_t* z = static_cast<zip_t*>(za_);
    zip_stat_t st;
    if (zip_stat(z, r.c_str(), 0, &st) != 0)
        return false;
    zip_file_t* f = zip_fopen(z, r.c_str(), 0);
    if (!f)
        return false;
    out.resize(size_t(st.size));
    zip_int64_t got = out.empty() ? 0 : zip_fread(f, out.data(), st.size);
    zip_fclose(f);
    if (got != zip_int64_t(st.size))
    {
        out.clear();
        return false;
    }
    return true;
}

// ---------------------------------------------------------------------------------------------
const char* roleName(Role r)
{
    static const char* names[] =
        {"other",      "bed",          "baby_bed",     "sofa",          "armchair", "chair",
         "stool",      "dining_table", "coffee_table", "desk",          "wardrobe", "bookcase",
         "shelves",    "cabinet",      "dresser",      "nightstand",    "tv_unit",  "tv",
         "piano",      "kitchen_low",  "kitchen_high", "kitchen_upper", "fridge",   "oven",
         "bathtub",    "shower",       "toilet",       "washbasin",     "plant",    "floor_lamp",
         "table_lamp", "ceiling_lamp", "wall_lamp",    "small",         "toy",      "door",
         "window",     "rug",          "radiator",     "electronics",   "box",      "curtain"};
    static_assert(sizeof(names) / sizeof(names[0]) == size_t(Role::Count), "role names");
    return names[int(r)];
}

bool FurnitureItem::ccBy() const
{
    std::string l = lowerStr(license);
    return l.find("attribution") != std::string::npos || l.find("cc-by") != std::string::npos ||
           l.find("cc by") != std::string::npos;
}

Role classifyFurniture(const FurnitureItem& f)
{
    const std::string n = lowerStr(f.name), t = lowerStr(f.tags), c = lowerStr(f.category);
    auto has = [&](const char* w) { return n.find(w) != std::string::npos; };
    auto tag = [&](const char* w) { return t.find(w) != std::string::npos; };
    const double maxDim = std::max({f.width, f.depth, f.height});
    if (c == "exterior" || c == "vehicles" || c == "characters" || c == "staircases")
        return Role::Other;
    if (tag("outdoor") || tag("exterior") || has("street") || has("garage") || has("elevator") ||
        has("lamppost") || has("park ") || has("container") || has("fence") || has("railing"))
        return Role::Other;
    if (c == "doors and windows" || f.doorOrWindow)
    {
        if (has("window") && !has("shutter") && !has("blind"))
            return Role::Window;
        if (has("door") && !has("garage") && !has("screen") && !has("shower"))
            return Role::Door;
        return Role::Other;
    }
    if (c == "lights" || f.light)
    {
        if (tag("ceiling") || has("ceiling") || has("chandelier") || has("pendant") || has("hanging") ||
            has("fluorescent light") || f.elevation > 1.5)
            return has("wall") ? Role::WallLamp : Role::CeilingLamp;
        if (has("wall") || has("spot") || f.elevation > 0.5)
            return Role::WallLamp;
        if (has("candle") || has("flashlight") || has("lantern") || has("camping"))
            return Role::Small;
        return f.height > 1.0 ? Role::FloorLamp : Role::TableLamp;
    }
    if (has("window blind") || (has("curtain") && !has("shower")))
        return Role::Curtain;
    if (has("shutter"))
        return Role::Other;
    if (has("baby bed") || has("crib") || has("cradle"))
        return Role::BabyBed;
    if ((has("bed") && !has("bedside") && !has("bench") && !has("bedspread") && !has("hospital")) ||
        has("futon bed"))
        return f.width > 0.8 && f.depth > 1.5 ? Role::Bed : Role::Other;
    if (has("bedside") || has("nightstand") || tag("nightstand"))
        return Role::Nightstand;
    if (has("sofa") || has("couch"))
        return Role::Sofa;
    if (has("armchair"))
        return Role::Armchair;
    if (has("stool"))
        return Role::Stool;
    if (has("chair") && !has("wheelchair") && !has("high chair"))
        return Role::Chair;
    if (has("coffee table") || has("low table") || has("side table"))
        return Role::CoffeeTable;
    if (has("desk") && !has("lamp"))
        return Role::Desk;
    if (has("table") && !has("tennis") && !has("pool") && !has("football") && !has("technical") &&
        !has("lamp") && !has("tablet") && !has("timetable") && !has("table fan"))
    {
        if (f.height < 0.6 && f.width > 0.5)
            return Role::CoffeeTable;
        if (f.height >= 0.65 && f.height <= 0.95 && f.width >= 0.6)
            return Role::DiningTable;
        return Role::Other;
    }
    if (has("wardrobe") || has("closet") || has("armoire"))
        return Role::Wardrobe;
    if (has("bookcase") || has("bookshelf"))
        return Role::Bookcase;
    if (has("shelves") || has("shelf"))
        return f.height > 0.5 ? Role::Shelves : Role::Other;
    if (has("dresser") || has("chest of drawers") || has("commode") || has("sideboard") || has("buffet"))
        return Role::Dresser;
    if (has("tv") || has("television"))
        return (f.depth > 0.3 || f.height > 0.9) ? Role::TvUnit : Role::Tv;
    if (has("piano"))
        return Role::Piano;
    if (c == "kitchen")
    {
        if (has("fridge") || has("refrigerator") || has("freezer"))
            return Role::Fridge;
        if (has("upper") || (has("cabinet") && f.elevation > 1.0) || has("range hood") || has("hood"))
            return Role::KitchenUpper;
        if (has("high cabinet") || has("column"))
            return Role::KitchenHigh;
        if (has("cabinet") || has("dishwasher") || has("washing") || has("sink") || has("drawers") ||
            has("cupboard") || has("unit") || (has("oven") && f.height > 0.8) || has("cooker") ||
            has("island"))
            return f.height < 1.2 && f.height > 0.7 ? Role::KitchenLow
                                                    : (f.height >= 1.2 ? Role::KitchenHigh : Role::Other);
        if (has("oven") || has("stove") || has("cooktop"))
            return maxDim < 0.7 && f.height < 0.5 ? Role::Small : Role::Oven;
    }
    if (has("fridge") || has("refrigerator"))
        return Role::Fridge;
    if (has("bath") && !has("bathmat") && !has("bathrobe"))
        return f.width > 1.2 ? Role::Bathtub : Role::Other;
    if (has("shower"))
        return (has("stall") || has("cabin") || has("tray")) ? Role::Shower : Role::Other;
    if (has("toilet") && !has("paper") && !has("brush"))
        return Role::Toilet;
    if (has("washbasin") || has("vanity") || has("sink"))
        return Role::Washbasin;
    if (has("rug") || has("carpet") || has("bathmat") || tag("carpet"))
        return f.height < 0.05 ? Role::Rug : Role::Other;
    if (has("radiator"))
        return Role::Radiator;
    if (has("plant") || has("yucca") || has("ficus") || has("palm") || has("orchid") || has("tulip") ||
        has("flower") || has("lily") || has("cactus") || has("bamboo") || has("tree"))
    {
        if (maxDim < 0.45)
            return Role::Small;
        return Role::Plant;
    }
    if (has("cabinet") || has("cupboard") || has("drawer") || has("chest") || has("locker") || has("buffet"))
        return f.height > 1.3 ? Role::Wardrobe : Role::Cabinet;
    if (c == "bedroom" && (tag("toy") || tag("kid") || has("toy") || has("teddy") || has("rocking")))
        return maxDim < 0.45 ? Role::Small : Role::Toy;
    if (tag("electronics") || tag("computer") || tag("appliance"))
    {
        if (maxDim < 0.6 && f.elevation < 0.05)
            return Role::Small;
        return Role::Other;
    }
    if (has("box") || has("crate") || has("basket") || has("trunk") || has("trunck") || has("suitcase"))
        return maxDim < 0.45 ? Role::Small : (maxDim < 1.2 ? Role::Box : Role::Other);
    if (f.movable && maxDim < 0.45 && f.elevation < 0.05 && maxDim > 0.04)
        return Role::Small;
    return Role::Other;
}

static double toD(const std::map<std::string, std::string>& p, const std::string& k, double def)
{
    auto it = p.find(k);
    if (it == p.end() || it->second.empty())
        return def;
    try
    {
        return std::stod(it->second);
    }
    catch (...)
    {
        return def;
    }
}
static std::string toS(const std::map<std::string, std::string>& p, const std::string& k)
{
    auto it = p.find(k);
    return it == p.end() ? std::string() : it->second;
}

std::vector<FurnitureItem> loadFurnitureCatalog(const std::string& path)
{
    ZipArchive zip(path);
    if (!zip.ok())
        throw std::runtime_error("cannot open furniture catalog " + path);
    std::vector<uint8_t> bytes;
    if (!zip.read("PluginFurnitureCatalog.properties", bytes))
        throw std::runtime_error(path + ": no PluginFurnitureCatalog.properties");
    auto props = parseJavaProperties(std::string(bytes.begin(), bytes.end()));
    std::string catName = toS(props, "name"), license = toS(props, "license");
    if (catName.empty())
        catName = std::filesystem::path(path).stem().string();
    std::vector<FurnitureItem> items;
    for (int i = 1;; ++i)
    {
        const std::string s = "#" + std::to_string(i);
        if (!props.count("id" + s) && !props.count("model" + s))
        {
            if (i > 2000)
                break;
            bool any = false;
            for (int j = i + 1; j < i + 50 && !any; ++j)
                any = props.count("model#" + std::to_string(j)) > 0;
            if (!any)
                break;
            continue;
        }
        FurnitureItem f;
        f.catalog = catName;
        f.archive = path;
        f.license = license;
        f.id = toS(props, "id" + s);
        f.name = toS(props, "name" + s);
        f.category = toS(props, "category" + s);
        f.tags = toS(props, "tags" + s);
        f.creator = toS(props, "creator" + s);
        f.model = toS(props, "model" + s);
        while (!f.model.empty() && f.model[0] == '/')
            f.model.erase(0, 1);
        f.width = toD(props, "width" + s, 0) / 100.0;
        f.depth = toD(props, "depth" + s, 0) / 100.0;
        f.height = toD(props, "height" + s, 0) / 100.0;
        f.elevation = toD(props, "elevation" + s, 0) / 100.0;
        double dt = toD(props, "dropOnTopElevation" + s, f.height * 100.0);
        f.dropOnTop = dt < 0 ? -1.0 : dt / 100.0;
        std::string rot = toS(props, "modelRotation" + s);
        if (!rot.empty())
        {
            std::stringstream ss(rot);
            Mat3 m;
            int k = 0;
            while (k < 9 && ss >> m.val[k])
                ++k;
            if (k == 9)
            {
                f.modelRotation = m;
                f.hasRotation = true;
            }
        }
        f.doorOrWindow = lowerStr(toS(props, "doorOrWindow" + s)) == "true";
        f.movable = lowerStr(toS(props, "movable" + s)) != "false";
        f.light = props.count("lightSourceX" + s) > 0;
        if (f.model.empty() || f.width <= 0 || f.depth <= 0 || f.height <= 0)
            continue;
        f.role = classifyFurniture(f);
        items.push_back(std::move(f));
    }
    return items;
}

std::vector<TextureItem> loadTextureCatalog(const std::string& jarPath)
{
    std::vector<TextureItem> out;
    ZipArchive zip(jarPath);
    if (!zip.ok())
        return out;
    std::vector<uint8_t> bytes;
    if (!zip.read("com/eteks/sweethome3d/io/DefaultTexturesCatalog.properties", bytes))
        return out;
    auto props = parseJavaProperties(std::string(bytes.begin(), bytes.end()));
    for (int i = 1; i < 1000; ++i)
    {
        const std::string s = "#" + std::to_string(i);
        if (!props.count("image" + s))
        {
            if (i > 100)
                break;
            continue;
        }
        TextureItem t;
        t.name = toS(props, "name" + s);
        t.category = toS(props, "category" + s);
        t.image = toS(props, "image" + s);
        while (!t.image.empty() && t.image[0] == '/')
            t.image.erase(0, 1);
        t.width = toD(props, "width" + s, 50) / 100.0;
        t.height = toD(props, "height" + s, 50) / 100.0;
        t.archive = jarPath;
        out.push_back(t);
    }
    return out;
}

AssetPaths AssetPaths::discover(const std::string& furnitureDir)
{
    namespace fs = std::filesystem;
    AssetPaths a;
    std::error_code ec;
    if (fs::is_directory(furnitureDir, ec))
    {
        for (const auto& e : fs::directory_iterator(furnitureDir, ec))
            if (e.path().extension() == ".sh3f")
                a.furniture.push_back(e.path().string());
    }
    std::sort(a.furniture.begin(), a.furniture.end());
    fs::path jar = fs::path(furnitureDir).parent_path() / "sweethome3d.jar";
    if (fs::exists(jar, ec))
        a.jar = jar.string();
    else if (fs::exists("/usr/share/sweethome3d/sweethome3d.jar", ec))
        a.jar = "/usr/share/sweethome3d/sweethome3d.jar";
    const char* world = "/usr/share/blender/datafiles/studiolights/world";
    for (const char* n : {"city", "courtyard", "forest", "sunrise", "sunset", "night"})
    {
        fs::path p = fs::path(world) / (std::string(n) + ".exr");
        if (fs::exists(p, ec))
            a.hdris.push_back(p.string());
    }
    // Wallpaper photographs: lomiri-wallpapers (/usr/share/backgrounds/*.jpg) and mate-backgrounds' nature photos.
    for (const char* dir : {"/usr/share/backgrounds", "/usr/share/backgrounds/mate/nature"})
    {
        std::vector<std::string> found;
        if (fs::is_directory(dir, ec))
            for (const auto& e : fs::directory_iterator(dir, ec))
                if (e.is_regular_file() && e.path().extension() == ".jpg")
                    found.push_back(e.path().string());
        std::sort(found.begin(), found.end());
        a.photos.insert(a.photos.end(), found.begin(), found.end());
    }
    const char* pk3 = "/usr/share/games/ufoai/base/0textures.pk3";
    if (fs::exists(pk3, ec))
        a.photoTextures = pk3;
    return a;
}

std::vector<std::string> AssetPaths::missingOptional() const
{
    std::vector<std::string> m;
    if (jar.empty())
        m.push_back("Sweet Home 3D's floor and wall textures (sweethome3d)");
    if (hdris.empty())
        m.push_back("HDRI window views (blender-data)");
    bool lomiri = false, mate = false;
    for (const std::string& p : photos)
    {
        if (p.find("/mate/") != std::string::npos)
            mate = true;
        else
            lomiri = true;
    }
    if (!lomiri)
        m.push_back("wallpaper photos (lomiri-wallpapers-16.04 lomiri-wallpapers-20.04)");
    if (!mate)
        m.push_back("nature photos (mate-backgrounds)");
    if (photoTextures.empty())
        m.push_back("photo-derived textures (ufoai-textures)");
    return m;
}

}  // namespace synth
