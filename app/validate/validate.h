#pragma once
// decm validate's parts: the experiments (specs.cpp), what one run measures
// (measure.cpp), the paper's claims as a table of small functions (claims_*.cpp, the
// table in claims.cpp) and the Markdown report that loops over it (report.cpp).
// Plain values and functions, used by the command's one thread.
#include <cstdint>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "app/batch.h"
#include "app/figure_runs.h"
#include "engine/stages.h"

namespace decm::app::validate {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

enum class Size { Tiny, Reduced, Full };
const char* size_name(Size size);

// ---------------------------------------------------------------- small statistics
// Mean, sample standard deviation and range of the finite values of a list.
struct Stat {
  double mean = kNaN, sd = kNaN, min = kNaN, max = kNaN;
  int n = 0;
};
Stat stat_of(const std::vector<double>& v);
double se_of(const Stat& s);  // standard error of the mean, sd / sqrt(n) (NaN for n < 2)
std::string num(double v, int prec = 2);  // "n/a" when not finite
// "m ± se (n)": the mean, its standard error and the members it is over
std::string pm(const Stat& s, int prec = 2);

// The rule every verdict follows, fixed before the runs: an effect is resolved when it
// is larger than twice its standard error and every mean in it is over at least
// kMinMembers members. A claim agrees when its effect is resolved in the paper's
// direction, disagrees when it is resolved against it, and is "not resolved" otherwise.
constexpr int kMinMembers = 4;
enum class Side { Above, Below, NotResolved };
Side side_of(const Stat& a, double v);        // mean a against a fixed value v
Side side_of(const Stat& a, const Stat& b);   // a - b against 0, SE sqrt(se_a^2 + se_b^2)
// A band: inside when mean ± 2 SE lies in [lo, hi], outside when it lies wholly out of it.
enum class Band { Inside, Outside, NotResolved };
Band band_of(const Stat& a, double lo, double hi);
const char* verdict_of(bool agrees, bool disagrees);  // "agrees", "disagrees" or "not resolved"
double finite_or(double v, double d);
std::string g(double v);  // shortest text of a value, as preset overrides take it

// ---------------------------------------------------------------- the experiments
// One run of the validation: which experiment it belongs to and how to run it.
struct Spec {
  std::string group;  // mub, mue, mue10, fig17, shear
  double mu_e = kNaN, mu_b = kNaN;
  int seed = 0;  // 0: the preset's own pack (no perturbation)
  BatchRun run;
};
std::vector<Spec> make_specs(Size size, int seeds, double perturbation, std::int64_t steps);

// ---------------------------------------------------------------- one run's measures
// What one finished run gives the claims. Filled by measure_*, read by the claims.
struct RunResult {
  Spec spec;
  std::string dir, status;
  double wall_s = kNaN, convergence_m = kNaN, length0_m = kNaN;
  std::int64_t steps = 0, elements = 0;
  std::vector<int> mode;  // per metrics row: 0 undetermined, 1 frontal, 2 underthrusting
  double mode2_fraction = kNaN;
  double ans_m = kNaN;              // final average neighbour shift [m]
  double slope_late_deg = kNaN;     // mean surface slope over the second half of the run [deg]
  double slope_max_deg = kNaN;      // largest surface slope of any row [deg]
  double h0_m = kNaN;               // initial pack height [m]
  double height_exponent = kNaN;    // p in h1 ~ c^p (h1 = max height - h0, c = convergence)
  double sqrt_K = kNaN;             // K in h1 = K sqrt(c) [m^0.5]
  double sqrt_r2 = kNaN;            // its coefficient of determination
  double interlayer_ratio = kNaN;   // P(broken | across an interface) / P(broken | within a layer)
  double top10_share = kNaN;        // share of the wedge's neighbour shift on its top 10 % of elements
  double top10_persistence = kNaN;  // overlap of the top-10 % sets of consecutive intervals
  // work by mode: increments of basal, internal (or all) friction and potential energy [J/m]
  std::map<int, double> basal_J, internal_J, uplift_J, backstop_J;
  bool friction_split = false;
  // normal faults near mode transitions: rows with a normal fault, rows in all (per kind)
  int nf_after12 = 0, rows_after12 = 0, nf_after21 = 0, rows_after21 = 0, nf_other = 0, rows_other = 0;
  bool has_normal_faults = false;
  // eq. (19): rows where mode_predicted equals the measured mode, of rows with both
  int eq19_match = 0, eq19_rows = 0;
  double eq12_late = kNaN;  // mean mub_crit_eq12 over the second half of the run
  // Fig. 17
  std::vector<double> popup_x_m, popup_offset;  // distinct pop-up centres, offset / segment width
  std::vector<double> steps_x_m;
  double segment_m = kNaN;
  // shear box
  double bulk_peak = kNaN, bulk_residual = kNaN;
};

// The keys of a run's config.toml that the measures need.
struct RunConfig {
  double shift_interval_m = 1824, metrics_every_m = 91.2, measure_interval_m = kNaN, radius_m = 38;
  int bottom_row = 600;
  std::vector<int> layer_steps;
};
RunConfig read_config(const std::string& dir);

void measure_wedge(RunResult& r, const Metrics& m, const std::string& csv, const StageReader& st, const RunConfig& cfg);
void measure_steps(RunResult& r, const StageReader& st, const RunConfig& cfg);
void measure_shear(RunResult& r, const Metrics& m, const std::string& csv);

// ---------------------------------------------------------------- the claims
// What every claim sees: all runs, and the mu_e = 0.5 series against mu_b that several
// claims share (the ensemble means of the mode-2 fraction and the final ANS).
struct Evidence {
  const std::vector<RunResult>& runs;
  std::vector<double> mubs;  // the mu_b of the series, ascending
  std::vector<Stat> mode2, ans;
  std::string mode2_text, ans_text;  // "0.2: m ± sd; 0.3: ..."
  explicit Evidence(const std::vector<RunResult>& rs);
};

// The ensemble of one (mu_e, mu_b) in a group.
std::vector<const RunResult*> members(const std::vector<RunResult>& rs, const std::string& group, double mu_e,
                                      double mu_b);
// The mu_e = 0.5 runs on strong bases (mu_b >= 0.8).
std::vector<const RunResult*> strong_bases(const std::vector<RunResult>& rs);
Stat over(const std::vector<const RunResult*>& ms, const std::function<double(const RunResult&)>& f);

// What a claim's measurement found: the Measured, Verdict and Why cells of the report.
struct Finding {
  std::string measured, verdict, why;
  // A value the paper gives as a band [lo, hi] (band_of): agrees inside, disagrees
  // outside, else not resolved; `what` names the value in the reason ("the slope").
  void judge_band(const Stat& s, double lo, double hi, const std::string& what, const std::string& unit);
};

// One claim of the paper: what it says and where, and the function that measures it in
// the runs and applies the pass rule.
struct Claim {
  const char* id;
  const char* claim;   // what the paper says
  const char* figure;  // where it says it
  Finding (*judge)(const Evidence&);
};
const std::vector<Claim>& claims();

// the claims' functions, by file
Finding claim_two_modes(const Evidence& e);        // C1, claims_modes.cpp
Finding claim_transition(const Evidence& e);       // C2
Finding claim_ans_jump(const Evidence& e);         // C3
Finding claim_eq19_predicts(const Evidence& e);    // C12
Finding claim_strong_slope(const Evidence& e);     // C4, claims_wedge.cpp
Finding claim_height_law(const Evidence& e);       // C5
Finding claim_dahlen_taper(const Evidence& e);     // C10
Finding claim_interlayer(const Evidence& e);       // C6, claims_structure.cpp
Finding claim_localisation(const Evidence& e);     // C7
Finding claim_normal_faults(const Evidence& e);    // C8
Finding claim_popups_on_steps(const Evidence& e);  // C9
Finding claim_work_by_mode(const Evidence& e);     // C11, claims_work.cpp

// ---------------------------------------------------------------- the report
// What the report says about the invocation besides the runs.
struct ReportContext {
  Size size = Size::Reduced;
  std::string out_dir, command, notes, load0, load1;
  std::vector<std::string> missing;  // runs not finished at --measure-only
  double batch_wall_s = 0;
};
std::string write_report(const std::vector<RunResult>& rs, const ReportContext& ctx);
std::string load_text();  // /proc/loadavg's three averages

}  // namespace decm::app::validate
