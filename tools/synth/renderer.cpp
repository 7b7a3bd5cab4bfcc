// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Headless OpenGL 4.5 renderer: EGL surfaceless platform (Mesa llvmpipe on CPU-only machines).
//
// Projection: built from the exact pinhole intrinsics with reversed-Z (glClipControl ZERO_TO_ONE,
// depth = near / z, GL_GREATER). The geometry pass writes the perspective-correct interpolated
// view-space z, so the written depth is metric along the optical axis. The projection also flips
// y so that framebuffer row 0 is image row 0 (glReadPixels returns the image top row first).
#include "synth.hpp"

#define EGL_EGLEXT_PROTOTYPES 1
#include <EGL/egl.h>
#include <EGL/eglext.h>
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>

#include <opencv2/imgproc.hpp>

#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <unordered_map>

namespace synth {

namespace {

const char* kInstall =
    "install the Debian packages libegl-mesa0 libgl1-mesa-dri (runtime) and libegl-dev libopengl-dev (build)";

struct EglState
{
    EGLDisplay dpy = EGL_NO_DISPLAY;
    std::string error;
    bool tried = false;
};
EglState& egl()
{
    static EglState s;
    return s;
}
std::mutex& eglMutex()
{
    static std::mutex m;
    return m;
}

EGLDisplay eglDisplay(std::string* why)
{
    std::lock_guard<std::mutex> lk(eglMutex());
    EglState& s = egl();
    if (s.tried)
    {
        if (why)
            *why = s.error;
        return s.dpy;
    }
    s.tried = true;
    const char* ext = eglQueryString(EGL_NO_DISPLAY, EGL_EXTENSIONS);
    if (!ext || !std::strstr(ext, "EGL_MESA_platform_surfaceless"))
    {
        s.error = std::string("EGL has no EGL_MESA_platform_surfaceless (client extensions: ") +
                  (ext ? ext : "none") + "); " + kInstall;
        if (why)
            *why = s.error;
        return EGL_NO_DISPLAY;
    }
    auto getPlatformDisplay =
        reinterpret_cast<PFNEGLGETPLATFORMDISPLAYEXTPROC>(eglGetProcAddress("eglGetPlatformDisplayEXT"));
    EGLDisplay d = getPlatformDisplay
                       ? getPlatformDisplay(EGL_PLATFORM_SURFACELESS_MESA, EGL_DEFAULT_DISPLAY, nullptr)
                       : EGL_NO_DISPLAY;
    EGLint maj = 0, min = 0;
    if (d == EGL_NO_DISPLAY || !eglInitialize(d, &maj, &min))
    {
        s.error = std::string("eglInitialize on the surfaceless platform failed; ") + kInstall;
        if (why)
            *why = s.error;
        return EGL_NO_DISPLAY;
    }
    s.dpy = d;
    return d;
}

GLuint compile(GLenum type, const std::string& src)
{
    GLuint sh = glCreateShader(type);
    const char* p = src.c_str();
    glShaderSource(sh, 1, &p, nullptr);
    glCompileShader(sh);
    GLint ok = 0;
    glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
    if (!ok)
    {
        char log[4096];
        glGetShaderInfoLog(sh, sizeof(log), nullptr, log);
        throw std::runtime_error(std::string("shader compile failed: ") + log);
    }
    return sh;
}

struct Program
{
    GLuint id = 0;
    std::unordered_map<std::string, GLint> loc;
    void build(const std::string& vs, const std::string& fs)
    {
        GLuint v = compile(GL_VERTEX_SHADER, vs), f = compile(GL_FRAGMENT_SHADER, fs);
        id = glCreateProgram();
        glAttachShader(id, v);
        glAttachShader(id, f);
        glLinkProgram(id);
        GLint ok = 0;
        glGetProgramiv(id, GL_LINK_STATUS, &ok);
        glDeleteShader(v);
        glDeleteShader(f);
        if (!ok)
        {
            char log[4096];
            glGetProgramInfoLog(id, sizeof(log), nullptr, log);
            throw std::runtime_error(std::string("program link failed: ") + log);
        }
    }
    GLint u(const std::string& n)
    {
        auto it = loc.find(n);
        if (it != loc.end())
            return it->second;
        GLint l = glGetUniformLocation(id, n.c_str());
        loc[n] = l;
        return l;
    }
};

void setMat4(GLint l, const Mat4& m)
{
    float f[16];
    for (int i = 0; i < 16; ++i)
        f[i] = float(m.val[i]);
    glUniformMatrix4fv(l, 1, GL_TRUE, f);  // row-major
}
void setMat3(GLint l, const Mat3& m)
{
    float f[9];
    for (int i = 0; i < 9; ++i)
        f[i] = float(m.val[i]);
    glUniformMatrix3fv(l, 1, GL_TRUE, f);
}

const char* kVS = R"(#version 450 core
layout(location=0) in vec3 aPos; layout(location=1) in vec3 aNrm; layout(location=2) in vec2 aUV;
uniform mat4 uModel; uniform mat3 uNormalMat; uniform mat4 uView; uniform mat4 uProj;
out vec3 vWorld; out vec3 vNrm; out vec2 vUV; out vec3 vView;
void main() {
  vec4 w = uModel * vec4(aPos, 1.0);
  vWorld = w.xyz; vNrm = uNormalMat * aNrm; vUV = aUV;
  vec4 v = uView * w; vView = v.xyz;
  gl_Position = uProj * v;
})";

const char* kGeomFS = R"(#version 450 core
in vec3 vWorld; in vec3 vNrm; in vec2 vUV; in vec3 vView;
uniform mat4 uView; uniform uint uId; uniform bool uAlphaTest; uniform sampler2D uTex;
layout(location=0) out float oDepth; layout(location=1) out uint oId; layout(location=2) out vec4 oNrm;
void main() {
  if (uAlphaTest && texture(uTex, vUV).a < 0.5) discard;
  oDepth = vView.z;
  oId = uId;
  vec3 n = mat3(uView) * vNrm;
  float nl = dot(n, n);
  n = nl > 1e-20 ? n * inversesqrt(nl) : -normalize(vView);
  if (dot(n, vView) > 0.0) n = -n;
  oNrm = vec4(n, 1.0);
})";

