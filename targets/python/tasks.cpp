// iwpgpe.tasks: the paper's reaching and Wii cart-pole swing-up tasks as
// environments, each trial run by host-sim's Runner (targets/host-sim/
// episode_runner.hpp) through the lib tick controller on the sim plants:
// the trials of iwpgpe-host-sim --evaluate, bit for bit. A trial's sensor
// noise is keyed by its attempt number (1, 2, ... as host-sim counts every
// trial it starts), so a Python loop that evaluates in host-sim's order
// (the mean policy, then the N learning trials of each update, then the
// mean) meets the same noise; `attempts` reads and sets the counter.
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "episode_runner.hpp"
#include "iwpgpe/control/exploration.hpp"
#include "iwpgpe/pgpe_learner.hpp"
#include "pgpe_erased.hpp"
#include "python_module.hpp"

namespace py = pybind11;

namespace iwpgpe_py {
namespace {

template <class Env>
class Task {
 public:
  static constexpr int P = Env::Binding::kFeatures * Env::Binding::kJoints;
  using Learner = iwpgpe::PgpeLearner<double, P, kCapacity, kGenerations>;
  using Runner = host_sim::Runner<Env, Learner>;
  using Theta = typename Runner::Ctl::Parameters;

  Task() { (void)runner(0); }

  /// One trial of θ (P numbers): (discounted return, task metric).
  std::pair<double, double> evaluate(const py::handle& theta) {
    const InUse guard(in_use_);
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(theta);
    if (!a || a.ndim() != 1 || a.shape(0) != P) {
      iwpgpe_py::raise_status(iwpgpe::Status::kShapeMismatch, "evaluate() takes one theta of " + std::to_string(P) +
                                                                  " numbers (the task's features x joints)");
    }
    Theta t = Eigen::Map<const Theta>(a.data());
    check_finite(t, 0);
    typename Runner::Trial trial;
    Runner& r = runner(0);
    {
      py::gil_scoped_release free;
      trial = run(r, t, attempts_);
    }
    ++attempts_;
    check_completed(trial, 0);
    return {trial.return_value, trial.metric};
  }

  /// One trial per row of thetas (M, P): an (M, 2) array of (return,
  /// metric), the same as M evaluate() calls in row order (attempts
  /// attempts+1 .. attempts+M), on `threads` runners at once; the GIL is
  /// released while the trials run.
  py::array_t<double> evaluate_many(const py::handle& thetas, unsigned threads) {
    const InUse guard(in_use_);
    const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(thetas);
    if (!a || a.ndim() != 2 || a.shape(1) != P) {
      iwpgpe_py::raise_status(iwpgpe::Status::kShapeMismatch,
                              "evaluate_many() takes an (M, " + std::to_string(P) + ") array of theta rows");
    }
    const auto m = static_cast<std::size_t>(a.shape(0));
    std::vector<Theta> rows(m);
    for (std::size_t i = 0; i < m; ++i) {
      rows[i] = Eigen::Map<const Theta>(a.data() + i * static_cast<std::size_t>(P));
      check_finite(rows[i], i);
    }
    threads = std::max(1U, std::min<unsigned>(threads, static_cast<unsigned>(std::max<std::size_t>(m, 1))));
    for (unsigned w = 0; w < threads; ++w) { (void)runner(w); }
    std::vector<typename Runner::Trial> out(m);
    const std::uint64_t base = attempts_;
    {
      py::gil_scoped_release free;
      const auto work = [&](unsigned w) {
        for (std::size_t i = w; i < m; i += threads) { out[i] = run(*runners_[w], rows[i], base + i); }
      };
      if (threads == 1U) {
        work(0);
      } else {
        std::vector<std::thread> pool;
        for (unsigned w = 0; w < threads; ++w) { pool.emplace_back(work, w); }
        for (auto& t : pool) { t.join(); }
      }
    }
    attempts_ += m;
    py::array_t<double> result({static_cast<py::ssize_t>(m), static_cast<py::ssize_t>(2)});
    double* r = result.mutable_data();
    for (std::size_t i = 0; i < m; ++i) {
      check_completed(out[i], i);
      r[2 * i] = out[i].return_value;
      r[2 * i + 1] = out[i].metric;
    }
    return result;
  }

