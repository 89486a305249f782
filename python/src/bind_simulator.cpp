#include "common.hpp"
namespace riskspace::python {
void bindSimulator(py::module_&) {}
}  // namespace riskspace::python