const char* kShadowVS = R"(#version 450 core
layout(location=0) in vec3 aPos; layout(location=2) in vec2 aUV;
uniform mat4 uModel; uniform mat4 uLightVP; out vec2 vUV;
void main() { vUV = aUV; gl_Position = uLightVP * (uModel * vec4(aPos, 1.0)); })";
const char* kShadowFS = R"(#version 450 core
in vec2 vUV; uniform bool uAlphaTest; uniform sampler2D uTex;
void main() { if (uAlphaTest && texture(uTex, vUV).a < 0.5) discard; })";

const char* kQuadVS = R"(#version 450 core
void main() { vec2 p = vec2((gl_VertexID << 1) & 2, gl_VertexID & 2); gl_Position = vec4(p * 2.0 - 1.0, 0.0, 1.0); })";

const char* kSsaoFS = R"(#version 450 core
uniform sampler2D uDepth; uniform sampler2D uNrm; uniform vec4 uK; uniform float uRadius;
out float oAO;
float hash(vec2 p) { return fract(sin(dot(p, vec2(12.9898, 78.233))) * 43758.5453); }
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy);
  float z = texelFetch(uDepth, px, 0).r;
  if (z <= 0.0) { oAO = 1.0; return; }
  vec2 uv = gl_FragCoord.xy - 0.5;
  vec3 P = vec3((uv.x - uK.z) / uK.x * z, (uv.y - uK.w) / uK.y * z, z);
  vec3 N = texelFetch(uNrm, px, 0).xyz;
  float a = hash(vec2(px % 4)) * 6.2831853;
  vec3 r = vec3(cos(a), sin(a), 0.0);
  vec3 T = normalize(r - N * dot(r, N)); vec3 B = cross(N, T);
  ivec2 size = textureSize(uDepth, 0);
  float occ = 0.0; const int NS = 12;
  for (int i = 0; i < NS; ++i) {
    float fi = float(i);
    float ph = fi * 2.39996323, ct = sqrt(1.0 - (fi + 0.5) / float(NS));
    float st = sqrt(1.0 - ct * ct);
    float s = mix(0.15, 1.0, ((fi + 0.5) / float(NS)) * ((fi + 0.5) / float(NS)));
    vec3 k = vec3(cos(ph) * st, sin(ph) * st, ct) * s * uRadius;
    vec3 S = P + T * k.x + B * k.y + N * k.z;
    if (S.z <= 0.05) continue;
    ivec2 q = ivec2(floor(vec2(uK.x * S.x / S.z + uK.z, uK.y * S.y / S.z + uK.w) + 0.5));
    if (q.x < 0 || q.y < 0 || q.x >= size.x || q.y >= size.y) continue;
    float zs = texelFetch(uDepth, q, 0).r;
    if (zs <= 0.0) continue;
    float range = smoothstep(0.0, 1.0, uRadius / abs(z - zs));
    occ += (zs < S.z - 0.02 ? 1.0 : 0.0) * range;
  }
  oAO = 1.0 - occ / float(NS);
})";

const char* kBlurFS = R"(#version 450 core
uniform sampler2D uAO; uniform sampler2D uDepth; out float oAO;
void main() {
  ivec2 px = ivec2(gl_FragCoord.xy); ivec2 sz = textureSize(uAO, 0);
  float z0 = texelFetch(uDepth, px, 0).r; float s = 0.0, w = 0.0;
  for (int y = -2; y <= 1; ++y) for (int x = -2; x <= 1; ++x) {
    ivec2 q = clamp(px + ivec2(x, y), ivec2(0), sz - 1);
    float z = texelFetch(uDepth, q, 0).r;
    float wt = (z0 <= 0.0 || abs(z - z0) < 0.05 * z0) ? 1.0 : 0.0;
    s += texelFetch(uAO, q, 0).r * wt; w += wt;
  }
  oAO = w > 0.0 ? s / w : 1.0;
})";

const char* kSkyFS = R"(#version 450 core
uniform vec4 uK; uniform mat3 uRwc; uniform bool uHasHdri; uniform sampler2D uHdri; uniform float uYaw;
uniform vec3 uSky; uniform float uSkyScale; out vec4 oColor;
void main() {
  vec2 uv = gl_FragCoord.xy - 0.5;
  vec3 d = normalize(uRwc * vec3((uv.x - uK.z) / uK.x, (uv.y - uK.w) / uK.y, 1.0));
  vec3 c;
  if (uHasHdri) {
    float phi = atan(d.y, d.x) + uYaw, th = acos(clamp(d.z, -1.0, 1.0));
    c = textureLod(uHdri, vec2(phi / 6.2831853 + 0.5, th / 3.14159265), 0.0).rgb;
  } else {
    c = mix(vec3(0.35, 0.33, 0.3), uSky, smoothstep(-0.1, 0.3, d.z));
  }
  oColor = vec4(c * uSkyScale, 1.0);
})";

