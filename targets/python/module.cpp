// The Python module iwpgpe (pybind11): ask/tell over the library's
// PgpeLearner (pgpe_erased.hpp), its options from the schema
// (iwpgpe/pgpe_schema.h), and the paper's tasks through host-sim's episode
// runner (tasks.cpp). The top-level README.md, "From Python": build, import, API.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "iwpgpe/pgpe_learner.hpp"
#include "iwpgpe/port/file_store.hpp"
#include "iwpgpe/port/run_record.hpp"
#include "iwpgpe/schema.hpp"
#include "pgpe_dims.hpp"
#include "pgpe_erased.hpp"
#include "python_module.hpp"
#include "schema_text.hpp"

namespace py = pybind11;

namespace iwpgpe_py {

using iwpgpe::schema::Range;

[[noreturn]] void raise_status(Status s, const std::string& what) {
  throw py::value_error(std::string(iwpgpe::status_name(s)) + ": " + what);
}

namespace {

// ---- dimensions -------------------------------------------------------------

std::string compiled_dimensions_text() {
  std::string out;
  std::size_t i = 0;
  const std::size_t n = sizeof kDimensions / sizeof kDimensions[0];
  while (i < n) {
    std::size_t j = i;
    while (j + 1 < n && kDimensions[j + 1] == kDimensions[j] + 1) { ++j; }
    if (!out.empty()) { out += ", "; }
    out += std::to_string(kDimensions[i]);
    if (j > i) { out += ".." + std::to_string(kDimensions[j]); }
    i = j + 1;
  }
  return out;
}

std::unique_ptr<ErasedPgpe> make_pgpe(long dimension) {
  for (const DimBlock& b : kDimBlocks) {
    if (dimension >= b.first && dimension <= b.last) { return b.get(static_cast<int>(dimension))(); }
  }
  int below = 0;
  int above = 0;
  for (const int d : kDimensions) {
    if (d < dimension) { below = d; }
    if (d > dimension && above == 0) { above = d; }
  }
  std::string nearest;
  if (below > 0) { nearest = std::to_string(below); }
  if (above > 0) { nearest += (nearest.empty() ? "" : " or ") + std::to_string(above); }
  throw py::value_error("unsupported: no learner of dimension " + std::to_string(dimension) +
                        " is compiled into this module (P is a template parameter of PgpeLearner); the nearest: " +
                        nearest + "; compiled: " + compiled_dimensions_text() +
                        " (rebuild with -DIWPGPE_PYTHON_DIMENSIONS=\"...;" + std::to_string(dimension) +
                        "\" to add it)");
}

// ---- options: one per row of iwpgpe/pgpe_schema.h ------------------------------

/// A row as Python sees it: its field's value in and out of a Config, its
/// range read with the module's learners' Scalar (double) and capacity.
struct Row {
  const char* name;
  const char* kind;   ///< REAL, U32, BOOL or the enum's kind
  Range range;
  double lo;
  double hi;
  const char* flag;      ///< iwpgpe-host-sim's flag, or null
  const char* flag_off;  ///< BOOL: the flag that sets 0, or null
  const char* scope;
  const char* help;
  void (*set)(Config&, py::handle, const Row&);
  py::object (*get)(const Config&);
  std::string (*range_text)(const Row&);
  std::string (*choices)();
};

std::string value_text(py::handle v) { return py::repr(v).cast<std::string>(); }

void set_field(double& field, py::handle v, const Row& r) {
  if (py::isinstance<py::bool_>(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v))) {
    throw py::type_error(std::string(r.name) + " takes a real number, not " + value_text(v));
  }
  const double d = v.cast<double>();
  const bool ok = std::isfinite(d) && (r.range == Range::kLO_OPEN ? d > r.lo : d >= r.lo) && d <= r.hi;
  if (!ok) {
    throw py::value_error(std::string(r.name) + "=" + value_text(v) + " is out of range " +
                          iwpgpe_targets::range_text(r.range, r.lo, r.hi));
  }
  field = d;
}
void set_field(std::uint32_t& field, py::handle v, const Row& r) {
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v)) {
    throw py::type_error(std::string(r.name) + " takes an integer, not " + value_text(v));
  }
  const long long n = v.cast<long long>();
  if (n < static_cast<long long>(r.lo) || n > static_cast<long long>(r.hi)) {
    throw py::value_error(std::string(r.name) + "=" + value_text(v) + " is out of range " +
                          std::to_string(static_cast<long long>(r.lo)) + " .. " +
                          std::to_string(static_cast<long long>(r.hi)));
  }
  field = static_cast<std::uint32_t>(n);
}
void set_field(bool& field, py::handle v, const Row& r) {
  if (!py::isinstance<py::bool_>(v)) {
    throw py::type_error(std::string(r.name) + " takes True or False, not " + value_text(v));
  }
  field = v.cast<bool>();
}
template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
void set_field(E& field, py::handle v, const Row& r) {
  E e{};
  if (!py::isinstance<py::str>(v) || !iwpgpe_targets::parse_choice(v.cast<std::string>(), e)) {
    throw py::value_error(std::string(r.name) + "=" + value_text(v) + ": expected one of " +
                          iwpgpe_targets::choice_names<E>());
  }
  field = e;
}

