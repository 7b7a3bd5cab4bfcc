// .npy reader/writer. Format reference: numpy/lib/format.py (NEP 1).
//   magic "\x93NUMPY", major, minor, header length (u16 for 1.x, u32 for 2.x/3.x),
//   then a Python dict literal {'descr': '<f4', 'fortran_order': False, 'shape': (2, 3), }
//   padded with spaces and a final '\n', then the raw C-order data.
#include "opencv2/ts/ts_npy.hpp"

#include <cctype>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <map>

namespace cvtest {
namespace {

const char kMagic[] = "\x93NUMPY";
const size_t kMagicLen = 6;
const size_t kMaxDims = 32;  // cv::Mat's limit (CV_MAX_DIM, which core.hpp does not export)

[[noreturn]] void fail(const std::string& what, const std::string& problem) {
  CV_Error(cv::Error::StsParseError, "npy '" + what + "': " + problem);
}

// --- header dict parsing ----------------------------------------------------------
// Only what NumPy writes: string keys; string, bool and int-tuple values.
struct HeaderValue {
  enum Kind { String, Bool, Tuple } kind = String;
  std::string str;
  bool flag = false;
  std::vector<int64_t> ints;
};

class HeaderParser {
 public:
  HeaderParser(const std::string& text, const std::string& what) : s_(text), what_(what) {}

  std::map<std::string, HeaderValue> parseDict() {
    std::map<std::string, HeaderValue> dict;
    expect('{');
    while (true) {
      skipSpace();
      if (peek() == '}') { ++pos_; break; }
      const std::string key = parseString();
      expect(':');
      dict[key] = parseValue();
      skipSpace();
      if (peek() == ',') { ++pos_; continue; }
      expect('}');
      break;
    }
    skipSpace();
    if (pos_ != s_.size()) error("trailing characters after the header dict");
    return dict;
  }

 private:
  [[noreturn]] void error(const std::string& msg) {
    fail(what_, "malformed header (" + msg + " at offset " + std::to_string(pos_) + "): " + s_);
  }
  char peek() const { return pos_ < s_.size() ? s_[pos_] : '\0'; }
  void skipSpace() {
    while (pos_ < s_.size() && std::isspace(static_cast<unsigned char>(s_[pos_]))) ++pos_;
  }
  void expect(char c) {
    skipSpace();
    if (peek() != c) error(std::string("expected '") + c + "'");
    ++pos_;
  }
  std::string parseString() {
    skipSpace();
    const char quote = peek();
    if (quote != '\'' && quote != '"') error("expected a string");
    const size_t end = s_.find(quote, pos_ + 1);
    if (end == std::string::npos) error("unterminated string");
    std::string out = s_.substr(pos_ + 1, end - pos_ - 1);
    pos_ = end + 1;
    return out;
  }
  int64_t parseInt() {
    skipSpace();
    const size_t begin = pos_;
    int64_t v = 0;
    while (std::isdigit(static_cast<unsigned char>(peek()))) {
      if (v > (std::numeric_limits<int64_t>::max() - 9) / 10) error("dimension too large");
      v = v * 10 + (s_[pos_++] - '0');
    }
    if (pos_ == begin) error("expected a non-negative integer");
    if (peek() == 'L') ++pos_;  // Python 2 long suffix, still seen in old files
    return v;
  }
  HeaderValue parseValue() {
    skipSpace();
    HeaderValue v;
    const char c = peek();
    if (c == '\'' || c == '"') {
      v.kind = HeaderValue::String;
      v.str = parseString();
    } else if (s_.compare(pos_, 4, "True") == 0 || s_.compare(pos_, 5, "False") == 0) {
      v.kind = HeaderValue::Bool;
      v.flag = s_[pos_] == 'T';
      pos_ += v.flag ? 4 : 5;
    } else if (c == '(') {
      v.kind = HeaderValue::Tuple;
      ++pos_;
      while (true) {
        skipSpace();
        if (peek() == ')') { ++pos_; break; }
        v.ints.push_back(parseInt());
        skipSpace();
        if (peek() == ',') { ++pos_; continue; }
        expect(')');
        break;
      }
    } else {
      error("unsupported value");
    }
    return v;
  }

