#include "common.hpp"
namespace riskspace::python {
void bindHuman(py::module_&) {}
}  // namespace riskspace::python