py::object to_py(double v) { return py::float_(v); }
py::object to_py(std::uint32_t v) { return py::int_(v); }
py::object to_py(bool v) { return py::bool_(v); }
template <class E, std::enable_if_t<std::is_enum_v<E>, int> = 0>
py::object to_py(E v) {
  return py::str(iwpgpe_targets::choice_name(v));
}

template <class T>
std::string range_of(const Row& r) {
  if constexpr (std::is_same_v<T, double>) {
    return iwpgpe_targets::range_text(r.range, r.lo, r.hi);
  } else if constexpr (std::is_same_v<T, std::uint32_t>) {
    return std::to_string(static_cast<long long>(r.lo)) + " .. " + std::to_string(static_cast<long long>(r.hi));
  } else {
    return "";
  }
}
template <class T>
std::string choices_of() {
  if constexpr (std::is_enum_v<T>) {
    return iwpgpe_targets::choice_names<T>();
  } else {
    return "";
  }
}

/// The bounds of the table read in the module's learners' scope (as
/// host-sim's LearnerFlags reads them).
struct RowScope : iwpgpe_targets::SchemaBounds<kCapacity, kGenerations> {

  static std::vector<Row> rows() {
    std::vector<Row> out;
#define IWPGPE_PY_ROW_(name, kind, def, range, lo, hi, slot, flag, flag_off, scope, help)                          \
  out.push_back(Row{#name, #kind, Range::k##range, static_cast<double>(lo), static_cast<double>(hi), flag, flag_off, \
                    #scope, help, [](Config& c, py::handle v, const Row& r) { set_field(c.name, v, r); },           \
                    [](const Config& c) { return to_py(c.name); },                                                   \
                    [](const Row& r) { return range_of<decltype(Config::name)>(r); },                                \
                    []() { return choices_of<decltype(Config::name)>(); }});
    IWPGPE_PGPE_TABLE(IWPGPE_PY_ROW_)
#undef IWPGPE_PY_ROW_
    return out;
  }
};

const std::vector<Row>& rows() {
  static const std::vector<Row> r = RowScope::rows();
  return r;
}

Config default_config() { return RowScope::L::default_config(); }

/// Pgpe.options(): one dict per row, in the schema's order.
py::list options_list() {
  py::list out;
  const Config d = default_config();
  for (const Row& r : rows()) {
    py::dict o;
    o["name"] = r.name;
    o["kind"] = r.kind;
    o["default"] = r.get(d);
    o["range"] = r.range_text(r);
    o["choices"] = r.choices();
    o["scope"] = r.scope;
    o["flag"] = r.flag != nullptr ? py::object(py::str(std::string("--") + r.flag)) : py::object(py::none());
    o["flag_off"] = r.flag_off != nullptr ? py::object(py::str(std::string("--") + r.flag_off)) : py::object(py::none());
    o["help"] = r.help;
    out.append(o);
  }
  return out;
}

/// Pgpe.help(): the options as text, a line each, as iwpgpe-host-sim --help
/// lists them (the same rows, help and ranges), spelled as keyword arguments.
std::string options_help() {
  std::string out = "iwpgpe.Pgpe(dimension, seed=1, preset=None, **options): every option left out keeps the "
                    "library's default\n(PgpeLearner::default_config(); preset 'paper': PgpeConfig::paper(), "
                    "'pgpe-clipup': PgpeConfig::pgpe_clipup()).\n";
  const Config d = default_config();
  for (const Row& r : rows()) {
    std::string left = std::string("  ") + r.name + "=";
    const std::string ch = r.choices();
    left += !ch.empty() ? ch : std::string(r.kind) == "BOOL" ? "True|False" : std::string(r.kind) == "U32" ? "n" : "x";
    if (left.size() < 44) { left.resize(44, ' '); } else { left += ' '; }
    const std::string range = r.range_text(r);
    const std::string scope = r.scope;
    out += left + r.help + (range.empty() ? "" : ", " + range) + " (" + value_text(r.get(d)) + ")" +
           (scope == "IW" ? " (IW-PGPE)" : scope == "NATURAL" ? " (natural step)"
                                         : scope == "ADAPTIVE" ? " (natural and clipup steps)" : "") +
           "\n";
  }
  return out;
}