  const std::string& s_;
  const std::string& what_;
  size_t pos_ = 0;
};

// --- dtypes -----------------------------------------------------------------------
struct DType {
  int fileBytes;  // element size in the file
  int cvDepth;    // depth of the returned Mat
};

bool lookupDType(const std::string& descr, DType* out) {
  // '|' (not applicable) and '<' (little-endian) are both fine for 1-byte types;
  // '=' (native) is little-endian on every platform we build for.
  static const std::map<std::string, DType> table = {
      {"u1", {1, CV_8U}},  {"i1", {1, CV_8S}},  {"b1", {1, CV_8U}},  {"u2", {2, CV_16U}},
      {"i2", {2, CV_16S}}, {"i4", {4, CV_32S}}, {"i8", {8, CV_32S}}, {"f2", {2, CV_16F}},
      {"f4", {4, CV_32F}}, {"f8", {8, CV_64F}},
  };
  if (descr.size() != 3) return false;
  const char order = descr[0];
  const auto it = table.find(descr.substr(1));
  if (it == table.end()) return false;
  const bool oneByte = it->second.fileBytes == 1;
  if (!(order == '<' || order == '=' || (order == '|' && oneByte))) return false;
  *out = it->second;
  return true;
}

const char* descrForDepth(int depth) {
  switch (depth) {
    case CV_8U: return "|u1";
    case CV_8S: return "|i1";
    case CV_16U: return "<u2";
    case CV_16S: return "<i2";
    case CV_32S: return "<i4";
    case CV_16F: return "<f2";
    case CV_32F: return "<f4";
    case CV_64F: return "<f8";
    default: return nullptr;
  }
}

bool hostIsLittleEndian() {
  const uint16_t probe = 1;
  unsigned char first;
  std::memcpy(&first, &probe, 1);
  return first == 1;
}

uint32_t readLE(const uchar* p, int bytes) {
  uint32_t v = 0;
  for (int i = bytes - 1; i >= 0; --i) v = (v << 8) | p[i];
  return v;
}

}  // namespace

cv::Mat decodeNpy(const std::vector<uchar>& bytes, const std::string& what) {
  CV_Assert(hostIsLittleEndian());
  if (bytes.size() < kMagicLen + 4 || std::memcmp(bytes.data(), kMagic, kMagicLen) != 0)
    fail(what, "not an .npy file (bad magic)");
  const int major = bytes[6], minor = bytes[7];
  if (major < 1 || major > 3)
    fail(what, "unsupported format version " + std::to_string(major) + "." + std::to_string(minor));
  const int lenBytes = major == 1 ? 2 : 4;
  const size_t prefix = kMagicLen + 2 + lenBytes;
  if (bytes.size() < prefix) fail(what, "truncated before the header length");
  const size_t headerLen = readLE(bytes.data() + kMagicLen + 2, lenBytes);
  if (bytes.size() < prefix + headerLen)
    fail(what, "truncated header (needs " + std::to_string(headerLen) + " bytes, file has " +
                   std::to_string(bytes.size() - prefix) + ")");
  const std::string header(reinterpret_cast<const char*>(bytes.data() + prefix), headerLen);

  std::map<std::string, HeaderValue> dict = HeaderParser(header, what).parseDict();
  const auto get = [&](const char* key, HeaderValue::Kind kind) -> const HeaderValue& {
    const auto it = dict.find(key);
    if (it == dict.end()) fail(what, std::string("header has no '") + key + "' key: " + header);
    if (it->second.kind != kind) fail(what, std::string("header key '") + key + "' has the wrong type: " + header);
    return it->second;
  };
  const std::string descr = get("descr", HeaderValue::String).str;
  if (get("fortran_order", HeaderValue::Bool).flag)
    fail(what, "fortran_order=True is not supported (save a C-contiguous array)");
  const std::vector<int64_t>& shape = get("shape", HeaderValue::Tuple).ints;

  DType dt;
  if (!lookupDType(descr, &dt))
    fail(what, "unsupported dtype '" + descr +
                   "' (supported: little-endian u1 i1 b1 u2 i2 i4 i8 f2 f4 f8)");

  // Element count, guarding against shapes that cannot be a cv::Mat.
  uint64_t count = 1;
  for (int64_t d : shape) {
    if (d > std::numeric_limits<int>::max()) fail(what, "dimension " + std::to_string(d) + " exceeds INT_MAX");
    const uint64_t limit = uint64_t(1) << 40;  // far beyond any test fixture; keeps the product exact
    if (d != 0 && count > limit / static_cast<uint64_t>(d)) fail(what, "array too large");
    count *= static_cast<uint64_t>(d);
  }
  if (shape.size() > kMaxDims) fail(what, "more than " + std::to_string(kMaxDims) + " dimensions");
  const uint64_t payload = count * dt.fileBytes;
  const uint64_t available = bytes.size() - prefix - headerLen;
  if (available != payload)
    fail(what, "data size mismatch: shape and dtype need " + std::to_string(payload) + " bytes, file has " +
                   std::to_string(available));
  if (count == 0) return cv::Mat();

  std::vector<int> sizes(shape.begin(), shape.end());
  if (sizes.empty()) sizes.push_back(1);  // 0-d array: a single value
  cv::Mat m(static_cast<int>(sizes.size()), sizes.data(), CV_MAKETYPE(dt.cvDepth, 1));
  const uchar* src = bytes.data() + prefix + headerLen;
  if (dt.fileBytes == 8 && dt.cvDepth == CV_32S) {
    // int64 is narrowed to CV_32S (OpenCV has no 64-bit integer Mat) only when lossless.
    int* dst = m.ptr<int>();
    for (uint64_t i = 0; i < count; ++i) {
      int64_t v;
      std::memcpy(&v, src + i * 8, 8);
      if (v < std::numeric_limits<int>::min() || v > std::numeric_limits<int>::max())
        fail(what, "int64 value " + std::to_string(v) + " at flat index " + std::to_string(i) +
                       " does not fit in CV_32S");
      dst[i] = static_cast<int>(v);
    }
  } else {
    std::memcpy(m.data, src, payload);
  }
  return m;
}

std::vector<uchar> encodeNpy(const cv::Mat& mIn) {
  CV_Assert(hostIsLittleEndian());
  const char* descr = descrForDepth(mIn.depth());
  if (!descr) CV_Error(cv::Error::StsUnsupportedFormat, "writeNpy: unsupported Mat depth");
  const cv::Mat m = mIn.isContinuous() ? mIn : mIn.clone();

  std::string shape;  // NumPy spells these "(5,)" and "(2, 3)"
  if (m.empty()) {
    shape = "(0,)";
  } else {
    std::vector<int> dims(m.size.p, m.size.p + m.dims);
    if (m.channels() > 1) dims.push_back(m.channels());
    for (size_t i = 0; i < dims.size(); ++i) shape += (i ? ", " : "") + std::to_string(dims[i]);
    shape = "(" + shape + (dims.size() == 1 ? ",)" : ")");
  }
  std::string header = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': " + shape + ", }";

  // Pad with spaces so that the data starts on a 64-byte boundary; the header ends in '\n'.
  // Version 1.0 unless the padded header no longer fits its 16-bit length field.
  const auto paddedTotal = [&](size_t prefixLen) { return (prefixLen + header.size() + 1 + 63) / 64 * 64; };
  const bool v1 = paddedTotal(kMagicLen + 4) - (kMagicLen + 4) <= 65535;
  const size_t prefix = kMagicLen + 2 + (v1 ? 2 : 4);
  const size_t total = paddedTotal(prefix);
  header.append(total - prefix - header.size() - 1, ' ');
  header += '\n';

  const size_t dataBytes = m.total() * m.elemSize();
  // Filled by memcpy into a presized buffer: GCC 12 reports bogus overflows for
  // vector::insert after reserve() here.
  std::vector<uchar> out(total + dataBytes);
  uchar* p = out.data();
  std::memcpy(p, kMagic, kMagicLen);
  p[kMagicLen] = v1 ? 1 : 2;
  p[kMagicLen + 1] = 0;
  const uint32_t len = static_cast<uint32_t>(header.size());
  for (size_t i = 0; i < (v1 ? 2u : 4u); ++i) p[kMagicLen + 2 + i] = static_cast<uchar>(len >> (8 * i));
  std::memcpy(p + prefix, header.data(), header.size());
  if (dataBytes) std::memcpy(p + total, m.data, dataBytes);
  return out;
}

cv::Mat readNpy(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) CV_Error(cv::Error::StsError, "readNpy: cannot open '" + path + "'");
  const std::vector<uchar> bytes((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  return decodeNpy(bytes, path);
}

void writeNpy(const std::string& path, const cv::Mat& m) {
  const std::vector<uchar> bytes = encodeNpy(m);
  std::ofstream f(path, std::ios::binary);
  if (!f) CV_Error(cv::Error::StsError, "writeNpy: cannot create '" + path + "'");
  f.write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  if (!f) CV_Error(cv::Error::StsError, "writeNpy: write to '" + path + "' failed");
}

}  // namespace cvtest
