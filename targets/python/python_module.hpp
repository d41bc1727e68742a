// What the module's translation units share (module.cpp, tasks.cpp).
#pragma once

#include <pybind11/pybind11.h>

#include <string>

#include "iwpgpe/pgpe_config.hpp"
#include "iwpgpe/status.hpp"

namespace iwpgpe_py {

/// Raises ValueError("<status name>: <what>"): the library's Status as the
/// Python error's first word, as the C ABI and the programs name it.
[[noreturn]] void raise_status(iwpgpe::Status s, const std::string& what);

/// The configuration of Pgpe(preset=..., **options) (module.cpp): each
/// option checked against its schema row, the cross-field conditions and the
/// library's validate(); raises ValueError / TypeError naming the option.
iwpgpe::PgpeConfig<double> pgpe_config(const pybind11::object& preset, const pybind11::kwargs& options);

/// iwpgpe.tasks: Reaching, CartPole (tasks.cpp).
void add_tasks(pybind11::module_& m);

}  // namespace iwpgpe_py