const char* kMainFS = R"(
in vec3 vWorld; in vec3 vNrm; in vec2 vUV; in vec3 vView;
uniform vec3 uKd; uniform vec3 uKs; uniform vec3 uKe; uniform float uNs; uniform float uOpacity;
uniform bool uHasTex; uniform bool uAlphaTest; uniform sampler2D uTex;
uniform int uNumLights; uniform vec3 uLightPos[MAX_LIGHTS]; uniform vec3 uLightCol[MAX_LIGHTS]; uniform mat4 uLightVP[MAX_LIGHTS];
uniform sampler2DArrayShadow uShadow;
uniform int uLightShadow[MAX_LIGHTS]; uniform vec3 uAmbSky; uniform vec3 uAmbGround;
uniform sampler2D uAO; uniform bool uUseAO; uniform vec3 uCamPos; uniform float uShadowTexel;
out vec4 oColor;
float shadowAt(int i, vec3 w, vec3 n) {
  vec4 p = uLightVP[i] * vec4(w + n * 0.015, 1.0);
  if (p.w <= 0.0) return 1.0;
  p.xyz /= p.w;
  vec2 t = p.xy * 0.5 + 0.5;
  if (t.x < 0.0 || t.y < 0.0 || t.x > 1.0 || t.y > 1.0 || p.z > 1.0) return 1.0;
  return texture(uShadow, vec4(t, float(i), p.z - 0.0005));  // hardware 2x2 PCF
}
void main() {
  vec4 tex = uHasTex ? texture(uTex, vUV) : vec4(1.0);
#ifdef ALPHA_TEST
  if (uAlphaTest && tex.a < 0.5) discard;
#endif
  vec3 albedo = uHasTex ? tex.rgb : uKd;
  float nl = dot(vNrm, vNrm);
  vec3 N = nl > 1e-20 ? vNrm * inversesqrt(nl) : vec3(0.0, 0.0, 1.0);
  vec3 V = normalize(uCamPos - vWorld);
  if (dot(N, V) < 0.0) N = -N;
  vec3 col = vec3(0.0);
  for (int i = 0; i < NUM_LIGHTS; ++i) {
    vec3 L = uLightPos[i] - vWorld; float d2 = dot(L, L); L *= inversesqrt(d2);
    float ndl = max(dot(N, L), 0.0);
#ifdef SHADOWS
    float sh = shadowAt(i, vWorld, N);
#else
    float sh = 1.0;
#endif
    vec3 H = normalize(L + V);
    float spec = pow(max(dot(N, H), 1e-6), uNs) * (uNs + 8.0) / 25.0;
    vec3 ks = min(uKs, vec3(0.6));
    col += uLightCol[i] * (sh * ndl / (d2 + 0.25)) * (albedo * (1.0 - ks) + ks * spec);
  }
  float ao = uUseAO ? texelFetch(uAO, ivec2(gl_FragCoord.xy), 0).r : 1.0;
  vec3 amb = mix(uAmbGround, uAmbSky, N.z * 0.5 + 0.5);
  col += albedo * amb * ao;
  col *= mix(1.0, ao, 0.5);
  col += uKe * 4.0;
  oColor = vec4(col, uOpacity * tex.a);
})";

struct GpuMesh
{
    GLuint vao = 0, vbo = 0, ebo = 0;
    std::vector<GLuint> textures;
    bool used = false;
};

}  // namespace

struct Renderer::Impl
{
    EGLDisplay dpy = EGL_NO_DISPLAY;
    EGLContext ctx = EGL_NO_CONTEXT;
    RenderSettings rs;
    int W = 0, H = 0;
    Program geom, shadow, ssao, blur, sky;
    std::map<int, Program> mains;  // key: lights * 4 + shadows * 2 + alpha
    Program& mainProgram(int lights, bool shadows, bool alpha)
    {
        int key = lights * 4 + (shadows ? 2 : 0) + (alpha ? 1 : 0);
        auto it = mains.find(key);
        if (it != mains.end())
            return it->second;
        std::string defs = "#version 450 core\n#define NUM_LIGHTS " + std::to_string(lights) +
                           "\n#define MAX_LIGHTS " + std::to_string(kMaxLights) + "\n";
        if (shadows)
            defs += "#define SHADOWS 1\n";
        if (alpha)
            defs += "#define ALPHA_TEST 1\n";
        Program& p = mains[key];
        p.build(kVS, defs + kMainFS);
        return p;
    }
    std::vector<size_t> order;  // draw order (front to back, room shell last)
    GLuint shadowArr = 0;
    GLuint emptyVao = 0;
    // geometry pass
    GLuint gFbo = 0, gDepthTex = 0, gIdTex = 0, gNrmTex = 0, gZ = 0;
    // ssao
    GLuint aoFbo = 0, aoTex = 0, aoFbo2 = 0, aoTex2 = 0;
    // main pass
    GLuint mFbo = 0, mColor = 0, mZ = 0, rFbo = 0, rColor = 0;
    // shadows
    GLuint sFbo = 0;
    std::vector<Mat4> lightVP;
    GLuint whiteTex = 0, hdriTex = 0;
    int hdriLoaded = -2;
    std::unordered_map<const Mesh*, GpuMesh> gpu;
    std::vector<std::shared_ptr<Mesh>> keepAlive;
    const Scene* scene = nullptr;
    Scene sceneCopy;
    Mat4 proj;