  /// A learner configured as iwpgpe-host-sim --task <this task> configures
  /// its own (iwpgpe::control::configure_learner: with scale_initial_stddev,
  /// tau0 from the binding's feature scales and this task's controller
  /// limits, else initial_stddev for all), mean 0 and `seed`: as
  /// iwpgpe.Pgpe (the same object: Pgpe.load of its checkpoint). Raises as
  /// Pgpe() does for a refused option; ValueError with configure_learner's
  /// status otherwise. Cost: one learner's configure and checkpoint.
  py::object pgpe(std::uint64_t seed, const py::object& preset, const py::kwargs& options) {
    const std::vector<std::uint8_t> blob = configured(seed, preset, options).second;
    return py::module_::import("iwpgpe").attr("Pgpe").attr("load")(
        py::bytes(reinterpret_cast<const char*>(blob.data()), blob.size()));
  }

  /// tau0 of every parameter of that learner (iwpgpe-host-sim
  /// --print-initial-stddev's line), an array of P.
  py::array_t<double> initial_stddev(const py::object& preset, const py::kwargs& options) {
    const auto l = configured(1, preset, options).first;
    py::array_t<double> out(static_cast<py::ssize_t>(P));
    for (int i = 0; i < P; ++i) { out.mutable_data()[i] = l->stddev()[i]; }
    return out;
  }

  std::uint64_t attempts() const { return attempts_; }
  void set_attempts(std::uint64_t a) { attempts_ = a; }

 private:
  /// The runners are this object's: a second Python thread calling into it
  /// while a call runs (the GIL released) is refused, not raced. Checked
  /// and cleared with the GIL held.
  struct InUse {
    explicit InUse(bool& flag) : f(flag) {
      if (f) { throw std::runtime_error("this task object is running trials for another thread: give each thread its own"); }
      f = true;
    }
    ~InUse() { f = false; }
    InUse(const InUse&) = delete;
    InUse& operator=(const InUse&) = delete;
    bool& f;
  };

  Runner& runner(unsigned w) {
    while (runners_.size() <= w) {
      auto r = std::make_unique<Runner>(false);
      if (r->config_status() != iwpgpe::Status::kOk) {
        iwpgpe_py::raise_status(r->config_status(), "the tick controller refused the task's configuration");
      }
      runners_.push_back(std::move(r));
    }
    return *runners_[w];
  }
  /// The trial of attempt number `before` + 1 (host-sim's count).
  static typename Runner::Trial run(Runner& r, const Theta& theta, std::uint64_t before) {
    r.restore_counts(before, r.faults());
    return r.evaluate(theta);
  }
  static void check_finite(const Theta& t, std::size_t row) {
    if (!t.allFinite()) {
      iwpgpe_py::raise_status(iwpgpe::Status::kNonFiniteInput, "theta (row " + std::to_string(row) +
                                                                   ") has a NaN or Inf (the controller refuses it)");
    }
  }
  static void check_completed(const typename Runner::Trial& t, std::size_t row) {
    if (!t.completed || !std::isfinite(t.return_value) || !std::isfinite(t.metric)) {
      throw std::runtime_error("the trial of row " + std::to_string(row) +
                               (t.completed ? " gave a non-finite return or metric"
                                            : " did not complete (the rollout faulted)"));
    }
  }

  /// configure_learner's view of a bare learner: what it reads of a controller.
  struct LearnerOnly {
    using BindingType = typename Env::Binding;
    using Parameters = typename Learner::Vector;
    Learner* l;
    Learner& learner() { return *l; }
  };

