// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The standalone build's counterpart of OpenCV's cv_cpu_include_simd_declarations.hpp (which only
// OpenCV's own build has): included by the generated <name>.simd_declarations.hpp once per
// dispatched set, with CV_CPU_SIMD_FILENAME and CV_CPU_DISPATCH_MODE defined, it declares that
// set's build of the functions of CV_CPU_SIMD_FILENAME (namespace opt_<set>). No include guard:
// it is meant to be included several times.
#ifndef CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY
#define CV_CPU_OPTIMIZATION_DECLARATIONS_ONLY
#endif

#undef CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN
#undef CV_CPU_OPTIMIZATION_NAMESPACE_END
#define CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN                                                                  \
    namespace __CV_CAT(opt_, CV_CPU_DISPATCH_MODE)                                                           \
    {
#define CV_CPU_OPTIMIZATION_NAMESPACE_END }

#include CV_CPU_SIMD_FILENAME

#undef CV_CPU_OPTIMIZATION_NAMESPACE_BEGIN
#undef CV_CPU_OPTIMIZATION_NAMESPACE_END
#undef CV_CPU_DISPATCH_MODE
