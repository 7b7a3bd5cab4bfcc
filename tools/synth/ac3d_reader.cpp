// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// AC3D text format: a header line "AC3Db", MATERIAL lines, then one OBJECT tree. Each object's
// header lines (name, data, texture, texrep, texoff, rot, loc, crease, url, numvert, numsurf) end
// with "kids N", and N child objects follow it.
#include "ac3d_reader.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <stdexcept>

namespace synth {

namespace {

constexpr long kMaxCount = 16L << 20;  // vertices, surfaces or references in one object
constexpr long kMaxKids = 1L << 20;
constexpr int kMaxDepth = 64;

class Ac3dParser
{
public:
    Ac3dParser(const std::string& text, const std::string& source) : text_(text), source_(source) {}

    Ac3dModel parse()
    {
        if (!nextLine() || tokens_.empty() || tokens_[0].compare(0, 4, "AC3D") != 0)
            fail("no AC3D header (the first line must start with \"AC3D\")");
        bool haveWorld = false;
        while (nextLine())
        {
            if (tokens_.empty())
                continue;
            if (tokens_[0] == "MATERIAL" && !haveWorld)
                model_.materials.push_back(parseMaterial());
            else if (tokens_[0] == "OBJECT")
            {
                if (haveWorld)
                    fail("a second top-level OBJECT (an AC3D file holds one object tree)");
                haveWorld = true;
                parseObject(0, cv::Matx33f::eye(), cv::Vec3f(0, 0, 0));
            }
            else
                fail("unexpected \"" + tokens_[0] + "\" at the top level (expected MATERIAL or OBJECT)");
        }
        if (!haveWorld)
            fail("no OBJECT in the file");
        return std::move(model_);
    }

private:
    const std::string& text_;
    const std::string& source_;
    size_t pos_ = 0;
    int line_ = 0;
    std::vector<std::string> tokens_;
    Ac3dModel model_;

    [[noreturn]] void fail(const std::string& what) const
    {
        throw std::runtime_error(source_ + ":" + std::to_string(line_) + ": " + what);
    }

    // Reads the next line into tokens_ (whitespace-separated, "quoted strings" as one token);
    // false at the end of the text.
    bool nextLine()
    {
        tokens_.clear();
        if (pos_ >= text_.size())
            return false;
        ++line_;
        size_t end = text_.find('\n', pos_);
        if (end == std::string::npos)
            end = text_.size();
        size_t i = pos_;
        pos_ = end + 1;
        while (i < end)
        {
            const char c = text_[i];
            if (c == ' ' || c == '\t' || c == '\r')
            {
                ++i;
                continue;
            }
            if (c == '"')
            {
                const size_t close = text_.find('"', i + 1);
                if (close == std::string::npos || close > end)
                    fail("a quoted string is not closed on its line");
                tokens_.push_back(text_.substr(i + 1, close - i - 1));
                i = close + 1;
                continue;
            }
            size_t j = i;
            while (j < end && text_[j] != ' ' && text_[j] != '\t' && text_[j] != '\r')
                ++j;
            tokens_.push_back(text_.substr(i, j - i));
            i = j;
        }
        return true;
    }
    void needLine(const char* what)
    {
        do
        {
            if (!nextLine())
                fail(std::string("the file ends inside ") + what + " (truncated)");
        } while (tokens_.empty());
    }

    double number(size_t i) const
    {
        if (i >= tokens_.size())
            fail("\"" + tokens_[0] + "\" has too few values");
        const char* s = tokens_[i].c_str();
        char* e = nullptr;
        errno = 0;
        const double v = std::strtod(s, &e);
        if (e == s || *e != '\0' || errno == ERANGE || !std::isfinite(v))
            fail("\"" + tokens_[i] + "\" is not a finite number");
        return v;
    }
    long count(size_t i, long maxValue) const
    {
        const double v = number(i);
        if (v < 0 || v != std::floor(v) || v > double(maxValue))
            fail("\"" + tokens_[0] + " " + tokens_[i] + "\": expected a whole number in 0.." +
                 std::to_string(maxValue));
        return long(v);
    }
    cv::Vec3f vec3(size_t i) const
    {
        return cv::Vec3f(float(number(i)), float(number(i + 1)), float(number(i + 2)));
    }

