// Pieces of the _loadkit module defined in separate files (module.cc is the entry point).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "kitchen/model.h"

namespace python {

// The task of a slug; std::invalid_argument naming the known tasks otherwise.
kitchen::TaskId task_or_throw(const std::string& slug);
// Policy (run checkpoints), record/replay of trace files, the C++ side of the bench.
void bind_agent(pybind11::module_& m);

}  // namespace python