    void makeCurrent()
    {
        if (eglGetCurrentContext() != ctx)
            eglMakeCurrent(dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, ctx);
    }
    GpuMesh& upload(const std::shared_ptr<Mesh>& m)
    {
        auto it = gpu.find(m.get());
        if (it != gpu.end())
            return it->second;
        GpuMesh g;
        glGenVertexArrays(1, &g.vao);
        glBindVertexArray(g.vao);
        glGenBuffers(1, &g.vbo);
        glBindBuffer(GL_ARRAY_BUFFER, g.vbo);
        glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(m->vertices.size() * sizeof(float)), m->vertices.data(),
                     GL_STATIC_DRAW);
        glGenBuffers(1, &g.ebo);
        glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, g.ebo);
        glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(m->indices.size() * sizeof(uint32_t)),
                     m->indices.data(), GL_STATIC_DRAW);
        for (int a = 0; a < 3; ++a)
            glEnableVertexAttribArray(GLuint(a));
        glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<void*>(0));
        glVertexAttribPointer(1, 3, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<void*>(12));
        glVertexAttribPointer(2, 2, GL_FLOAT, GL_FALSE, 32, reinterpret_cast<void*>(24));
        glBindVertexArray(0);
        for (const cv::Mat& img : m->textures)
        {
            cv::Mat rgba;
            if (img.channels() == 4)
                cv::cvtColor(img, rgba, cv::COLOR_BGRA2RGBA);
            else
                cv::cvtColor(img, rgba, cv::COLOR_BGR2RGBA);
            GLuint t;
            glGenTextures(1, &t);
            glBindTexture(GL_TEXTURE_2D, t);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_SRGB8_ALPHA8, rgba.cols, rgba.rows, 0, GL_RGBA,
                         GL_UNSIGNED_BYTE, rgba.ptr());
            glGenerateMipmap(GL_TEXTURE_2D);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_NEAREST);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
            g.textures.push_back(t);
        }
        keepAlive.push_back(m);
        return gpu.emplace(m.get(), g).first->second;
    }
    void release(GpuMesh& g)
    {
        glDeleteVertexArrays(1, &g.vao);
        glDeleteBuffers(1, &g.vbo);
        glDeleteBuffers(1, &g.ebo);
        if (!g.textures.empty())
            glDeleteTextures(GLsizei(g.textures.size()), g.textures.data());
    }
    void sortFor(const Mat4& pose)
    {
        const Vec3 c(pose(0, 3), pose(1, 3), pose(2, 3));
        std::vector<std::pair<double, size_t>> k;
        for (size_t i = 0; i < scene->instances.size(); ++i)
        {
            const Instance& in = scene->instances[i];
            double d = in.item < 0 ? 1e6 + double(i) : cv::norm(in.center - c);
            k.push_back({d, i});
        }
        std::sort(k.begin(), k.end());
        order.clear();
        for (auto& x : k)
            order.push_back(x.second);
    }
    // mode 0: geometry, 1: shadow, 2: main opaque, 3: main transparent, 4: main alpha-tested
    void drawScene(Program& p, int mode)
    {
        if (order.size() != scene->instances.size())
        {
            order.resize(scene->instances.size());
            for (size_t i = 0; i < order.size(); ++i)
                order[i] = i;
        }
        for (size_t oi : order)
        {
            const Instance& in = scene->instances[oi];
            if (!in.mesh || (mode == 1 && !in.castShadow))
                continue;
            GpuMesh& g = gpu.at(in.mesh.get());
            setMat4(p.u("uModel"), in.model);
            if (mode != 1)
            {
                Mat3 R(in.model(0, 0), in.model(0, 1), in.model(0, 2), in.model(1, 0), in.model(1, 1),
                       in.model(1, 2), in.model(2, 0), in.model(2, 1), in.model(2, 2));
                setMat3(p.u("uNormalMat"), R.inv().t());
            }
            if (mode == 0)
                glUniform1ui(p.u("uId"), in.id);
            glBindVertexArray(g.vao);
            for (const MeshGroup& grp : in.mesh->groups)
            {
                const Material& mat = in.mesh->materials[size_t(grp.material)];
                bool transparent = mat.opacity < 0.95f;
                bool hasTex0 = mat.texture >= 0 && size_t(mat.texture) < g.textures.size();
                bool cut = hasTex0 && mat.alphaTest;
                if (mode == 2 && (transparent || cut))
                    continue;
                if (mode == 4 && (transparent || !cut))
                    continue;
                if (mode == 3 && !transparent)
                    continue;
                if ((mode == 0 || mode == 1) && mat.opacity < 0.5f)
                    continue;
                bool hasTex = mat.texture >= 0 && size_t(mat.texture) < g.textures.size();
                glActiveTexture(GL_TEXTURE0);
                glBindTexture(GL_TEXTURE_2D, hasTex ? g.textures[size_t(mat.texture)] : whiteTex);
                glUniform1i(p.u("uAlphaTest"), hasTex && mat.alphaTest ? 1 : 0);
                if (mode >= 2)
                {
                    glUniform1i(p.u("uHasTex"), hasTex ? 1 : 0);
                    glUniform3f(p.u("uKd"), std::pow(std::max(mat.kd[0], 0.f), 2.2f),
                                std::pow(std::max(mat.kd[1], 0.f), 2.2f),
                                std::pow(std::max(mat.kd[2], 0.f), 2.2f));
                    glUniform3f(p.u("uKs"), mat.ks[0], mat.ks[1], mat.ks[2]);
                    glUniform3f(p.u("uKe"), mat.ke[0], mat.ke[1], mat.ke[2]);
                    glUniform1f(p.u("uNs"), mat.ns);
                    glUniform1f(p.u("uOpacity"), transparent ? std::max(mat.opacity, 0.15f) : 1.f);
                }
                glDrawElements(GL_TRIANGLES, GLsizei(grp.count), GL_UNSIGNED_INT,
                               reinterpret_cast<void*>(size_t(grp.first) * sizeof(uint32_t)));
            }
        }
        glBindVertexArray(0);
    }
};

