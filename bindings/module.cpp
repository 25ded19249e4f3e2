// taskgrasp._core: the C++ core for Python. Error classes are created here so that bad input
// raises InvalidInputError, a subclass of both TaskgraspError and ValueError.
#include <Python.h>

#include <cstring>

#include "common.hpp"
#include "taskgrasp/core/error.hpp"

namespace py = pybind11;
using namespace taskgrasp;

using bindings::make_exception;

PYBIND11_MODULE(_core, m) {
    m.doc() = "taskgrasp C++ core (poses, point clouds, perception, simulated world and lidars, grasp planning)";

    static py::object base = make_exception(m, "TaskgraspError", py::make_tuple(py::handle(PyExc_Exception)),
                                            "Base of every taskgrasp error.");
    static py::object invalid = make_exception(
        m, "InvalidInputError", py::make_tuple(base, py::handle(PyExc_ValueError)),
        "A value outside what is accepted; the message says what is accepted.");
    static py::object unknown = make_exception(m, "UnknownNameError", py::make_tuple(invalid),
                                               "A scene, object or type name that is not known.");
    static py::object malformed = make_exception(m, "MalformedFileError", py::make_tuple(invalid),
                                                 "A file whose content is not of the expected format.");
    static py::object limit = make_exception(m, "ResourceLimitError", py::make_tuple(invalid),
                                             "A request beyond a configured resource bound.");
    static py::object io = make_exception(m, "FileIOError", py::make_tuple(base, py::handle(PyExc_OSError)),
                                          "A file that could not be opened, read or written.");

    // A message may quote a file's bytes or a path that is not UTF-8: decoded with
    // replacement characters, so that the typed error is raised and not a UnicodeDecodeError.
    static const auto raise = [](const py::object& type, const char* what) {
        PyObject* msg = PyUnicode_DecodeUTF8(what, static_cast<Py_ssize_t>(std::strlen(what)), "replace");
        PyErr_SetObject(type.ptr(), msg);
        Py_XDECREF(msg);
    };
    py::register_exception_translator([](std::exception_ptr p) {
        try {
            if (p) std::rethrow_exception(p);
        } catch (const UnknownName& e) {
            raise(unknown, e.what());
        } catch (const MalformedFile& e) {
            raise(malformed, e.what());
        } catch (const ResourceLimit& e) {
            raise(limit, e.what());
        } catch (const InvalidInput& e) {
            raise(invalid, e.what());
        } catch (const IoError& e) {
            raise(io, e.what());
        } catch (const Error& e) {
            raise(base, e.what());
        }
    });

    bindings::bind_core(m);
    bindings::bind_perception(m);
    bindings::bind_sim(m);
    bindings::bind_grasp(m);
    bindings::bind_nbv(m);
    bindings::bind_registration(m);
    bindings::bind_mapping(m);
    bindings::bind_robot(m);
    bindings::bind_planning(m);
    bindings::bind_drivers(m);
    bindings::bind_localisation(m);
}
