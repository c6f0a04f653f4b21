#pragma once
// The parts of the module `sddt._sddt`, one per concern; module.cpp calls them in order.
#include <pybind11/pybind11.h>

namespace sddt::python {

void RegisterSketch(pybind11::module_& m);  // Sketch, read_sketch, validate, project, extract
void RegisterModel(pybind11::module_& m);   // Model, Policy, rollout
void RegisterFit(pybind11::module_& m);     // fit
void RegisterBench(pybind11::module_& m);   // bench_* (bench/dask_bench.py)

}  // namespace sddt::python
