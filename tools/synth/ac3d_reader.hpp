// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Reader for AC3D models (.ac, and the .acc variant TORCS writes for its tracks and cars: vertex
// normals after each vertex, triangle-strip surfaces, up to four textures per object with one
// texture coordinate pair each per reference).
//
// Written here rather than taken from assimp because assimp 5.2 keeps the last texture an object
// lists, which in TORCS files is an empty placeholder; the first is the object's colour texture.
#pragma once

#include <opencv2/core.hpp>

#include <string>
#include <vector>

namespace synth {

struct Ac3dMaterial
{
    std::string name;
    cv::Vec3f rgb{0.8f, 0.8f, 0.8f}, ambient{0, 0, 0}, emissive{0, 0, 0}, specular{0, 0, 0};
    float shininess = 0, transparency = 0;
};

struct Ac3dSurface
{
    enum Kind
    {
        Polygon,  // convex polygon (triangulated as a fan)
        Line,  // open or closed line: no area, not rendered
        TriangleStrip  // the .acc extension: refs (0 1 2), (1 2 3), ...
    };
    Kind kind = Polygon;
    int material = 0;
    bool twoSided = false, smooth = false;
    std::vector<int> refs;  // indices into the object's vertices
    std::vector<cv::Vec2f> uv;  // the first texture's coordinates, one per ref (AC3D: v up)
};

// One object with geometry. Vertices are in the file's frame (AC3D: metres, y up): every
// enclosing object's `loc` and `rot` are applied.
struct Ac3dObject
{
    std::string name;  // its own name ("" when it has none)
    std::string texture;  // the first texture listed ("" when none)
    cv::Vec2f texrep{1, 1}, texoff{0, 0};  // uv' = uv * texrep + texoff
    std::vector<cv::Vec3f> vertices;
    std::vector<cv::Vec3f> normals;  // per vertex (.acc files), empty otherwise; rotated like the vertices
    std::vector<Ac3dSurface> surfaces;
};

struct Ac3dModel
{
    std::vector<Ac3dMaterial> materials;
    std::vector<Ac3dObject> objects;  // objects that have vertices, in file order
};

// Parses an AC3D text. Throws std::runtime_error "SOURCE:LINE: what" for a missing AC3D header, an
// unknown or malformed line, counts beyond the data or the limits (16 M vertices or references
// per object, nesting deeper than 64), a surface referring to a missing vertex or material.
Ac3dModel parseAc3d(const std::string& text, const std::string& source = "AC3D model");
Ac3dModel readAc3dFile(const std::string& path);

// Triangles of a surface as index triples into its refs (a polygon's fan, a strip's triangles with
// every other one reversed so that all keep the first one's winding; degenerate ones dropped).
std::vector<cv::Vec3i> surfaceTriangles(const Ac3dSurface& s);

}  // namespace synth
