// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// cvtest::findDataFile / findDataDirectory search order and failure messages.
#include <opencv2/ts.hpp>

#include <fstream>

#include "selftest_common.hpp"

namespace opencv_test { namespace {

using tsselftest::ScopedEnv;
using tsselftest::TempDir;

std::string readAll(const std::string& path)
{
    std::ifstream f(path);
    std::string line;
    std::getline(f, line);
    return line;
}

bool endsWith(const std::string& s, const std::string& suffix)
{
    return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// None of these tests may see a developer's own OPENCV_TEST_DATA_PATH.
class DataPath : public ::testing::Test
{
protected:
    ScopedEnv noEnv{"OPENCV_TEST_DATA_PATH", ""};
};

TEST(Selftest, initStatementOfCvTestMainRan)
{
    EXPECT_TRUE(tsselftest::initStatementRan);
}

TEST_F(DataPath, findsFileInMainSubdirectory)
{
    const std::string p = findDataFile("in_subdir.txt");
    EXPECT_TRUE(endsWith(p, "data/tsselftest/in_subdir.txt")) << p;
    EXPECT_EQ("found in subdir", readAll(p));
}

TEST_F(DataPath, findsFileAtRootWhenNotInSubdirectory)
{
    const std::string p = findDataFile("root_only.txt");
    EXPECT_TRUE(endsWith(p, "data/root_only.txt")) << p;
}

TEST_F(DataPath, subdirectoryWinsOverRoot)
{
    EXPECT_EQ("subdir copy", readAll(findDataFile("both.txt")));
}

TEST_F(DataPath, environmentRootsComeFirstInOrder)
{
    TempDir a, b;
    std::ofstream(b.file("both.txt")) << "from env root b\n";
    std::ofstream(a.file("other.txt")) << "only in a\n";
    ScopedEnv env("OPENCV_TEST_DATA_PATH",
                  "/nonexistent/root::" + a.path().string() + ":" + b.path().string());
    EXPECT_EQ("from env root b", readAll(findDataFile("both.txt")));
    EXPECT_EQ("only in a", readAll(findDataFile("other.txt")));
    // Not under any env root: falls back to the compiled-in TSTDEPTH_TEST_DATA_DIR.
    EXPECT_EQ("root-level file", readAll(findDataFile("root_only.txt")));
}

TEST_F(DataPath, missingRequiredFileThrowsListingEveryPlaceTried)
{
    ScopedEnv env("OPENCV_TEST_DATA_PATH", "/nonexistent/envroot");
    try
    {
        findDataFile("no/such/file.npy");
        FAIL() << "expected cv::Exception";
    }
    catch (const cv::Exception& e)
    {
        const std::string msg = e.what();
        std::cout << "  (message shown to the developer)\n" << msg << "\n";
        EXPECT_NE(std::string::npos, msg.find("'no/such/file.npy' not found"));
        EXPECT_NE(std::string::npos, msg.find("/nonexistent/envroot/tsselftest/no/such/file.npy"));
        EXPECT_NE(std::string::npos, msg.find("/nonexistent/envroot/no/such/file.npy"));
        EXPECT_NE(std::string::npos, msg.find(TSTDEPTH_TEST_DATA_DIR "/tsselftest/no/such/file.npy"));
        EXPECT_NE(std::string::npos, msg.find(TSTDEPTH_TEST_DATA_DIR "/no/such/file.npy"));
        EXPECT_NE(std::string::npos, msg.find("OPENCV_TEST_DATA_PATH"));
    }
}

TEST_F(DataPath, missingOptionalFileGivesEmptyString)
{
    EXPECT_EQ("", findDataFile("no/such/file.npy", false));
    EXPECT_EQ("", findDataDirectory("no/such/dir", false));
}

TEST_F(DataPath, directoriesAreFoundOnlyByFindDataDirectory)
{
    EXPECT_TRUE(endsWith(findDataDirectory("subdir"), "tsselftest/subdir"));
    EXPECT_EQ("", findDataFile("subdir", false));
    EXPECT_THROW(findDataDirectory("root_only.txt"), cv::Exception);
}

TEST_F(DataPath, existingAbsolutePathIsReturnedAsIs)
{
    const std::string abs = findDataFile("root_only.txt");
    EXPECT_EQ(abs, findDataFile(abs));
    EXPECT_THROW(findDataFile("/nonexistent/abs/file.txt"), cv::Exception);
}

// Run with --gtest_also_run_disabled_tests to see how a missing file fails a test.
TEST_F(DataPath, DISABLED_showsMissingFileFailure)
{
    findDataFile("no/such/file.npy");
}

}  // namespace
}  // namespace opencv_test
