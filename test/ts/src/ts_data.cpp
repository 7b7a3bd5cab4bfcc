// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Test data lookup: see opencv2/ts/ts_data.hpp for the search order.
#include "opencv2/ts/ts_data.hpp"

#include <opencv2/core.hpp>

#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <sstream>

namespace fs = std::filesystem;

namespace cvtest {
namespace {

struct SubdirRegistry
{
    std::mutex mutex;
    std::vector<std::string> subdirs;  // most recent first
};

SubdirRegistry& subdirRegistry()
{
    static SubdirRegistry registry;
    return registry;
}

std::vector<std::string> registeredSubdirs()
{
    SubdirRegistry& r = subdirRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    return r.subdirs;
}

bool isWanted(const fs::path& p, bool wantDirectory)
{
    std::error_code ec;  // unreadable paths simply do not match
    return wantDirectory ? fs::is_directory(p, ec) : (fs::exists(p, ec) && !fs::is_directory(p, ec));
}

}  // namespace

void addDataSearchSubDirectory(const std::string& subdir)
{
    if (subdir.empty())
        return;
    SubdirRegistry& r = subdirRegistry();
    std::lock_guard<std::mutex> lock(r.mutex);
    r.subdirs.insert(r.subdirs.begin(), subdir);
}

namespace detail {

std::vector<std::string> dataSearchRoots(const char* compiledDefault)
{
    std::vector<std::string> roots;
    // Read on every call so a test (or a wrapper script) may change it at run time.
    if (const char* env = std::getenv("OPENCV_TEST_DATA_PATH"))
    {
        std::stringstream ss(env);
        std::string entry;
        while (std::getline(ss, entry, ':'))
            if (!entry.empty())
                roots.push_back(entry);
    }
    if (compiledDefault && *compiledDefault)
        roots.push_back(compiledDefault);
    return roots;
}

std::vector<std::string> dataSearchCandidates(const std::string& relative, const char* compiledDefault)
{
    std::vector<std::string> candidates;
    const std::vector<std::string> subdirs = registeredSubdirs();
    for (const std::string& root : dataSearchRoots(compiledDefault))
    {
        for (const std::string& sub : subdirs)
            candidates.push_back((fs::path(root) / sub / relative).string());
        candidates.push_back((fs::path(root) / relative).string());
    }
    return candidates;
}

std::string findDataImpl(const std::string& relative, bool required, bool wantDirectory,
                         const char* compiledDefault)
{
    const char* what = wantDirectory ? "findDataDirectory" : "findDataFile";
    if (fs::path(relative).is_absolute())
    {
        if (isWanted(relative, wantDirectory))
            return relative;
        if (!required)
            return std::string();
        CV_Error(cv::Error::StsObjectNotFound,
                 cv::format("cvtest::%s: absolute path '%s' does not exist", what, relative.c_str()));
    }

    const std::vector<std::string> candidates = dataSearchCandidates(relative, compiledDefault);
    for (const std::string& c : candidates)
        if (isWanted(c, wantDirectory))
            return c;
    if (!required)
        return std::string();

    std::ostringstream msg;
    msg << "cvtest::" << what << ": '" << relative << "' not found.";
    if (candidates.empty())
    {
        msg << " No data root is configured.";
    }
    else
    {
        msg << " Looked in:";
        for (const std::string& c : candidates)
            msg << "\n    " << c;
    }
    msg << "\n  Set OPENCV_TEST_DATA_PATH (colon-separated list of roots) or build the test with"
           " TSTDEPTH_TEST_DATA_DIR defined.";
    CV_Error(cv::Error::StsObjectNotFound, msg.str());
}

}  // namespace detail
}  // namespace cvtest
