#include "options.hpp"

#include <cstdlib>
#include <cstring>
#include <string>

namespace host_sim {

const char* usage() {
  return "usage: iwpgpe-host-sim [options]\n"
         "Learns the paper's tasks on the sim plants through the lib tick controller.\n"
         "  --task reaching|cart-pole        (reaching)\n"
         "  --learner iwpgpe|pgpe|reinforce|iwpgpe-adaptive   (iwpgpe)\n"
         "  --seed S                         (1)\n"
         "  --updates K                      (100)\n"
         "  --N n                            new rollouts per update (5)\n"
         "  --Nprime n                       reused rollouts, IW-PGPE, max 64 (10)\n"
         "  --learning-rate e                (0.6; the paper: --step-rule fixed --learning-rate 0.1)\n"
         "  --initial-stddev s               tau (PGPE) / action sigma (REINFORCE) (0.5)\n"
         "  --min-stddev s --max-stddev s    (1e-3, 10)\n"
         "  --weighting plain|self-normalized|truncated|balance   (plain)\n"
         "  --baseline optimal|zero|mean     (optimal)\n"
         "  --step-rule normalized|fixed     (normalized)\n"
         "  --min-ess-fraction f             iwpgpe-adaptive acceptance (0.5)\n"
         "  --truncation-factor c            truncated weights cap, 0 = sqrt(N') (0)\n"
         "  --symmetric                      symmetric (mirrored) PGPE sampling\n"
         "  --fixed-stddev                   learn the mean only\n"
         "  --csv FILE|-                     learning curve, one row per update (-: stdout)\n"
         "  --no-csv                         no learning curve\n"
         "  --quiet                          no progress on stderr\n"
         "  --evaluate                       read theta vectors (one per line) on stdin, print returns\n"
         "  --bench                          report per-phase tick cost after the run\n";
}

bool parse_options(int argc, char** argv, Options& o, std::string& error) {
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    const auto value = [&](const char*& out) {
      if (i + 1 >= argc) {
        error = "missing value for " + a;
        return false;
      }
      out = argv[++i];
      return true;
    };
    const auto number = [&](double& out) {
      const char* v = nullptr;
      if (!value(v)) { return false; }
      char* end = nullptr;
      out = std::strtod(v, &end);
      if (end == v || *end != '\0') {
        error = "bad number for " + a + ": " + v;
        return false;
      }
      return true;
    };
    const auto count = [&](auto& out) {
      double d = 0;
      if (!number(d)) { return false; }
      if (d < 0 || d != static_cast<double>(static_cast<std::uint64_t>(d))) {
        error = "expected a non-negative integer for " + a;
        return false;
      }
      out = static_cast<std::remove_reference_t<decltype(out)>>(d);
      return true;
    };
    const auto text = [&](std::string& out) {
      const char* v = nullptr;
      if (!value(v)) { return false; }
      out = v;
      return true;
    };
    bool ok = true;
    if (a == "--task") { ok = text(o.task); }
    else if (a == "--learner") { ok = text(o.learner); }
    else if (a == "--seed") { ok = count(o.seed); }
    else if (a == "--updates") { ok = count(o.updates); }
    else if (a == "--N") { ok = count(o.samples_per_update); }
    else if (a == "--Nprime") { ok = count(o.reuse_window); }
    else if (a == "--learning-rate") { ok = number(o.learning_rate); }
    else if (a == "--initial-stddev") { ok = number(o.initial_stddev); }
    else if (a == "--min-stddev") { ok = number(o.min_stddev); }
    else if (a == "--max-stddev") { ok = number(o.max_stddev); }
    else if (a == "--weighting") { ok = text(o.weighting); }
    else if (a == "--baseline") { ok = text(o.baseline); }
    else if (a == "--step-rule") { ok = text(o.step_rule); }
    else if (a == "--min-ess-fraction") { ok = number(o.min_ess_fraction); }
    else if (a == "--truncation-factor") { ok = number(o.truncation_factor); }
    else if (a == "--symmetric") { o.symmetric = true; }
    else if (a == "--fixed-stddev") { o.fixed_stddev = true; }
    else if (a == "--csv") { ok = text(o.csv); }
    else if (a == "--no-csv") { o.csv.clear(); }
    else if (a == "--quiet") { o.quiet = true; }
    else if (a == "--evaluate") { o.evaluate = true; }
    else if (a == "--bench") { o.bench = true; }
    else if (a == "--help" || a == "-h") { o.help = true; }
    else {
      error = "unknown option " + a;
      return false;
    }
    if (!ok) { return false; }
  }
  if (o.task != "reaching" && o.task != "cart-pole") { error = "unknown task " + o.task; return false; }
  if (o.learner != "iwpgpe" && o.learner != "pgpe" && o.learner != "reinforce" && o.learner != "iwpgpe-adaptive") {
    error = "unknown learner " + o.learner;
    return false;
  }
  return true;
}

}  // namespace host_sim
