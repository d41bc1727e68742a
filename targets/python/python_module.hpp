// What the module's translation units share (module.cpp, tasks.cpp).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "iwpgpe/status.hpp"

namespace iwpgpe_py {

/// Raises ValueError("<status name>: <what>"): the library's Status as the
/// Python error's first word, as the C ABI and the programs name it.
[[noreturn]] void raise_status(iwpgpe::Status s, const std::string& what);

/// iwpgpe.tasks: Reaching, CartPole (tasks.cpp).
void add_tasks(pybind11::module_& m);

}  // namespace iwpgpe_py
