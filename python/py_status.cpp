#include "python/py_status.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "python/py_model.hpp"

namespace soadyn::python {

namespace {

// soadyn.NumericalError, registered by module.cpp before bind_status.
py::handle numerical_error_type;

}  // namespace

void bind_status(py::module_& m) {
  // kept for the life of the process (the module is never unloaded)
  numerical_error_type = py::object(m.attr("NumericalError")).release();
}

py::object result_or_raise(Array result, const BatchReport& report, bool single,
                           bool return_status) {
  if (return_status) {
    py::array_t<std::uint8_t> status(
        single ? std::vector<py::ssize_t>{}
               : std::vector<py::ssize_t>{static_cast<py::ssize_t>(report.size())});
    std::uint8_t* s = status.mutable_data();
    std::fill_n(s, report.size(), std::uint8_t{0});
    for (const FailedState& f : report.failed())
      s[f.index] = static_cast<std::uint8_t>(f.status.kind);
    return py::make_tuple(std::move(result), std::move(status));
  }
  if (report.ok()) return result;
  py::array_t<std::int64_t> states(static_cast<py::ssize_t>(report.failed().size()));
  py::array_t<std::uint8_t> kinds(static_cast<py::ssize_t>(report.failed().size()));
  for (std::size_t i = 0; i < report.failed().size(); ++i) {
    states.mutable_data()[i] = static_cast<std::int64_t>(report.failed()[i].index);
    kinds.mutable_data()[i] = static_cast<std::uint8_t>(report.failed()[i].status.kind);
  }
  py::object error = py::reinterpret_borrow<py::object>(numerical_error_type)(report.summary());
  error.attr("states") = states;
  error.attr("kinds") = kinds;
  PyErr_SetObject(numerical_error_type.ptr(), error.ptr());
  throw py::error_already_set();
}

}  // namespace soadyn::python
