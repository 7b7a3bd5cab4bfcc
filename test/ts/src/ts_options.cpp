// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// Parsing of our own command-line flags (see opencv2/ts/ts_options.hpp).
#include "opencv2/ts/ts_options.hpp"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <ostream>

namespace cvtest {

Options& options()
{
    static Options instance;
    return instance;
}

namespace detail {
namespace {

bool parseInt(const std::string& text, int minValue, int* out)
{
    if (text.empty())
        return false;
    char* end = nullptr;
    errno = 0;
    const long v = std::strtol(text.c_str(), &end, 10);
    if (errno != 0 || *end != '\0' || v < minValue || v > 1000000000L)
        return false;
    *out = static_cast<int>(v);
    return true;
}

bool parseUInt64(const std::string& text, uint64_t* out)
{
    if (text.empty() || text[0] == '-')
        return false;
    char* end = nullptr;
    errno = 0;
    const unsigned long long v = std::strtoull(text.c_str(), &end, 0);
    if (errno != 0 || *end != '\0')
        return false;
    *out = v;
    return true;
}

bool parseSeconds(const std::string& text, double* out)
{
    if (text.empty())
        return false;
    char* end = nullptr;
    errno = 0;
    const double v = std::strtod(text.c_str(), &end);
    if (errno != 0 || *end != '\0' || !(v >= 0))
        return false;
    *out = v;
    return true;
}

bool isHelpFlag(const char* arg)
{
    return !std::strcmp(arg, "--help") || !std::strcmp(arg, "-h") || !std::strcmp(arg, "-?") ||
           !std::strcmp(arg, "/?") || !std::strcmp(arg, "--gtest_help");
}

bool startsWith(const std::string& s, const char* prefix)
{
    return s.rfind(prefix, 0) == 0;
}

// Applies one "--name=value" flag of ours. Returns false on a bad value.
bool applyFlag(const std::string& name, const std::string& value, bool hasValue, Options* o,
               std::string* error)
{
    bool ok = hasValue;
    if (name == "perf_min_samples")
    {
        ok = ok && parseInt(value, 1, &o->perfMinSamples);
    }
    else if (name == "perf_max_samples")
    {
        ok = ok && parseInt(value, 1, &o->perfMaxSamples);
    }
    else if (name == "perf_time_limit")
    {
        ok = ok && parseSeconds(value, &o->perfTimeLimit);
    }
    else if (name == "perf_warmup")
    {
        ok = ok && parseInt(value, 0, &o->perfWarmup);
    }
    else if (name == "perf_threads")
    {
        ok = ok && parseInt(value, -1, &o->perfThreads);
    }
    else if (name == "perf_write_csv")
    {
        ok = ok && !value.empty();
        if (ok)
            o->perfCsvPath = value;
    }
    else if (name == "test_seed")
    {
        ok = ok && parseUInt64(value, &o->testSeed);
    }
    else
    {
        *error = "unknown flag --" + name + " (see --help)";
        return false;
    }
    if (!ok)
        *error =
            "bad value for --" + name + (hasValue ? ": '" + value + "'" : " (expected --" + name + "=VALUE)");
    return ok;
}

}  // namespace

bool applyEnvironment(Options* opts, std::string* error)
{
    if (const char* env = std::getenv("OPENCV_PERF_MIN_SAMPLES"))
    {
        if (!parseInt(env, 1, &opts->perfMinSamples))
        {
            *error = std::string("bad value for OPENCV_PERF_MIN_SAMPLES: '") + env + "'";
            return false;
        }
    }
    return true;
}

bool parseFlags(int* argc, char** argv, Options* opts, std::string* error)
{
    int kept = 1;  // argv[0] stays
    for (int i = 1; i < *argc; ++i)
    {
        const std::string arg = argv[i];
        if (isHelpFlag(argv[i]))
            opts->helpRequested = true;  // gtest prints its part of the help
        if (!startsWith(arg, "--perf_") && !startsWith(arg, "--test_"))
        {
            argv[kept++] = argv[i];
            continue;
        }
        const size_t eq = arg.find('=');
        const std::string name = arg.substr(2, eq == std::string::npos ? std::string::npos : eq - 2);
        const std::string value = eq == std::string::npos ? std::string() : arg.substr(eq + 1);
        if (!applyFlag(name, value, eq != std::string::npos, opts, error))
            return false;
    }
    *argc = kept;
    argv[kept] = nullptr;  // argv[argc] is NULL by contract; keep it so
    return true;
}

void printFlagsHelp(std::ostream& os)
{
    const Options d;
    os << "\ntstdepth test flags (removed from the command line before GoogleTest parses it):\n"
       << "  --perf_min_samples=N  at least N timed samples per perf test (default " << d.perfMinSamples
       << "; env OPENCV_PERF_MIN_SAMPLES)\n"
       << "  --perf_max_samples=N  at most N samples when the time budget is not used up (default "
       << d.perfMaxSamples << ")\n"
       << "  --perf_time_limit=S   per-test time budget in seconds; sampling stops once it is spent\n"
       << "                        and N samples are in (default " << d.perfTimeLimit << ")\n"
       << "  --perf_warmup=N       untimed iterations before sampling (default " << d.perfWarmup << ")\n"
       << "  --perf_threads=N      cv::setNumThreads(N) before the tests (default: OpenCV's choice)\n"
       << "  --perf_write_csv=PATH write the perf summary table to PATH as CSV\n"
       << "  --test_seed=N         cv::theRNG() seed at the start of every test (default " << d.testSeed
       << ")\n"
       << "Environment: OPENCV_TEST_DATA_PATH=DIR[:DIR...] data roots for cvtest::findDataFile.\n";
}

}  // namespace detail
}  // namespace cvtest