  /// The learner of pgpe() and its checkpoint.
  std::pair<std::unique_ptr<Learner>, std::vector<std::uint8_t>> configured(std::uint64_t seed, const py::object& preset,
                                                                             const py::kwargs& options) {
    const iwpgpe::PgpeConfig<double> c = iwpgpe_py::pgpe_config(preset, options);
    auto l = std::make_unique<Learner>();
    LearnerOnly view{l.get()};
    const iwpgpe::Status s = iwpgpe::control::configure_learner(view, c, runner(0).controller().config(),
                                                                Learner::Vector::Zero(), seed);
    if (s != iwpgpe::Status::kOk) { iwpgpe_py::raise_status(s, "configure_learner refused the configuration"); }
    std::vector<std::uint8_t> blob(Learner::kCheckpointBytes);
    std::size_t written = 0;
    const iwpgpe::Status w = l->save(blob.data(), blob.size(), &written);
    if (w != iwpgpe::Status::kOk) { iwpgpe_py::raise_status(w, "PgpeLearner::save"); }
    blob.resize(written);
    return {std::move(l), std::move(blob)};
  }

  std::vector<std::unique_ptr<Runner>> runners_;  ///< one per thread of evaluate_many
  std::uint64_t attempts_ = 0;
  bool in_use_ = false;
};

template <class Env>
void add_task(py::module_& t, const char* cls, const char* doc) {
  using T = Task<Env>;
  py::class_<T>(t, cls, doc)
      .def(py::init<>())
      .def("evaluate", &T::evaluate, py::arg("theta"),
           "One trial of theta (a vector of dimension numbers): (discounted return, metric). The attempt counter "
           "goes up by one (it keys the trial's sensor noise, as in iwpgpe-host-sim).")
      .def("evaluate_many", &T::evaluate_many, py::arg("thetas"), py::arg("threads") = 1U,
           "One trial per row of thetas (M, dimension): an (M, 2) array of (return, metric), the same as M "
           "evaluate() calls in row order; the GIL is released, `threads` runners work at once.")
      .def("pgpe", &T::pgpe, py::arg("seed") = 1, py::arg("preset") = py::none(),
           "pgpe(seed=1, preset=None, **options): an iwpgpe.Pgpe configured as iwpgpe-host-sim configures its "
           "learner for this task: with scale_initial_stddev=True, tau0 from the task's feature scales "
           "(initial_stddev_position / _velocity / _bias, as --feature-stddev), else initial_stddev for all.")
      .def("initial_stddev", &T::initial_stddev, py::arg("preset") = py::none(),
           "initial_stddev(preset=None, **options): tau0 per parameter of pgpe(**options) "
           "(iwpgpe-host-sim --print-initial-stddev).")
      .def_property("attempts", &T::attempts, &T::set_attempts,
                    "trials started so far (the next trial is attempt attempts + 1)")
      .def_property_readonly_static("dimension", [](const py::object&) { return T::P; })
      .def_property_readonly_static("name", [](const py::object&) { return Env::kTaskName; })
      .def_property_readonly_static("metric_name", [](const py::object&) { return Env::kMetricName; })
      .def_property_readonly_static("reference_return", [](const py::object&) { return Env::kReferenceReturn; });
}

}  // namespace

void add_tasks(py::module_& m) {
  py::module_ t = m.def_submodule("tasks", "The paper's tasks on the sim plants, through the lib tick controller");
  add_task<host_sim::ReachingEnv>(
      t, "Reaching",
      "The 5-joint arm reaching task (P = 55): metric final_hand_distance_m, the hand's distance from the target "
      "at the trial's end, m.");
  add_task<host_sim::CartPoleEnv>(
      t, "CartPole",
      "The Wii cart-pole swing-up (P = 75): metric upright_time_s, the longest time the pole stays within 0.3 rad "
      "of upright, s of 1 s.");
  py::module_::import("sys").attr("modules")["iwpgpe.tasks"] = t;
}

}  // namespace iwpgpe_py