static GLuint makeTex(GLenum internal, int w, int h, GLenum filter = GL_NEAREST)
{
    GLuint t;
    glGenTextures(1, &t);
    glBindTexture(GL_TEXTURE_2D, t);
    glTexStorage2D(GL_TEXTURE_2D, 1, internal, w, h);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GLint(filter));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GLint(filter));
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    return t;
}

static void checkFbo(const char* what)
{
    GLenum st = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    if (st != GL_FRAMEBUFFER_COMPLETE)
        throw std::runtime_error(std::string("incomplete framebuffer: ") + what);
}

bool Renderer::available(std::string* why)
{
    std::string w;
    EGLDisplay d = eglDisplay(&w);
    if (why)
        *why = w;
    return d != EGL_NO_DISPLAY;
}

Renderer::Renderer(const Intrinsics& K, const RenderSettings& rs) : K_(K), impl_(new Impl)
{
    Impl& I = *impl_;
    I.rs = rs;
    I.W = K.width;
    I.H = K.height;
    std::string why;
    I.dpy = eglDisplay(&why);
    if (I.dpy == EGL_NO_DISPLAY)
        throw std::runtime_error(why);
    if (!eglBindAPI(EGL_OPENGL_API))
        throw std::runtime_error(std::string("eglBindAPI(OpenGL) failed; ") + kInstall);
    const EGLint attrs[] = {EGL_CONTEXT_MAJOR_VERSION,
                            4,
                            EGL_CONTEXT_MINOR_VERSION,
                            5,
                            EGL_CONTEXT_OPENGL_PROFILE_MASK,
                            EGL_CONTEXT_OPENGL_CORE_PROFILE_BIT,
                            EGL_NONE};
    I.ctx = eglCreateContext(I.dpy, EGL_NO_CONFIG_KHR, EGL_NO_CONTEXT, attrs);
    if (I.ctx == EGL_NO_CONTEXT)
        throw std::runtime_error(std::string("cannot create an OpenGL 4.5 core context (configless); ") +
                                 kInstall);
    I.makeCurrent();

    I.geom.build(kVS, kGeomFS);
    I.shadow.build(kShadowVS, kShadowFS);
    I.ssao.build(kQuadVS, kSsaoFS);
    I.blur.build(kQuadVS, kBlurFS);
    I.sky.build(kQuadVS, kSkyFS);
    I.mainProgram(1, rs.shadows, false);
    glGenVertexArrays(1, &I.emptyVao);
    glClipControl(GL_LOWER_LEFT, GL_ZERO_TO_ONE);
    glDisable(GL_CULL_FACE);
    glDisable(GL_DITHER);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);

    const int W = I.W, H = I.H;
    // Geometry pass targets.
    I.gDepthTex = makeTex(GL_R32F, W, H);
    I.gIdTex = makeTex(GL_R32UI, W, H);
    I.gNrmTex = makeTex(GL_RGBA16F, W, H);
    I.gZ = makeTex(GL_DEPTH_COMPONENT32F, W, H);
    glGenFramebuffers(1, &I.gFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, I.gFbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, I.gDepthTex, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT1, GL_TEXTURE_2D, I.gIdTex, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT2, GL_TEXTURE_2D, I.gNrmTex, 0);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_TEXTURE_2D, I.gZ, 0);
    const GLenum bufs[] = {GL_COLOR_ATTACHMENT0, GL_COLOR_ATTACHMENT1, GL_COLOR_ATTACHMENT2};
    glDrawBuffers(3, bufs);
    checkFbo("geometry");
    // SSAO.
    I.aoTex = makeTex(GL_R16F, W, H);
    glGenFramebuffers(1, &I.aoFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, I.aoFbo);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, I.aoTex, 0);
    checkFbo("ssao");
    I.aoTex2 = makeTex(GL_R16F, W, H);
    glGenFramebuffers(1, &I.aoFbo2);
    glBindFramebuffer(GL_FRAMEBUFFER, I.aoFbo2);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, I.aoTex2, 0);
    checkFbo("ssao blur");
    // Main multisampled pass + resolve target.
    const int samples = std::max(1, rs.msaa);
    glGenRenderbuffers(1, &I.mColor);
    glBindRenderbuffer(GL_RENDERBUFFER, I.mColor);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA16F, W, H);
    glGenRenderbuffers(1, &I.mZ);
    glBindRenderbuffer(GL_RENDERBUFFER, I.mZ);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT32F, W, H);
    glGenFramebuffers(1, &I.mFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, I.mFbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, I.mColor);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, I.mZ);
    checkFbo("main");
    glGenRenderbuffers(1, &I.rColor);
    glBindRenderbuffer(GL_RENDERBUFFER, I.rColor);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA32F, W, H);
    glGenFramebuffers(1, &I.rFbo);
    glBindFramebuffer(GL_FRAMEBUFFER, I.rFbo);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, I.rColor);
    checkFbo("resolve");
    // Shadow maps.
    glGenFramebuffers(1, &I.sFbo);
    glGenTextures(1, &I.shadowArr);
    glBindTexture(GL_TEXTURE_2D_ARRAY, I.shadowArr);
    glTexStorage3D(GL_TEXTURE_2D_ARRAY, 1, GL_DEPTH_COMPONENT32F, rs.shadowSize, rs.shadowSize, kMaxLights);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_COMPARE_MODE, GL_COMPARE_REF_TO_TEXTURE);
    glTexParameteri(GL_TEXTURE_2D_ARRAY, GL_TEXTURE_COMPARE_FUNC, GL_LEQUAL);
    I.lightVP.assign(kMaxLights, Mat4::eye());
    const uint8_t white[4] = {255, 255, 255, 255};
    glGenTextures(1, &I.whiteTex);
    glBindTexture(GL_TEXTURE_2D, I.whiteTex);
    glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, 1, 1, 0, GL_RGBA, GL_UNSIGNED_BYTE, white);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (glGetError() != GL_NO_ERROR)
        throw std::runtime_error("OpenGL error during renderer setup");

    // Reversed-Z projection from the intrinsics (view frame = OpenCV camera frame).
    const double n = 0.02;
    I.proj = Mat4(2 * K.fx / W, 0, 2 * (K.cx + 0.5) / W - 1, 0, 0, 2 * K.fy / H, 2 * (K.cy + 0.5) / H - 1, 0,
                  0, 0, 0, n, 0, 0, 1, 0);
}