/// The configuration of Pgpe(preset=..., **options), checked as host-sim
/// checks its command line (each value against its row; the cross-field
/// conditions said by name), the library's validate() having the last word.
Config build_config(const py::object& preset, const py::kwargs& options) {
  Config c = default_config();
  if (!preset.is_none()) {
    const std::string p = py::str(preset);
    if (p == "paper") {
      c = Config::paper();
    } else if (p == "pgpe-clipup") {
      c = Config::pgpe_clipup();
    } else if (p != "default") {
      throw py::value_error("preset=" + value_text(preset) + ": expected 'default', 'paper' or 'pgpe-clipup'");
    }
  }
  for (const auto& kv : options) {
    const std::string key = py::str(kv.first);
    const Row* row = nullptr;
    for (const Row& r : rows()) {
      if (key == r.name) { row = &r; }
    }
    if (row == nullptr) {
      throw py::type_error("Pgpe() got an unknown option '" + key + "' (iwpgpe.Pgpe.options() lists them)");
    }
    row->set(c, kv.second, *row);
  }
  const auto refuse = [](const std::string& why) { raise_status(Status::kInvalidConfig, why); };
  if (c.estimator == iwpgpe::Estimator::kImportanceWeighted && c.reuse_window < c.samples_per_update) {
    refuse("reuse_window " + std::to_string(c.reuse_window) + " is below samples_per_update " +
           std::to_string(c.samples_per_update) + ": N' must be at least N");
  }
  if (c.symmetric_sampling && c.samples_per_update % 2U != 0U) {
    refuse("symmetric_sampling needs an even samples_per_update (N = " + std::to_string(c.samples_per_update) + ")");
  }
  if (!(c.min_stddev <= c.initial_stddev && c.initial_stddev <= c.max_stddev)) {
    refuse("need min_stddev <= initial_stddev <= max_stddev");
  }
  const Status s = RowScope::L::validate(c);
  if (s != Status::kOk) { raise_status(s, "the library's PgpeLearner::validate() refused the configuration"); }
  return c;
}

py::dict report_dict(const Report& r) {
  py::dict d;
  d["status"] = iwpgpe::status_name(r.status);
  d["window"] = r.window;
  d["effective_sample_size"] = r.effective_sample_size;
  d["baseline"] = r.baseline;
  d["mean_return"] = r.mean_return;
  d["return_stddev"] = r.return_stddev;
  d["max_log_weight"] = r.max_log_weight;
  d["step_norm"] = r.step_norm;
  d["step_shrink"] = r.step_shrink;
  d["kl_divergence"] = r.kl_divergence;
  d["renyi2_divergence"] = r.renyi2_divergence;
  d["generation"] = r.generation;
  d["step_z_norm"] = r.step_z_norm;
  d["step_cosine"] = r.step_cosine;
  d["inner_steps"] = r.inner_steps;
  d["final_ess"] = r.final_ess;
  d["rate_factor"] = r.rate_factor;
  d["path_length"] = r.path_length;
  d["updates_since_best"] = r.updates_since_best;
  d["restarted"] = r.restarted;
  return d;
}

// ---- the learner ------------------------------------------------------------

/// iwpgpe.Pgpe: one PgpeLearner<double, P, 64, 16> and the batch asked of it.
class Pgpe {
 public:
  Pgpe(long dimension, std::uint64_t seed, const py::object& preset, const py::kwargs& options)
      : impl_(make_pgpe(dimension)) {
    const Config c = build_config(preset, options);
    const std::vector<double> zero(static_cast<std::size_t>(dimension), 0.0);
    const Status s = impl_->configure(c, zero.data(), seed);
    if (s != Status::kOk) { raise_status(s, "PgpeLearner::configure refused the configuration"); }
    asked_.resize(static_cast<std::size_t>(impl_->config().samples_per_update) * static_cast<std::size_t>(dimension));
  }
  explicit Pgpe(std::unique_ptr<ErasedPgpe> impl) : impl_(std::move(impl)) {
    asked_.resize(static_cast<std::size_t>(impl_->config().samples_per_update) *
                  static_cast<std::size_t>(impl_->dimension()));
  }

  int dimension() const { return impl_->dimension(); }
  std::uint32_t population() const { return impl_->config().samples_per_update; }

