// Controllers written in Python (rovbench.Controller, python/rovbench/controller.py) as controller
// types of the library, so that every run function takes them where it takes a controller's name
// (bind_controller.cc). Runs call them from threads that do not hold the GIL (Monte Carlo workers,
// a run with the GIL released): every call into Python takes it first.
#pragma once

#include <pybind11/pybind11.h>

#include <memory>
#include <string>

#include "rovbench/control/factory.h"

namespace rovbench::python {

/// A type whose builder calls `cls_or_factory` (a class, or any callable taking no arguments) under
/// the GIL for a fresh instance per run. The builder throws InputError when the instance lacks a
/// callable update(self, t, dt, state, reference) or has an `output` other than "wrench" or
/// "commands". `label` names it in results and messages.
std::shared_ptr<const ControllerType> PythonControllerType(pybind11::object cls_or_factory,
                                                           std::string label);

/// A type whose builder hands out `instance` itself, for a single run with an instance the caller
/// made; checked as PythonControllerType checks its instances.
std::shared_ptr<const ControllerType> PythonControllerInstanceType(pybind11::object instance,
                                                                   std::string label);

/// The spec of a Python controller argument: a class, an object with an `update` attribute (an
/// instance) or another callable (a factory), labelled `label` or, when that is
/// "", by the `name` attribute of the instance, class or factory, else its class's or its own name. With
/// `instances_allowed` false an instance is an InputError telling to pass its class: such a caller needs a
/// fresh one per run. `what` names the argument in messages ("montecarlo: controllers"); TypeError for
/// anything else.
ControllerSpec PythonControllerSpec(const pybind11::object& arg, const std::string& label,
                                    bool instances_allowed, const std::string& what);

}  // namespace rovbench::python