Renderer::~Renderer()
{
    if (!impl_)
        return;
    Impl& I = *impl_;
    if (I.ctx != EGL_NO_CONTEXT)
    {
        I.makeCurrent();
        for (auto& kv : I.gpu)
            I.release(kv.second);
        eglMakeCurrent(I.dpy, EGL_NO_SURFACE, EGL_NO_SURFACE, EGL_NO_CONTEXT);
        eglDestroyContext(I.dpy, I.ctx);
    }
}

std::string Renderer::glRenderer() const
{
    impl_->makeCurrent();
    const char* r = reinterpret_cast<const char*>(glGetString(GL_RENDERER));
    const char* v = reinterpret_cast<const char*>(glGetString(GL_VERSION));
    return std::string(r ? r : "?") + " / " + (v ? v : "?");
}

// Light "camera": looks along `forward` (OpenCV-style frame), perspective with depth in [0, 1].
static Mat4 lightViewProj(const Vec3& pos, const Vec3& forward, double fovDeg, double nearZ, double farZ)
{
    Vec3 z = forward / cv::norm(forward);
    Vec3 helper = std::abs(z[2]) > 0.9 ? Vec3(1, 0, 0) : Vec3(0, 0, 1);
    Vec3 x = z.cross(helper);
    x /= cv::norm(x);
    Vec3 y = z.cross(x);
    Mat4 view(x[0], x[1], x[2], -x.dot(pos), y[0], y[1], y[2], -y.dot(pos), z[0], z[1], z[2], -z.dot(pos), 0,
              0, 0, 1);
    double t = 1.0 / std::tan(fovDeg * CV_PI / 360.0);
    double a = farZ / (farZ - nearZ), b = -farZ * nearZ / (farZ - nearZ);
    Mat4 P(t, 0, 0, 0, 0, t, 0, 0, 0, 0, a, b, 0, 0, 1, 0);
    return P * view;
}

// A sun's shadow "camera": orthographic over focus +- radius (metres), looking along -direction,
// depth in [0, 1] over 300 m around the focus (keeps the shader's fixed depth bias at ~0.15 m).
static Mat4 sunViewProj(const Vec3& direction, const Vec3& focus, double radius)
{
    const Vec3 toSun = direction / cv::norm(direction), z = -toSun;
    const double back = 150, nearZ = 1, farZ = 300;
    const Vec3 eye = focus + toSun * back;
    Vec3 x = z.cross(std::abs(z[2]) > 0.9 ? Vec3(1, 0, 0) : Vec3(0, 0, 1));
    x /= cv::norm(x);
    const Vec3 y = z.cross(x);
    const double s = 1.0 / radius, a = 1.0 / (farZ - nearZ), b = -nearZ / (farZ - nearZ);
    return Mat4(s * x[0], s * x[1], s * x[2], -s * x.dot(eye), s * y[0], s * y[1], s * y[2], -s * y.dot(eye),
                a * z[0], a * z[1], a * z[2], -a * z.dot(eye) + b, 0, 0, 0, 1);
}

void Renderer::setScene(const Scene& scene, Library* lib)
{
    setScene(scene, [lib](int i) { return lib ? lib->hdri(i) : cv::Mat(); });
}

