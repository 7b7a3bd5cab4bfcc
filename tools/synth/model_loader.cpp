// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Loads Sweet Home 3D OBJ models straight out of the .sh3f zip archives with assimp.
#include "synth.hpp"

#include <assimp/IOStream.hpp>
#include <assimp/IOSystem.hpp>
#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cstring>
#include <stdexcept>

namespace synth {

void Mesh::addVertex(const Vec3& p, const Vec3& n, double u, double v)
{
    vertices.insert(vertices.end(), {float(p[0]), float(p[1]), float(p[2]), float(n[0]), float(n[1]),
                                     float(n[2]), float(u), float(v)});
}

void Mesh::computeBounds()
{
    bmin = Vec3(1e30, 1e30, 1e30);
    bmax = Vec3(-1e30, -1e30, -1e30);
    for (size_t i = 0; i + 7 < vertices.size(); i += 8)
        for (int k = 0; k < 3; ++k)
        {
            bmin[k] = std::min(bmin[k], double(vertices[i + k]));
            bmax[k] = std::max(bmax[k], double(vertices[i + k]));
        }
    if (vertices.empty())
        bmin = bmax = Vec3(0, 0, 0);
}

namespace {

class MemStream : public Assimp::IOStream
{
public:
    explicit MemStream(std::vector<uint8_t> d) : data_(std::move(d)) {}
    size_t Read(void* buf, size_t size, size_t count) override
    {
        if (size == 0)
            return 0;
        size_t avail = (data_.size() - pos_) / size, n = std::min(avail, count);
        std::memcpy(buf, data_.data() + pos_, n * size);
        pos_ += n * size;
        return n;
    }
    size_t Write(const void*, size_t, size_t) override { return 0; }
    aiReturn Seek(size_t off, aiOrigin o) override
    {
        size_t base = o == aiOrigin_SET ? 0 : (o == aiOrigin_CUR ? pos_ : data_.size());
        if (base + off > data_.size())
            return aiReturn_FAILURE;
        pos_ = base + off;
        return aiReturn_SUCCESS;
    }
    size_t Tell() const override { return pos_; }
    size_t FileSize() const override { return data_.size(); }
    void Flush() override {}

private:
    std::vector<uint8_t> data_;
    size_t pos_ = 0;
};

class ZipIO : public Assimp::IOSystem
{
public:
    ZipIO(const ZipArchive& z, std::string dir) : zip_(z), dir_(std::move(dir)) {}
    bool Exists(const char* p) const override { return !zip_.resolve(p, dir_).empty(); }
    char getOsSeparator() const override { return '/'; }
    Assimp::IOStream* Open(const char* p, const char* mode) override
    {
        if (mode && std::strchr(mode, 'w'))
            return nullptr;
        std::string r = zip_.resolve(p, dir_);
        std::vector<uint8_t> d;
        if (r.empty() || !zip_.read(r, d))
            return nullptr;
        return new MemStream(std::move(d));
    }
    void Close(Assimp::IOStream* s) override { delete s; }

private:
    const ZipArchive& zip_;
    std::string dir_;
};

cv::Mat decodeTexture(const ZipArchive& zip, const std::string& name, const std::string& dir, int maxSize)
{
    std::string r = zip.resolve(name, dir);
    if (r.empty())
        return cv::Mat();
    std::vector<uint8_t> bytes;
    if (!zip.read(r, bytes) || bytes.empty())
        return cv::Mat();
    cv::Mat img = cv::imdecode(bytes, cv::IMREAD_UNCHANGED);
    if (img.empty())
        return img;
    if (img.depth() != CV_8U)
        img.convertTo(img, CV_8U, img.depth() == CV_16U ? 1.0 / 257.0 : 255.0);
    if (img.channels() == 1)
        cv::cvtColor(img, img, cv::COLOR_GRAY2BGR);
    else if (img.channels() == 2)
    {
        std::vector<cv::Mat> ch;
        cv::split(img, ch);
        cv::merge(std::vector<cv::Mat>{ch[0], ch[0], ch[0], ch[1]}, img);
    }
    int m = std::max(img.cols, img.rows);
    if (m > maxSize)
    {
        double s = double(maxSize) / m;
        cv::resize(img, img,
                   cv::Size(std::max(1, int(img.cols * s + 0.5)), std::max(1, int(img.rows * s + 0.5))), 0, 0,
                   cv::INTER_AREA);
    }
    return img;
}

}  // namespace

std::shared_ptr<Mesh> loadFurnitureMesh(const FurnitureItem& item, const ZipArchive& zip, int maxTexture)
{
    std::string modelPath = zip.resolve(item.model);
    if (modelPath.empty())
        throw std::runtime_error("model " + item.model + " not in " + zip.path());
    std::string dir =
        modelPath.find('/') == std::string::npos ? std::string() : modelPath.substr(0, modelPath.rfind('/'));
    Assimp::Importer imp;
    imp.SetIOHandler(new ZipIO(zip, dir));  // importer owns it
    imp.SetPropertyFloat(AI_CONFIG_PP_GSN_MAX_SMOOTHING_ANGLE, 45.f);
    imp.SetPropertyInteger(AI_CONFIG_PP_SBP_REMOVE, aiPrimitiveType_POINT | aiPrimitiveType_LINE);
    const aiScene* sc =
        imp.ReadFile(modelPath, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                    aiProcess_GenSmoothNormals | aiProcess_PreTransformVertices |
                                    aiProcess_SortByPType | aiProcess_FlipUVs);
    if (!sc || !sc->mRootNode || sc->mNumMeshes == 0)
        throw std::runtime_error("assimp failed on " + modelPath + ": " + imp.GetErrorString());

    auto mesh = std::make_shared<Mesh>();
    std::map<std::string, int> texIndex;
    std::vector<int> matMap(sc->mNumMaterials, -1);
    auto getMaterial = [&](unsigned mi) {
        if (matMap[mi] >= 0)
            return matMap[mi];
        const aiMaterial* am = sc->mMaterials[mi];
        Material m;
        aiColor3D c;
        if (am->Get(AI_MATKEY_COLOR_DIFFUSE, c) == AI_SUCCESS)
            m.kd = cv::Vec3f(c.r, c.g, c.b);
        if (am->Get(AI_MATKEY_COLOR_SPECULAR, c) == AI_SUCCESS)
            m.ks = cv::Vec3f(c.r, c.g, c.b);
        if (am->Get(AI_MATKEY_COLOR_EMISSIVE, c) == AI_SUCCESS)
            m.ke = cv::Vec3f(c.r, c.g, c.b);
        float f;
        if (am->Get(AI_MATKEY_SHININESS, f) == AI_SUCCESS)
            m.ns = std::max(1.f, f);
        if (am->Get(AI_MATKEY_OPACITY, f) == AI_SUCCESS)
            m.opacity = std::clamp(f, 0.f, 1.f);
        aiString tp;
        if (am->GetTexture(aiTextureType_DIFFUSE, 0, &tp) == AI_SUCCESS && tp.length > 0)
        {
            std::string key = tp.C_Str();
            auto it = texIndex.find(key);
            if (it != texIndex.end())
                m.texture = it->second;
            else
            {
                cv::Mat img = decodeTexture(zip, key, dir, maxTexture);
                aiString op;
                if (!img.empty() && img.channels() == 3 &&
                    am->GetTexture(aiTextureType_OPACITY, 0, &op) == AI_SUCCESS)
                {
                    cv::Mat a = decodeTexture(zip, op.C_Str(), dir, maxTexture);
                    if (!a.empty())
                    {
                        cv::cvtColor(a, a, a.channels() == 4 ? cv::COLOR_BGRA2GRAY : cv::COLOR_BGR2GRAY);
                        cv::resize(a, a, img.size());
                        std::vector<cv::Mat> ch;
                        cv::split(img, ch);
                        ch.push_back(a);
                        cv::merge(ch, img);
                    }
                }
                int idx = -1;
                if (!img.empty())
                {
                    idx = int(mesh->textures.size());
                    mesh->textures.push_back(img);
                }
                texIndex[key] = idx;
                m.texture = idx;
            }
            if (m.texture >= 0 && mesh->textures[size_t(m.texture)].channels() == 4)
            {
                double mn;
                std::vector<cv::Mat> ch;
                cv::split(mesh->textures[size_t(m.texture)], ch);
                cv::minMaxLoc(ch[3], &mn);
                m.alphaTest = mn < 128;
            }
        }
        matMap[mi] = int(mesh->materials.size());
        mesh->materials.push_back(m);
        return matMap[mi];
    };

    // Pass 1: bounds after modelRotation.
    const Mat3 R = item.modelRotation;
    Vec3 lo(1e30, 1e30, 1e30), hi(-1e30, -1e30, -1e30);
    for (unsigned k = 0; k < sc->mNumMeshes; ++k)
    {
        const aiMesh* m = sc->mMeshes[k];
        if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE))
            continue;
        for (unsigned v = 0; v < m->mNumVertices; ++v)
        {
            Vec3 p = R * Vec3(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
            for (int a = 0; a < 3; ++a)
            {
                lo[a] = std::min(lo[a], p[a]);
                hi[a] = std::max(hi[a], p[a]);
            }
        }
    }
    if (lo[0] > hi[0])
        throw std::runtime_error("model " + modelPath + " has no triangles");
    const Vec3 target(item.width, item.height, item.depth);  // SH3D: x width, y height, z depth
    Vec3 scale;
    for (int a = 0; a < 3; ++a)
    {
        double e = hi[a] - lo[a];
        scale[a] = e > 1e-9 ? target[a] / e : 1.0;
    }
    const Vec3 centre((lo[0] + hi[0]) * 0.5, lo[1], (lo[2] + hi[2]) * 0.5);
    // Pass 2: vertices in the object frame (x = x_sh, y = -z_sh, z = y_sh).
    for (unsigned k = 0; k < sc->mNumMeshes; ++k)
    {
        const aiMesh* m = sc->mMeshes[k];
        if (!(m->mPrimitiveTypes & aiPrimitiveType_TRIANGLE) || m->mNumFaces == 0)
            continue;
        uint32_t base = uint32_t(mesh->vertices.size() / 8);
        for (unsigned v = 0; v < m->mNumVertices; ++v)
        {
            Vec3 p = R * Vec3(m->mVertices[v].x, m->mVertices[v].y, m->mVertices[v].z);
            p = Vec3((p[0] - centre[0]) * scale[0], (p[1] - centre[1]) * scale[1],
                     (p[2] - centre[2]) * scale[2]);
            Vec3 n(0, 1, 0);
            if (m->mNormals)
            {
                n = R * Vec3(m->mNormals[v].x, m->mNormals[v].y, m->mNormals[v].z);
                n = Vec3(n[0] / scale[0], n[1] / scale[1], n[2] / scale[2]);  // inverse transpose
                double l = cv::norm(n);
                n = l > 1e-12 ? n / l : Vec3(0, 1, 0);
            }
            double u = 0, t = 0;
            if (m->mTextureCoords[0])
            {
                u = m->mTextureCoords[0][v].x;
                t = m->mTextureCoords[0][v].y;
            }
            mesh->addVertex(Vec3(p[0], -p[2], p[1]), Vec3(n[0], -n[2], n[1]), u, t);
        }
        MeshGroup g;
        g.first = uint32_t(mesh->indices.size());
        for (unsigned f = 0; f < m->mNumFaces; ++f)
        {
            const aiFace& face = m->mFaces[f];
            if (face.mNumIndices != 3)
                continue;
            for (int j = 0; j < 3; ++j)
                mesh->indices.push_back(base + face.mIndices[j]);
        }
        g.count = uint32_t(mesh->indices.size()) - g.first;
        g.material = getMaterial(m->mMaterialIndex);
        if (g.count)
            mesh->groups.push_back(g);
    }
    // Merge consecutive groups that share a material (fewer draw calls).
    std::stable_sort(mesh->groups.begin(), mesh->groups.end(),
                     [](const MeshGroup& a, const MeshGroup& b) { return a.first < b.first; });
    mesh->computeBounds();
    return mesh;
}

}  // namespace synth
