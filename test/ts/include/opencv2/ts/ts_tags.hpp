// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// OpenCV's test-tag API, accepted and ignored.
//
// OpenCV uses tags to skip long / memory-hungry tests under CI filters. We
// have no tag filtering, but ported tests call applyTestTag(), so it must
// compile; the tags themselves are plain strings as in OpenCV.
#ifndef TSTDEPTH_OPENCV2_TS_TS_TAGS_HPP
#define TSTDEPTH_OPENCV2_TS_TS_TAGS_HPP

#define CV_TEST_TAG_LONG "long"
#define CV_TEST_TAG_VERYLONG "verylong"
#define CV_TEST_TAG_DEBUG_LONG "debug_long"
#define CV_TEST_TAG_DEBUG_VERYLONG "debug_verylong"
#define CV_TEST_TAG_MEMORY_512MB "memory_512mb"
#define CV_TEST_TAG_MEMORY_1GB "memory_1gb"
#define CV_TEST_TAG_MEMORY_2GB "memory_2gb"
#define CV_TEST_TAG_MEMORY_6GB "memory_6gb"

namespace cvtest {

template <class... Tags>
inline void applyTestTag(const Tags&...)
{}

}  // namespace cvtest

#endif  // TSTDEPTH_OPENCV2_TS_TS_TAGS_HPP
