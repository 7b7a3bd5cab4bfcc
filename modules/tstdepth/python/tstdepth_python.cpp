// This file is part of the cv::tstdepth module. License: see LICENSE in the top-level directory.
//
// The Python module `tstdepth` (doc/python.md) and its exception: every cv::Exception or other
// C++ exception leaving the library becomes tstdepth.Error with the C++ message, so a bad model
// file or image is a Python exception to catch, never a crash.
#include "bindings.hpp"

#include <opencv2/core.hpp>

#include <new>
#include <string>

namespace py = pybind11;

namespace {

// Owned by the module object (its attribute `Error`); kept here without a reference of its own
// so that nothing is released after the interpreter has shut down.
PyObject* errorType = nullptr;

std::string trimmed(std::string s)
{
    while (!s.empty() && (s.back() == '\n' || s.back() == ' '))
        s.pop_back();
    return s;
}

void raiseError(const std::string& message, const cv::Exception* cvError)
{
    py::object error = py::reinterpret_borrow<py::object>(errorType)(trimmed(message));
    // The parts of a cv::Exception, as cv2.error carries them.
    error.attr("code") = cvError ? cvError->code : (int)cv::Error::StsError;
    error.attr("err") = cvError ? cvError->err : message;
    error.attr("func") = cvError ? cvError->func : std::string();
    error.attr("file") = cvError ? cvError->file : std::string();
    error.attr("line") = cvError ? cvError->line : 0;
    PyErr_SetObject(errorType, error.ptr());
}

}  // namespace

PYBIND11_MODULE(tstdepth, m)
{
    m.doc() = "Monocular metric depth estimation with the Token-Sharing Transformer (cv::tstdepth).\n\n"
              "Depths are in metres, sizes are (width, height) tuples, images are numpy arrays as "
              "cv2.imread returns them (HxW grey, HxWx3 BGR, HxWx4 BGRA). Errors of the C++ library "
              "raise tstdepth.Error (a RuntimeError); wrong argument types and shapes raise TypeError "
              "or ValueError. See doc/python.md.";

    py::object error = py::reinterpret_steal<py::object>(
        PyErr_NewExceptionWithDoc("tstdepth.Error",
                                  "An error of the C++ library (cv::Exception or another C++ exception). "
                                  "str(e) is the C++ message; a cv::Exception's parts are in e.code, e.err "
                                  "(the message alone), e.func, e.file and e.line.",
                                  PyExc_RuntimeError, nullptr));
    if (!error)
        throw py::error_already_set();
    m.attr("Error") = error;
    errorType = error.ptr();

    // Local to this module: pybind11's own exceptions (TypeError, ValueError, ...) and
    // std::bad_alloc (MemoryError) go on to pybind11's default translation.
    py::register_local_exception_translator([](std::exception_ptr p) {
        try
        {
            if (p)
                std::rethrow_exception(p);
        }
        catch (const cv::Exception& e)
        {
            raiseError(e.what(), &e);
        }
        catch (const py::builtin_exception&)
        {
            throw;
        }
        catch (const py::error_already_set&)
        {
            throw;
        }
        catch (const std::bad_alloc&)
        {
            throw;
        }
        catch (const std::exception& e)
        {
            raiseError(e.what(), nullptr);
        }
    });

    tstdepth_python::bindEstimator(m);
    tstdepth_python::bindDepthUtils(m);
    tstdepth_python::bindFiles(m);
    tstdepth_python::bindEvaluation(m);
}