void Renderer::setScene(const Scene& scene, const std::function<cv::Mat(int)>& hdriImage)
{
    Impl& I = *impl_;
    I.makeCurrent();
    I.sceneCopy = scene;
    I.scene = &I.sceneCopy;
    I.order.clear();
    for (auto& kv : I.gpu)
        kv.second.used = false;
    for (const Instance& in : I.scene->instances)
        if (in.mesh)
            I.upload(in.mesh).used = true;
    // Evict meshes not used by this scene when the cache grows large.
    if (I.gpu.size() > 400)
    {
        for (auto it = I.gpu.begin(); it != I.gpu.end();)
        {
            if (!it->second.used)
            {
                I.release(it->second);
                it = I.gpu.erase(it);
            }
            else
                ++it;
        }
        std::vector<std::shared_ptr<Mesh>> keep;
        for (auto& m : I.keepAlive)
            if (I.gpu.count(m.get()))
                keep.push_back(m);
        I.keepAlive.swap(keep);
    }
    // HDRI for the window views.
    if (hdriImage && scene.hdri >= 0 && I.hdriLoaded != scene.hdri)
    {
        cv::Mat h = hdriImage(scene.hdri);
        if (!h.empty())
        {
            if (!I.hdriTex)
                glGenTextures(1, &I.hdriTex);
            glBindTexture(GL_TEXTURE_2D, I.hdriTex);
            glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
            glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB16F, h.cols, h.rows, 0, GL_RGB, GL_FLOAT, h.ptr());
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
            glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
            I.hdriLoaded = scene.hdri;
        }
    }
    // Shadow maps: one perspective map per light, looking down from the ceiling or into the room.
    if (!I.rs.shadows)
        return;
    glUseProgram(I.shadow.id);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_LESS);
    glEnable(GL_POLYGON_OFFSET_FILL);
    glPolygonOffset(1.5f, 2.0f);
    glBindFramebuffer(GL_FRAMEBUFFER, I.sFbo);
    glViewport(0, 0, I.rs.shadowSize, I.rs.shadowSize);
    const Vec3 centre(scene.roomW / 2, scene.roomL / 2, 0.8);
    for (size_t i = 0; i < std::min<size_t>(kMaxLights, scene.lights.size()); ++i)
    {
        const Light& L = scene.lights[i];
        if (!L.shadow)
            continue;
        if (L.directional)
            I.lightVP[i] = sunViewProj(L.position, scene.shadowFocus, scene.shadowRadius);
        else
        {
            Vec3 fwd = centre - L.position;
            if (L.position[2] > scene.roomH - 0.6)
                fwd = Vec3(0.001, 0.0007, -1);
            I.lightVP[i] = lightViewProj(L.position, fwd, 125.0, 0.05, 20.0);
        }
        glFramebufferTextureLayer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, I.shadowArr, 0, GLint(i));
        glDrawBuffer(GL_NONE);
        glClearDepth(1.0);
        glClear(GL_DEPTH_BUFFER_BIT);
        setMat4(I.shadow.u("uLightVP"), I.lightVP[i]);
        glUniform1i(I.shadow.u("uTex"), 0);
        I.drawScene(I.shadow, 1);
    }
    glDisable(GL_POLYGON_OFFSET_FILL);
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

static Mat4 viewFromPose(const Mat4& T)
{
    Mat3 R(T(0, 0), T(0, 1), T(0, 2), T(1, 0), T(1, 1), T(1, 2), T(2, 0), T(2, 1), T(2, 2));
    Vec3 t(T(0, 3), T(1, 3), T(2, 3));
    Mat3 Rt = R.t();
    Vec3 ti = -(Rt * t);
    return Mat4(Rt(0, 0), Rt(0, 1), Rt(0, 2), ti[0], Rt(1, 0), Rt(1, 1), Rt(1, 2), ti[1], Rt(2, 0), Rt(2, 1),
                Rt(2, 2), ti[2], 0, 0, 0, 1);
}

void Renderer::renderGeometry(const Mat4& pose, RenderOutput& out)
{
    Impl& I = *impl_;
    if (!I.scene)
        throw std::runtime_error("Renderer: setScene first");
    I.makeCurrent();
    const Mat4 view = viewFromPose(pose);
    I.sortFor(pose);
    glBindFramebuffer(GL_FRAMEBUFFER, I.gFbo);
    glViewport(0, 0, I.W, I.H);
    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);
    const float zero[4] = {0, 0, 0, 0};
    const GLuint zeroU[4] = {0, 0, 0, 0};
    glClearBufferfv(GL_COLOR, 0, zero);
    glClearBufferuiv(GL_COLOR, 1, zeroU);
    glClearBufferfv(GL_COLOR, 2, zero);
    glClearDepth(0.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    glUseProgram(I.geom.id);
    setMat4(I.geom.u("uView"), view);
    setMat4(I.geom.u("uProj"), I.proj);
    glUniform1i(I.geom.u("uTex"), 0);
    I.drawScene(I.geom, 0);
    out.depth.create(I.H, I.W, CV_32F);
    out.instance.create(I.H, I.W, CV_32S);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, I.W, I.H, GL_RED, GL_FLOAT, out.depth.ptr());
    glReadBuffer(GL_COLOR_ATTACHMENT1);
    glReadPixels(0, 0, I.W, I.H, GL_RED_INTEGER, GL_UNSIGNED_INT, out.instance.ptr());
    if (glGetError() != GL_NO_ERROR)
        throw std::runtime_error("OpenGL error in the geometry pass");
}

