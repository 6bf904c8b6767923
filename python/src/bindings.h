// Pieces of the _loadkit module defined in separate files (module.cc is the entry point).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "kitchen/model.h"
#include "python/src/env_core.h"

namespace python {

// The task of a slug; std::invalid_argument naming the known tasks otherwise.
kitchen::TaskId task_or_throw(const std::string& slug);
// An env's configuration from the Python arguments; std::invalid_argument for an unknown
// task or a visibility that is not "pixel-box" or "rendered" (core_init checks the rest).
EnvConfig env_config(const std::string& task, int patch, int max_steps,
                     const std::string& visibility, int layout);
// Policy (run checkpoints), record/replay of trace files, the C++ side of the bench.
void bind_agent(pybind11::module_& m);

}  // namespace python
