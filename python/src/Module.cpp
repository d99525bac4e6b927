// The `latnav._latnav` extension module (imported by the `latnav` package, python/latnav/):
// latnav's errors as the Python exception latnav.Error, the version and where latnav's data
// (profiles/, features/, sim/demonstrator.yaml) is, then the bindings of each module.
#include <filesystem>
#include <string>

#include "Bindings.hpp"
#include "Convert.hpp"
#include "latnav/core/Version.hpp"

#ifndef LATNAV_SOURCE_ROOT
#define LATNAV_SOURCE_ROOT ""
#endif
#ifndef LATNAV_SHARE_ROOT
#define LATNAV_SHARE_ROOT ""
#endif

namespace {

//! The folder with profiles/, features/ and sim/demonstrator.yaml, as the CLI finds it: the source
//! tree the module was built from, else the installed share folder; "" when neither has them.
std::string shareDir() {
  namespace fs = std::filesystem;
  for (const fs::path& p : {fs::path(LATNAV_SOURCE_ROOT), fs::path(LATNAV_SHARE_ROOT)}) {
    std::error_code ec;
    if (!p.empty() && fs::exists(p / "profiles" / "ioc.yaml", ec) && fs::exists(p / "sim" / "demonstrator.yaml", ec))
      return p.string();
  }
  return "";
}

}  // namespace

PYBIND11_MODULE(_latnav, m) {
  namespace py = pybind11;
  m.doc() = "latnav: lattice planning, cost layers, MaxEnt IOC learning and the simulator (docs/python.md)";
  // Every core::Expected error reaches Python as latnav.Error with latnav's message verbatim
  // (Expected::value() throws core::LatnavError).
  py::register_exception<latnav::core::LatnavError>(m, "Error", PyExc_RuntimeError);
  m.attr("__version__") = latnav::kVersion;
  m.attr("FORMAT_VERSION") = latnav::kFormatVersion;
  // latnav.share_dir() (python/latnav/__init__.py) also looks beside an installed package's prefix.
  m.def("share_dir", &shareDir,
        "The folder with latnav's profiles/, features/ and sim/demonstrator.yaml known when the module was built: the "
        "source tree, else the configured prefix's share/latnav; '' when neither has them.");

  latnav::python::bindCore(m);
  latnav::python::bindCostlayers(m);
  latnav::python::bindLearn(m);
  latnav::python::bindNavstack(m);
  latnav::python::bindSim(m);
}