  py::array_t<double> ask() {
    const auto n = static_cast<py::ssize_t>(population());
    const auto p = static_cast<py::ssize_t>(dimension());
    if (!pending_) {
      const Status s = impl_->ask(asked_.data());
      if (s != Status::kOk) { raise_status(s, "the learner's draw() refused"); }
      pending_ = true;
    }
    py::array_t<double> out({n, p});
    std::memcpy(out.mutable_data(), asked_.data(), asked_.size() * sizeof(double));
    return out;
  }

  void tell(const py::handle& returns) {
    if (!pending_) { raise_status(Status::kNoPendingRollout, "tell() without an ask() before it (or a second tell())"); }
    const auto r = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(returns);
    if (!r) { throw py::type_error("tell() takes a sequence of real returns"); }
    const std::size_t n = population();
    if (r.ndim() != 1 || static_cast<std::size_t>(r.shape(0)) != n) {
      raise_status(Status::kShapeMismatch, "tell() takes " + std::to_string(n) + " returns (one per asked theta), got " +
                                               (r.ndim() == 1 ? std::to_string(r.shape(0)) : "an array of " +
                                                                    std::to_string(r.ndim()) + " dimensions"));
    }
    const double* v = r.data();
    for (std::size_t i = 0; i < n; ++i) {
      if (!std::isfinite(v[i])) {
        raise_status(Status::kNonFiniteInput, "return " + std::to_string(i) + " is " + std::to_string(v[i]) +
                                                  " (nothing was recorded; tell() again with finite returns)");
      }
    }
    Report rep;
    const Status s = impl_->tell(asked_.data(), v, rep);
    if (s == Status::kNonFiniteInput || s == Status::kCorruptData || s == Status::kRolloutInProgress ||
        s == Status::kUpdateDue || s == Status::kNoPendingRollout) {
      raise_status(s, "the learner refused the batch");
    }
    report_ = rep;
    has_report_ = true;
    pending_ = false;
    ++tells_;
  }

  py::array_t<double> vector(const double* d) const {
    py::array_t<double> out(static_cast<py::ssize_t>(dimension()));
    std::memcpy(out.mutable_data(), d, static_cast<std::size_t>(dimension()) * sizeof(double));
    return out;
  }
  py::array_t<double> mean() const { return vector(impl_->mean()); }
  py::array_t<double> stddev() const { return vector(impl_->stddev()); }
  py::object report() const { return has_report_ ? py::object(report_dict(report_)) : py::object(py::none()); }
  py::dict config() const {
    py::dict d;
    for (const Row& r : rows()) { d[r.name] = r.get(impl_->config()); }
    return d;
  }
  std::uint32_t generation() const { return impl_->generation(); }
  std::uint64_t tells() const { return tells_; }
  bool pending() const { return pending_; }

  py::bytes save() const {
    std::string out(impl_->checkpoint_bytes(), '\0');
    std::size_t written = 0;
    const Status s = impl_->save(reinterpret_cast<std::uint8_t*>(out.data()), out.size(), &written);
    if (s != Status::kOk) { raise_status(s, "PgpeLearner::save"); }
    out.resize(written);
    return py::bytes(out);
  }

  static Pgpe load(const py::bytes& blob) {
    const std::string data = blob;
    const auto* p = reinterpret_cast<const std::uint8_t*>(data.data());
    std::size_t size = data.size();
    const auto u32 = [](const std::uint8_t* b) {
      return static_cast<std::uint32_t>(b[0]) | static_cast<std::uint32_t>(b[1]) << 8U |
             static_cast<std::uint32_t>(b[2]) << 16U | static_cast<std::uint32_t>(b[3]) << 24U;
    };
    // iwpgpe-host-sim's --checkpoint file: the port FileStore's 16-byte
    // header ("IWF1", port/file_store.hpp), then a run record (the CAN
    // controller's record too), whose header the learner's checkpoint follows.
    using iwpgpe::port::kFileStoreHeaderBytes;
    using iwpgpe::port::kFileStoreMagic;
    if (size >= kFileStoreHeaderBytes && u32(p) == kFileStoreMagic) {
      p += kFileStoreHeaderBytes;
      size -= kFileStoreHeaderBytes;
    }
    if (size >= iwpgpe::port::kRunRecordHeaderBytes && u32(p) == iwpgpe::port::kRunRecordMagic) {
      p += iwpgpe::port::kRunRecordHeaderBytes;
      size -= iwpgpe::port::kRunRecordHeaderBytes;
    }
    long dim = 1;  // a blob too short or of another kind: the learner's own load() says why
    if (size >= iwpgpe::checkpoint::kHeaderBytes && u32(p) == iwpgpe::checkpoint::kMagic &&
        p[6] == static_cast<std::uint8_t>(iwpgpe::checkpoint::LearnerKind::kPgpe)) {
      dim = static_cast<long>(p[8] | p[9] << 8U);
    }
    auto impl = make_pgpe(dim);
    const Status s = impl->load(p, size);
    if (s != Status::kOk) {
      raise_status(s, "PgpeLearner<double, " + std::to_string(dim) + ", 64, 16>::load refused the checkpoint");
    }
    return Pgpe(std::move(impl));
  }

