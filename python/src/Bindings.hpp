#pragma once
//! The parts of the `latnav._latnav` extension module, one per latnav module (python/src/*.cpp),
//! called in dependency order from Module.cpp.
#include <pybind11/pybind11.h>

namespace latnav::python {

void bindCore(pybind11::module_& m);        // CoreBindings.cpp: geometry, metrics, trajectories
void bindCostlayers(pybind11::module_& m);  // CostlayerBindings.cpp: ROS maps, feature sets and stacks
void bindLearn(pybind11::module_& m);       // LearnBindings.cpp: demonstrations, MaxEnt IOC, behaviours
void bindNavstack(pybind11::module_& m);    // NavstackBindings.cpp: profiles, stacks, plans, grid planner
void bindSim(pybind11::module_& m);         // SimBindings.cpp: worlds, the demonstrator, driving

}  // namespace latnav::python
