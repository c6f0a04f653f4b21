// The compiled part of the Python package sddt (src/python/sddt/__init__.py re-exports it).
#include <algorithm>
#include <thread>

#include <pybind11/stl.h>

#include "bindings.hpp"
#include "convert.hpp"
#include "sddt/fit.hpp"
#include "sddt/inn.hpp"

PYBIND11_MODULE(_sddt, m) {
  namespace py = pybind11;
  m.doc() = "sddt: orbitally stable robot policies from one closed sketch (compiled core).";
  sddt::python::RegisterErrors(m);
  sddt::python::RegisterSketch(m);
  sddt::python::RegisterModel(m);
  sddt::python::RegisterFit(m);
  sddt::python::RegisterBench(m);
  // As `sddt fit`: the network's batched passes use every core unless told otherwise; results
  // are identical for any count.
  sddt::SetDefaultInnThreads(std::max(1, static_cast<int>(std::thread::hardware_concurrency())));
  m.def("set_threads", &sddt::SetDefaultInnThreads, py::arg("threads"),
        "Threads of the batched network passes of models and fits made from now on "
        "(process-wide; results are identical for any count).");
  m.def("get_threads", &sddt::DefaultInnThreads, "The current default of set_threads.");
  m.def("solvers", []() {
    std::vector<std::string> names;
    for (sddt::Solver s : sddt::AllSolvers())
      if (sddt::IsAvailable(s)) names.emplace_back(sddt::ToString(s));
    return names;
  }, "The fit solvers this build has.");
}