    Ac3dMaterial parseMaterial()
    {
        Ac3dMaterial m;
        if (tokens_.size() < 2)
            fail("MATERIAL without a name");
        m.name = tokens_[1];
        for (size_t i = 2; i < tokens_.size(); ++i)
        {
            const std::string& k = tokens_[i];
            if (k == "rgb")
                m.rgb = vec3(i + 1), i += 3;
            else if (k == "amb")
                m.ambient = vec3(i + 1), i += 3;
            else if (k == "emis")
                m.emissive = vec3(i + 1), i += 3;
            else if (k == "spec")
                m.specular = vec3(i + 1), i += 3;
            else if (k == "shi")
                m.shininess = float(number(i + 1)), i += 1;
            else if (k == "trans")
                m.transparency = float(number(i + 1)), i += 1;
            else
                fail("unknown MATERIAL field \"" + k + "\"");
        }
        return m;
    }

    // `data N`: N bytes of user data follow on the next line(s); skipped.
    void skipData(long bytes)
    {
        if (size_t(bytes) > text_.size() - std::min(pos_, text_.size()))
            fail("data of " + std::to_string(bytes) + " bytes runs past the end of the file");
        for (size_t i = pos_; i < pos_ + size_t(bytes); ++i)
            if (text_[i] == '\n')
                ++line_;
        pos_ += size_t(bytes);
        if (pos_ < text_.size() && text_[pos_] == '\r')
            ++pos_;
        if (pos_ < text_.size() && text_[pos_] == '\n')
            ++pos_, ++line_;
    }

    void parseObject(int depth, const cv::Matx33f& parentR, const cv::Vec3f& parentT)
    {
        if (depth >= kMaxDepth)
            fail("objects nested deeper than " + std::to_string(kMaxDepth));
        Ac3dObject obj;
        cv::Matx33f R = cv::Matx33f::eye();
        cv::Vec3f loc(0, 0, 0);
        std::vector<cv::Vec3f> localVerts, localNormals;
        for (;;)
        {
            needLine("an OBJECT");
            const std::string& k = tokens_[0];
            if (k == "name")
                obj.name = tokens_.size() > 1 ? tokens_[1] : std::string();
            else if (k == "data")
                skipData(count(1, kMaxCount * 64));
            else if (k == "texture")
            {
                if (obj.texture.empty() && tokens_.size() > 1)
                    obj.texture = tokens_[1];
            }
            else if (k == "texrep")
                obj.texrep = cv::Vec2f(float(number(1)), float(number(2)));
            else if (k == "texoff")
                obj.texoff = cv::Vec2f(float(number(1)), float(number(2)));
            else if (k == "rot")
            {
                for (int r = 0; r < 9; ++r)
                    R.val[r] = float(number(size_t(1 + r)));
            }
            else if (k == "loc")
                loc = vec3(1);
            else if (k == "crease" || k == "url" || k == "subdiv" || k == "hidden" || k == "locked" ||
                     k == "folded")
            {}
            else if (k == "numvert")
            {  // grown as lines arrive: a count in a short file must not allocate what it claims
                if (!obj.surfaces.empty())  // they index the list this would replace
                    fail("numvert after the object's surfaces");
                const long n = count(1, kMaxCount);
                localVerts.clear();
                localNormals.clear();
                for (long v = 0; v < n; ++v)
                {
                    needLine("a vertex list");
                    localVerts.push_back(vec3(0));
                    if (tokens_.size() >= 6)  // .acc: the vertex normal follows
                        localNormals.push_back(vec3(3));
                }
                if (!localNormals.empty() && localNormals.size() != localVerts.size())
                    fail("only some vertices carry normals");
            }
            else if (k == "numsurf")
            {
                const long n = count(1, kMaxCount);
                for (long s = 0; s < n; ++s)
                    obj.surfaces.push_back(parseSurface(long(localVerts.size())));
            }
            else if (k == "kids")
            {
                const long kids = count(1, kMaxKids);
                const cv::Matx33f worldR = parentR * R;
                const cv::Vec3f worldT = parentR * loc + parentT;
                if (!localVerts.empty())
                {
                    obj.vertices.reserve(localVerts.size());
                    for (const cv::Vec3f& v : localVerts)
                        obj.vertices.push_back(worldR * v + worldT);
                    for (const cv::Vec3f& n : localNormals)
                        obj.normals.push_back(worldR * n);
                    model_.objects.push_back(std::move(obj));
                }
                for (long c = 0; c < kids; ++c)
                {
                    // TORCS's track generator declares more kids than it writes (street-1: 1,697
                    // declared, 1,662 written): the end of the file ends the tree.
                    do
                        if (!nextLine())
                            return;
                    while (tokens_.empty());
                    if (tokens_[0] != "OBJECT")
                        fail("expected a child OBJECT, found \"" + tokens_[0] + "\"");
                    parseObject(depth + 1, worldR, worldT);
                }
                return;
            }
            else if (k == "OBJECT")
                fail("OBJECT before the previous object's \"kids\" line");
            else
                fail("unknown object field \"" + k + "\"");
        }
    }