  std::size_t sizeof_learner() const { return impl_->sizeof_learner(); }

 private:
  std::unique_ptr<ErasedPgpe> impl_;
  std::vector<double> asked_;  ///< the batch ask() returned, N rows of P
  bool pending_ = false;
  Report report_{};
  bool has_report_ = false;
  std::uint64_t tells_ = 0;
};

}  // namespace

Config pgpe_config(const py::object& preset, const py::kwargs& options) { return build_config(preset, options); }

}  // namespace iwpgpe_py

PYBIND11_MODULE(iwpgpe, m) {
  using iwpgpe_py::Pgpe;
  m.doc() = "IW-PGPE: ask/tell over the heap-free C++ PgpeLearner, and the paper's tasks (iwpgpe.tasks)";
  m.attr("__version__") = IWPGPE_PY_VERSION;
  m.attr("DIMENSIONS") = py::cast(std::vector<int>(std::begin(iwpgpe_py::kDimensions), std::end(iwpgpe_py::kDimensions)));
  m.attr("CAPACITY") = iwpgpe_py::kCapacity;
  py::class_<Pgpe>(m, "Pgpe",
                   "Pgpe(dimension, seed=1, preset=None, **options): the library's PgpeLearner<double, P, 64, 16>.\n"
                   "ask() -> ndarray (N, P), tell(returns), mean, stddev, report, save() -> bytes, Pgpe.load(bytes).\n"
                   "Options: Pgpe.options() / print(Pgpe.help()). Returns are maximised.")
      .def(py::init<long, std::uint64_t, const py::object&, const py::kwargs&>(), py::arg("dimension"),
           py::arg("seed") = 1, py::arg("preset") = py::none())
      .def("ask", &Pgpe::ask,
           "The next N = samples_per_update theta, shape (N, P) (mirrored pairs under symmetric_sampling). "
           "A second ask() before tell() returns the same batch.")
      .def("tell", &Pgpe::tell, py::arg("returns"),
           "The N returns of the asked batch (maximised), then one update. ValueError with the library's status "
           "name: non_finite_input (NaN/Inf), shape_mismatch (wrong length), no_pending_rollout (no ask() before).")
      .def_property_readonly("mean", &Pgpe::mean, "eta, the mean policy (a copy)")
      .def_property_readonly("stddev", &Pgpe::stddev, "tau, per parameter (a copy)")
      .def_property_readonly("report", &Pgpe::report, "the last update's UpdateReport as a dict (None before any)")
      .def_property_readonly("config", &Pgpe::config, "every option's value, as a dict")
      .def_property_readonly("dimension", &Pgpe::dimension)
      .def_property_readonly("population", &Pgpe::population, "N, the theta per ask()")
      .def_property_readonly("generation", &Pgpe::generation, "successful updates so far")
      .def_property_readonly("tells", &Pgpe::tells, "tell() calls so far in this object")
      .def_property_readonly("pending", &Pgpe::pending, "an asked batch awaits tell()")
      .def_property_readonly("sizeof_learner", &Pgpe::sizeof_learner, "bytes of the C++ learner object")
      .def("save", &Pgpe::save,
           "The learner's checkpoint (iwpgpe/checkpoint.hpp; the C++ learner of the same P loads it). An asked "
           "batch is not saved: the loaded learner asks it again.")
      .def_static("load", &Pgpe::load, py::arg("checkpoint"),
                  "A learner from a checkpoint (save()'s bytes, a C++ PgpeLearner<double, P, 64, 16>'s, or an "
                  "iwpgpe-host-sim --checkpoint file). ValueError with the library's status name otherwise.")
      .def_static("options", &iwpgpe_py::options_list,
                  "One dict per option (the rows of iwpgpe/pgpe_schema.h): name, kind, default, range, choices, "
                  "scope, flag and flag_off (iwpgpe-host-sim's; flag_off: a bool's False), help.")
      .def_static("help", &iwpgpe_py::options_help, "The options as text, as iwpgpe-host-sim --help lists them.");
  iwpgpe_py::add_tasks(m);
}
