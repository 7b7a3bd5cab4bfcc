// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
#include "precomp.hpp"
#include "file_utils.hpp"

#include <fstream>

#include <algorithm>
#include <cctype>
#include <filesystem>

namespace cv { namespace tstdepth { namespace detail {

namespace fs = std::filesystem;

bool fileExists(const std::string& path)
{
    std::error_code ec;
    return fs::is_regular_file(path, ec);
}

bool directoryExists(const std::string& path)
{
    std::error_code ec;
    return fs::is_directory(path, ec);
}

std::string joinPath(const std::string& base, const std::string& relative)
{
    const fs::path r(relative);
    if (r.is_absolute() || base.empty())
        return relative;
    return (fs::path(base) / r).lexically_normal().string();
}

std::string parentPath(const std::string& path)
{
    std::string p = fs::path(path).parent_path().string();
    return p.empty() ? std::string(".") : p;
}

std::string lowerExtension(const std::string& path)
{
    std::string e = fs::path(path).extension().string();
    std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return (char)std::tolower(c); });
    return e;
}

std::string fileStem(const std::string& path)
{
    return fs::path(path).stem().string();
}

std::string withoutExtension(const std::string& path)
{
    return fs::path(path).replace_extension().string();
}

void requireFile(const std::string& path, const std::string& what)
{
    if (!fileExists(path))
        CV_Error(Error::StsObjectNotFound, what + " not found: '" + path + "'");
}

long long bytesLeft(std::istream& in)
{
    const std::streamoff here = in.tellg();
    in.seekg(0, std::ios::end);
    const std::streamoff end = in.tellg();
    in.seekg(here);
    return here < 0 || end < here ? 0 : (long long)(end - here);
}

std::string readWholeFile(const std::string& path, const std::string& what, size_t maxBytes,
                          const std::string& tooLargeHint)
{
    std::ifstream in(path, std::ios::binary);
    if (!in)
        CV_Error(Error::StsObjectNotFound, "cannot open " + what + " '" + path + "' (missing or unreadable)");
    std::string data;
    char chunk[1 << 16];
    while (in.read(chunk, sizeof(chunk)) || in.gcount() > 0)
    {
        data.append(chunk, (size_t)in.gcount());
        if (data.size() > maxBytes)
            CV_Error(Error::StsParseError, what + " '" + path + "' is larger than " +
                                               std::to_string(maxBytes) + " bytes" + tooLargeHint);
    }
    if (in.bad())
        CV_Error(Error::StsError, "reading " + what + " '" + path + "' failed");
    return data;
}

}}}  // namespace cv::tstdepth::detail