    Ac3dSurface parseSurface(long vertexCount)
    {
        Ac3dSurface s;
        needLine("a surface");
        if (tokens_[0] != "SURF" || tokens_.size() < 2)
            fail("expected \"SURF flags\"");
        const std::string& f = tokens_[1];
        char* e = nullptr;
        const unsigned long flags = std::strtoul(f.c_str(), &e, 0);
        if (e == f.c_str() || *e != '\0' || flags > 0xff)
            fail("SURF flags \"" + f + "\" are not a number in 0..0xff");
        const unsigned kind = unsigned(flags & 0xf);
        if (kind == 0)
            s.kind = Ac3dSurface::Polygon;
        else if (kind == 1 || kind == 2)
            s.kind = Ac3dSurface::Line;
        else if (kind == 4)
            s.kind = Ac3dSurface::TriangleStrip;
        else
            fail("unknown surface type " + std::to_string(kind) + " in SURF " + f);
        s.smooth = (flags & 0x10) != 0;
        s.twoSided = (flags & 0x20) != 0;
        for (;;)
        {
            needLine("a surface");
            if (tokens_[0] == "mat")
            {
                s.material = int(count(1, kMaxCount));
                if (size_t(s.material) >= model_.materials.size())
                    fail("material " + std::to_string(s.material) + " does not exist (the file defines " +
                         std::to_string(model_.materials.size()) + ")");
            }
            else if (tokens_[0] == "refs")
            {
                if (size_t(s.material) >= model_.materials.size())  // no "mat" line: material 0
                    fail("a surface without a material, and the file defines none");
                const long n = count(1, kMaxCount);
                for (long r = 0; r < n; ++r)
                {
                    needLine("a reference list");
                    const long idx = count(0, kMaxCount);
                    if (idx >= vertexCount)
                        fail("reference to vertex " + std::to_string(idx) + " of " +
                             std::to_string(vertexCount));
                    s.refs.push_back(int(idx));
                    s.uv.push_back(tokens_.size() >= 3 ? cv::Vec2f(float(number(1)), float(number(2)))
                                                       : cv::Vec2f(0, 0));
                }
                return s;
            }
            else
                fail("expected \"mat\" or \"refs\" in a surface, found \"" + tokens_[0] + "\"");
        }
    }
};

}  // namespace

Ac3dModel parseAc3d(const std::string& text, const std::string& source)
{
    return Ac3dParser(text, source).parse();
}

Ac3dModel readAc3dFile(const std::string& path)
{
    std::ifstream f(path, std::ios::binary);
    if (!f)
        throw std::runtime_error("cannot read " + path);
    const std::string text((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    return parseAc3d(text, path);
}

std::vector<cv::Vec3i> surfaceTriangles(const Ac3dSurface& s)
{
    std::vector<cv::Vec3i> tris;
    const int n = int(s.refs.size());
    const auto keep = [&](int a, int b, int c) {
        if (s.refs[size_t(a)] != s.refs[size_t(b)] && s.refs[size_t(b)] != s.refs[size_t(c)] &&
            s.refs[size_t(a)] != s.refs[size_t(c)])
            tris.emplace_back(a, b, c);
    };
    if (s.kind == Ac3dSurface::Polygon)
        for (int i = 1; i + 1 < n; ++i)
            keep(0, i, i + 1);
    else if (s.kind == Ac3dSurface::TriangleStrip)
        for (int i = 0; i + 2 < n; ++i)
            (i & 1) ? keep(i + 1, i, i + 2) : keep(i, i + 1, i + 2);
    return tris;
}

}  // namespace synth