void Renderer::renderColor(const Mat4& pose, RenderOutput& out)
{
    Impl& I = *impl_;
    if (!I.scene)
        throw std::runtime_error("Renderer: setScene first");
    I.makeCurrent();
    const Scene& S = *I.scene;
    const Mat4 view = viewFromPose(pose);
    const cv::Vec4f K(float(K_.fx), float(K_.fy), float(K_.cx), float(K_.cy));
    glDisable(GL_DEPTH_TEST);
    glDisable(GL_BLEND);
    glBindVertexArray(I.emptyVao);
    if (I.rs.ssao)
    {
        glBindFramebuffer(GL_FRAMEBUFFER, I.aoFbo);
        glViewport(0, 0, I.W, I.H);
        glUseProgram(I.ssao.id);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, I.gDepthTex);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_2D, I.gNrmTex);
        glUniform1i(I.ssao.u("uDepth"), 0);
        glUniform1i(I.ssao.u("uNrm"), 1);
        glUniform4f(I.ssao.u("uK"), K[0], K[1], K[2], K[3]);
        glUniform1f(I.ssao.u("uRadius"), 0.35f);
        glDrawArrays(GL_TRIANGLES, 0, 3);
        glBindFramebuffer(GL_FRAMEBUFFER, I.aoFbo2);
        glUseProgram(I.blur.id);
        glActiveTexture(GL_TEXTURE0);
        glBindTexture(GL_TEXTURE_2D, I.aoTex);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_2D, I.gDepthTex);
        glUniform1i(I.blur.u("uAO"), 0);
        glUniform1i(I.blur.u("uDepth"), 1);
        glDrawArrays(GL_TRIANGLES, 0, 3);
    }
    // Background (window views), then opaque, then transparent geometry.
    glBindFramebuffer(GL_FRAMEBUFFER, I.mFbo);
    glViewport(0, 0, I.W, I.H);
    glUseProgram(I.sky.id);
    Mat3 Rwc(pose(0, 0), pose(0, 1), pose(0, 2), pose(1, 0), pose(1, 1), pose(1, 2), pose(2, 0), pose(2, 1),
             pose(2, 2));
    setMat3(I.sky.u("uRwc"), Rwc);
    glUniform4f(I.sky.u("uK"), K[0], K[1], K[2], K[3]);
    bool hdri = S.hdri >= 0 && I.hdriLoaded == S.hdri;
    glUniform1i(I.sky.u("uHasHdri"), hdri ? 1 : 0);
    glActiveTexture(GL_TEXTURE0);
    glBindTexture(GL_TEXTURE_2D, hdri ? I.hdriTex : I.whiteTex);
    glUniform1i(I.sky.u("uHdri"), 0);
    glUniform1f(I.sky.u("uYaw"), float(S.hdriYaw));
    glUniform3f(I.sky.u("uSky"), S.skyColor[0], S.skyColor[1], S.skyColor[2]);
    glUniform1f(I.sky.u("uSkyScale"), hdri ? 2.0f : 1.5f);
    glDrawArrays(GL_TRIANGLES, 0, 3);

    glEnable(GL_DEPTH_TEST);
    glDepthFunc(GL_GREATER);
    glDepthMask(GL_TRUE);
    glClearDepth(0.0);
    glClear(GL_DEPTH_BUFFER_BIT);
    I.sortFor(pose);
    auto setup = [&](Program& P) {
        glUseProgram(P.id);
        setMat4(P.u("uView"), view);
        setMat4(P.u("uProj"), I.proj);
        glUniform3f(P.u("uCamPos"), float(pose(0, 3)), float(pose(1, 3)), float(pose(2, 3)));
        const int nl = int(std::min<size_t>(kMaxLights, S.lights.size()));
        glUniform1i(P.u("uNumLights"), nl);
        for (int i = 0; i < nl; ++i)
        {
            const std::string s = "[" + std::to_string(i) + "]";
            const Light& L = S.lights[size_t(i)];
            glUniform3f(P.u("uLightPos" + s), float(L.position[0]), float(L.position[1]),
                        float(L.position[2]));
            glUniform3f(P.u("uLightCol" + s), L.color[0] * L.intensity, L.color[1] * L.intensity,
                        L.color[2] * L.intensity);
            glUniform1i(P.u("uLightShadow" + s), (L.shadow && I.rs.shadows) ? 1 : 0);
            setMat4(P.u("uLightVP" + s), I.lightVP[size_t(i)]);
        }
        glActiveTexture(GL_TEXTURE2);
        glBindTexture(GL_TEXTURE_2D_ARRAY, I.shadowArr);
        glUniform1i(P.u("uShadow"), 2);
        glUniform1f(P.u("uShadowTexel"), 1.f / float(I.rs.shadowSize));
        glUniform3f(P.u("uAmbSky"), S.ambientSky[0], S.ambientSky[1], S.ambientSky[2]);
        glUniform3f(P.u("uAmbGround"), S.ambientGround[0], S.ambientGround[1], S.ambientGround[2]);
        glActiveTexture(GL_TEXTURE1);
        glBindTexture(GL_TEXTURE_2D, I.aoTex2);
        glUniform1i(P.u("uAO"), 1);
        glUniform1i(P.u("uUseAO"), I.rs.ssao ? 1 : 0);
        glUniform1i(P.u("uTex"), 0);
    };
    const int nLights = int(std::min<size_t>(kMaxLights, S.lights.size()));
    Program& P = I.mainProgram(std::max(1, nLights), I.rs.shadows, false);
    Program& PA = I.mainProgram(std::max(1, nLights), I.rs.shadows, true);
    setup(P);
    I.drawScene(P, 2);
    setup(PA);
    I.drawScene(PA, 4);
    setup(P);
    glEnable(GL_BLEND);
    glBlendFunc(GL_SRC_ALPHA, GL_ONE_MINUS_SRC_ALPHA);
    glDepthMask(GL_FALSE);
    I.drawScene(P, 3);
    glDepthMask(GL_TRUE);
    glDisable(GL_BLEND);

    glBindFramebuffer(GL_READ_FRAMEBUFFER, I.mFbo);
    glBindFramebuffer(GL_DRAW_FRAMEBUFFER, I.rFbo);
    glBlitFramebuffer(0, 0, I.W, I.H, 0, 0, I.W, I.H, GL_COLOR_BUFFER_BIT, GL_NEAREST);
    glBindFramebuffer(GL_FRAMEBUFFER, I.rFbo);
    out.color.create(I.H, I.W, CV_32FC3);
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glReadPixels(0, 0, I.W, I.H, GL_RGB, GL_FLOAT, out.color.ptr());
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    if (glGetError() != GL_NO_ERROR)
        throw std::runtime_error("OpenGL error in the colour pass");
}

}  // namespace synth
