// cvtest::readNpy / writeNpy against files written by NumPy (gen_npy_fixtures.py)
// and against damaged input.
#include <opencv2/ts.hpp>

#include <fstream>
#include <iterator>

#include "selftest_common.hpp"

namespace opencv_test {
namespace {

using tsselftest::TempDir;

// Mirrors values() in gen_npy_fixtures.py.
double value(char kind, int k) {
  if (kind == 'f') return k * 0.5 - 3.0;
  if (kind == 'u') return (k * 7) % 251;
  return (k * 7) % 251 - 125;
}

cv::Mat expectedMat(const std::vector<int>& shape, int depth, char kind) {
  cv::Mat m(static_cast<int>(shape.size()), shape.data(), CV_64F);
  for (size_t k = 0; k < m.total(); ++k) m.ptr<double>()[k] = value(kind, static_cast<int>(k));
  cv::Mat out;
  m.convertTo(out, depth);
  return out;
}

std::vector<uchar> fileBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::vector<uchar>((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
}

std::string npyFile(const std::string& name) { return findDataFile("npy/" + name + ".npy"); }

std::vector<int> shapeOf(const cv::Mat& m) { return std::vector<int>(m.size.p, m.size.p + m.dims); }

// ---- files written by NumPy -----------------------------------------------------

struct DTypeCase {
  const char* name;  // file name stem, as in gen_npy_fixtures.py
  int depth;         // what readNpy must return
};

void PrintTo(const DTypeCase& c, std::ostream* os) { *os << c.name; }

class NpyFromNumpy : public ::testing::TestWithParam<DTypeCase> {};

TEST_P(NpyFromNumpy, readsEveryShape) {
  const DTypeCase c = GetParam();
  const struct {
    const char* tag;
    std::vector<int> fileShape, matShape;
  } shapes[] = {{"1d", {5}, {5, 1}}, {"2d", {3, 4}, {3, 4}}, {"4d", {2, 3, 4, 5}, {2, 3, 4, 5}}};
  for (const auto& s : shapes) {
    SCOPED_TRACE(s.tag);
    const cv::Mat m = readNpy(npyFile(std::string(c.name) + "_" + s.tag));
    EXPECT_EQ(CV_MAKETYPE(c.depth, 1), m.type()) << cv::typeToString(m.type());
    EXPECT_EQ(s.matShape, shapeOf(m));
    EXPECT_MAT_NEAR(expectedMat(s.fileShape, c.depth, c.name[0]), m, 0);
  }
}

TEST_P(NpyFromNumpy, writerIsByteIdenticalToNumpyFor2DAnd4D) {
  const DTypeCase c = GetParam();
  // int64 data comes back as CV_32S, which is written as '<i4': same bytes as NumPy's i4 file.
  const std::string written = std::string(c.name) == "i8" ? "i4" : c.name;
  for (const char* tag : {"2d", "4d"}) {
    SCOPED_TRACE(tag);
    const cv::Mat m = readNpy(npyFile(std::string(c.name) + "_" + tag));
    EXPECT_EQ(fileBytes(npyFile(written + "_" + tag)), encodeNpy(m));
  }
}

INSTANTIATE_TEST_SUITE_P(, NpyFromNumpy,
                         ::testing::Values(DTypeCase{"u1", CV_8U}, DTypeCase{"i1", CV_8S}, DTypeCase{"u2", CV_16U},
                                           DTypeCase{"i2", CV_16S}, DTypeCase{"i4", CV_32S}, DTypeCase{"i8", CV_32S},
                                           DTypeCase{"f2", CV_16F}, DTypeCase{"f4", CV_32F},
                                           DTypeCase{"f8", CV_64F}),
                         [](const ::testing::TestParamInfo<DTypeCase>& info) { return std::string(info.param.name); });

TEST(Npy, readsVersion2Header) {
  const cv::Mat m = readNpy(npyFile("f4_v2"));
  EXPECT_EQ(std::vector<int>({2, 3}), shapeOf(m));
  EXPECT_MAT_NEAR(expectedMat({2, 3}, CV_32F, 'f'), m, 0);
}

TEST(Npy, readsScalarAsOneByOne) {
  const cv::Mat m = readNpy(npyFile("f8_scalar"));
  ASSERT_EQ(CV_64FC1, m.type());
  EXPECT_EQ(std::vector<int>({1, 1}), shapeOf(m));
  EXPECT_EQ(2.5, m.at<double>(0));
}

TEST(Npy, readsZeroSizedArrayAsEmptyMat) { EXPECT_TRUE(readNpy(npyFile("f4_empty")).empty()); }

TEST(Npy, rejectsInt64ThatDoesNotFitInt32) {
  EXPECT_THROW(
      {
        try {
          readNpy(npyFile("i8_big"));
        } catch (const cv::Exception& e) {
          EXPECT_NE(std::string::npos, e.err.find("int64 value 1099511627776 at flat index 2 does not fit in CV_32S"))
              << e.err;
          throw;
        }
      },
      cv::Exception);
}

// Runs `fn`, expecting a cv::Exception whose message contains `needle`.
template <class Fn>
void expectNpyError(Fn fn, const std::string& needle) {
  try {
    fn();
    ADD_FAILURE() << "no exception; expected one mentioning: " << needle;
  } catch (const cv::Exception& e) {
    EXPECT_NE(std::string::npos, e.err.find(needle)) << "message: " << e.err;
  }
}

TEST(Npy, rejectsBigEndianAndFortranOrderFiles) {
  expectNpyError([] { readNpy(npyFile("f4_bigendian")); }, "unsupported dtype '>f4'");
  expectNpyError([] { readNpy(npyFile("f4_fortran")); }, "fortran_order=True is not supported");
}

TEST(Npy, missingFileIsAnError) {
  expectNpyError([] { readNpy("/nonexistent/x.npy"); }, "cannot open '/nonexistent/x.npy'");
}

// ---- round trips through our own writer ---------------------------------------------

TEST(Npy, roundTripsEveryDepthAnd1DTo4DShapes) {
  TempDir tmp;
  const int depths[] = {CV_8U, CV_8S, CV_16U, CV_16S, CV_32S, CV_16F, CV_32F, CV_64F};
  const std::vector<std::vector<int>> shapes = {{7, 1}, {3, 5}, {2, 3, 4}, {2, 3, 4, 5}};
  cv::RNG rng(42);
  for (int depth : depths) {
    for (const std::vector<int>& shape : shapes) {
      SCOPED_TRACE(cv::format("%s, %d-D", cv::typeToString(depth).c_str(), static_cast<int>(shape.size())));
      cv::Mat src(static_cast<int>(shape.size()), shape.data(), CV_MAKETYPE(depth, 1));
      if (depth == CV_16F) {
        cv::Mat f(static_cast<int>(shape.size()), shape.data(), CV_32F);
        rng.fill(f, cv::RNG::UNIFORM, -100, 100);
        f.convertTo(src, CV_16F);
      } else {
        rng.fill(src, cv::RNG::UNIFORM, -200, 200);
      }
      const std::string path = tmp.file("a.npy");
      writeNpy(path, src);
      const cv::Mat back = readNpy(path);
      EXPECT_EQ(src.type(), back.type());
      EXPECT_EQ(shape, shapeOf(back));
      EXPECT_MAT_NEAR(src, back, 0);
    }
  }
}

TEST(Npy, multiChannelMatGetsTrailingChannelDimension) {
  cv::Mat img(2, 3, CV_32FC3);
  cv::randu(img, 0, 1);
  const cv::Mat back = decodeNpy(encodeNpy(img));
  EXPECT_EQ(std::vector<int>({2, 3, 3}), shapeOf(back));
  const int sz[] = {2, 3};
  EXPECT_MAT_NEAR(img, back.reshape(3, 2, sz), 0);
}

TEST(Npy, nonContinuousMatIsWrittenByValue) {
  cv::Mat big(6, 6, CV_16U);
  cv::randu(big, 0, 1000);
  const cv::Mat roi = big(cv::Rect(1, 2, 3, 2));
  ASSERT_FALSE(roi.isContinuous());
  EXPECT_MAT_NEAR(roi, decodeNpy(encodeNpy(roi)), 0);
}

TEST(Npy, writerUsesVersion2OnlyWhenTheHeaderNeedsIt) {
  const std::vector<uchar> small = encodeNpy(cv::Mat::zeros(2, 2, CV_8U));
  EXPECT_EQ(1, small[6]);
  EXPECT_EQ(0u, (10 + (small[8] | small[9] << 8)) % 64) << "data must start 64-byte aligned";
  // 32 dims of size 1 still fit a v1 header; v2 is for > 64 KiB headers, which cv::Mat cannot produce.
  std::vector<int> ones(32, 1);
  EXPECT_EQ(1, encodeNpy(cv::Mat(32, ones.data(), CV_8U, cv::Scalar(0)))[6]);
}

// ---- damaged input ------------------------------------------------------------------

std::vector<uchar> validBytes() { return encodeNpy(cv::Mat::ones(2, 3, CV_32F)); }

std::vector<uchar> withHeader(const std::string& dict) {
  std::string header = dict;
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string file = std::string("\x93NUMPY\x01\x00", 8);
  file += static_cast<char>(header.size() & 0xff);
  file += static_cast<char>(header.size() >> 8);
  file += header;
  file.append(24, '\0');  // 2 x 3 float32
  return std::vector<uchar>(file.begin(), file.end());
}

TEST(Npy, rejectsMalformedFilesWithAClearMessage) {
  std::vector<uchar> b = validBytes();
  b[1] = 'X';
  expectNpyError([&] { decodeNpy(b, "bad_magic.npy"); }, "npy 'bad_magic.npy': not an .npy file (bad magic)");

  b = validBytes();
  b[6] = 9;
  expectNpyError([&] { decodeNpy(b); }, "unsupported format version 9.0");

  b = validBytes();
  b.resize(40);
  expectNpyError([&] { decodeNpy(b); }, "truncated header");

  b = validBytes();
  b.pop_back();
  expectNpyError([&] { decodeNpy(b); }, "data size mismatch: shape and dtype need 24 bytes, file has 23");

  b = validBytes();
  b.push_back(0);
  expectNpyError([&] { decodeNpy(b); }, "data size mismatch");

  expectNpyError([] { decodeNpy(std::vector<uchar>(4, 0)); }, "bad magic");

  expectNpyError([] { decodeNpy(withHeader("{'descr': '<c8', 'fortran_order': False, 'shape': (2, 3), }")); },
                 "unsupported dtype '<c8'");
  expectNpyError([] { decodeNpy(withHeader("{'descr': '<f4', 'shape': (2, 3), }")); },
                 "header has no 'fortran_order' key");
  expectNpyError([] { decodeNpy(withHeader("{'descr': '<f4', 'fortran_order': 0, 'shape': (2, 3), }")); },
                 "malformed header (unsupported value");
  expectNpyError([] { decodeNpy(withHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (2, -3), }")); },
                 "expected a non-negative integer");
  expectNpyError([] { decodeNpy(withHeader("{'descr': '<f4', 'fortran_order': False, 'shape': (2, 3)")); },
                 "malformed header");
  expectNpyError([] { decodeNpy(withHeader("{'descr': '<f4', 'fortran_order': False, 'shape': '(2, 3)', }")); },
                 "header key 'shape' has the wrong type");
  // Keys in any order, double quotes, no trailing comma: still NumPy's grammar.
  EXPECT_EQ(6u, decodeNpy(withHeader("{\"shape\": (2,3), \"fortran_order\": False, \"descr\": \"<f4\"}")).total());
}

}  // namespace
}  // namespace opencv_test
