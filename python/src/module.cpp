// The riskspace Python module: the library's objects with numpy arrays in and out (docs/python.md).
#include "common.hpp"

#include <exception>

namespace riskspace::python {
namespace {

py::handle g_error, g_input_error, g_connection_error;

// Raises `type` with what() as its message and the InputError's parts as attributes.
void raise(py::handle type, const std::string& what, const InputError* input) {
  py::object exc = type(what);
  if (input) {
    exc.attr("source") = input->source();
    exc.attr("line") = input->line();
    exc.attr("field") = input->field();
    exc.attr("value") = input->value();
    exc.attr("problem") = input->problem();
  }
  PyErr_SetObject(type.ptr(), exc.ptr());
}

}  // namespace
}  // namespace riskspace::python

PYBIND11_MODULE(riskspace, m) {
  using namespace riskspace::python;
  m.doc() =
      "Reactive collision avoidance for manipulators by virtual impedance in the risk space (Lo, Cheng & "
      "Huang 2015). Units: metres, radians, seconds; arrays are float64 numpy arrays, poses 4x4 homogeneous "
      "transforms. See docs/python.md.";

  // riskspace.Error (RuntimeError): every riskspace failure; riskspace.InputError (Error and ValueError): bad
  // input, with .source, .line, .field, .value, .problem; riskspace.ConnectionError (Error).
  py::object error = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("riskspace.Error", "Base of the errors riskspace raises.", PyExc_RuntimeError, nullptr));
  py::tuple input_bases = py::make_tuple(error, py::reinterpret_borrow<py::object>(PyExc_ValueError));
  py::object input_error = py::reinterpret_steal<py::object>(PyErr_NewExceptionWithDoc(
      "riskspace.InputError",
      "Bad input (a file, a parameter, an array of the wrong shape): the message reads "
      "'<source>:<line>: <field>: <problem> (value: '<value>')'; the parts are the attributes source, line, "
      "field, value and problem.",
      input_bases.ptr(), nullptr));
  py::object connection_error = py::reinterpret_steal<py::object>(
      PyErr_NewExceptionWithDoc("riskspace.ConnectionError", "A network peer that cannot be reached.", error.ptr(), nullptr));
  m.attr("Error") = error;
  m.attr("InputError") = input_error;
  m.attr("ConnectionError") = connection_error;
  g_error = error.release();
  g_input_error = input_error.release();
  g_connection_error = connection_error.release();
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const riskspace::InputError& e) {
      raise(g_input_error, e.what(), &e);
    } catch (const riskspace::ConnectionError& e) {
      raise(g_connection_error, e.what(), nullptr);
    } catch (const riskspace::Error& e) {
      raise(g_error, e.what(), nullptr);
    }
  });

  bindModel(m);
  bindGeometry(m);
  bindRisk(m);
  bindController(m);
  bindHuman(m);
  bindSimulator(m);
}
