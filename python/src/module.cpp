// The extension module surf4._surf4, which the package surf4 (python/surf4/__init__.py) wraps:
// the types, and surf4's errors as Python exceptions by their category (docs/DESIGN.md §10).
#include "core/expr/presets.h"
#include "core/io/image_io.h"
#include "core/os/atomic_file.h"
#include "core/util/error.h"
#include "python/src/bindings.h"

namespace surf4::python {
namespace {

// Bad input (an expression, whose message has the column and a caret; an option; a file's
// contents) is ValueError; the machine failing (a write, a resource) OSError; a bug RuntimeError.
void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const Error& e) {
    switch (e.category()) {
      case ErrorCategory::Usage: PyErr_SetString(PyExc_ValueError, e.what()); break;
      case ErrorCategory::System: PyErr_SetString(PyExc_OSError, e.what()); break;
      case ErrorCategory::Internal:
        PyErr_SetString(PyExc_RuntimeError, (std::string(message_prefix(e.category())) + e.what()).c_str());
        break;
    }
  }
}

}  // namespace

PYBIND11_MODULE(_surf4, m) {
  m.doc() = "surf4's C++ core: maps, enclosures, samples and images (use the package surf4)";
  py::register_exception_translator(&translate);
  bind_map(m);
  bind_points(m);
  bind_render(m);
  m.def(
      "presets", [] {
        py::dict d;
        for (const Preset& p : presets()) d[py::str(std::string(p.name))] = std::string(p.map);
        return d;
      },
      "The gallery's presets: {name: map text}.");
}

}  // namespace surf4::python
