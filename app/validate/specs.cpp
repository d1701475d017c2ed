// The validation's experiments: the runs of each size (tiny, reduced, full) and how each
// is made from a preset and overrides.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "app/validate/validate.h"

namespace decm::app::validate {

// Per-size settings: the base preset for the wedges and the overrides that make them
// that size. Every wall takes mu_b, as in the paper and the full presets, with their
// rounded foot at the backstop (2R, 4R at mu_b >= 1.5: docs/PHYSICS.md, "The corner").
std::vector<Spec> make_specs(Size size, int seeds, double perturbation, std::int64_t steps) {
  std::vector<Spec> specs;
  const std::vector<std::string> tiny = {"pack.rows=4", "pack.bottom_row=60", "output.metrics_every_m=20",
                                         "output.stage_every_m=40", "output.shift_interval_m=160"};
  auto wedge = [&](const std::string& group, double mu_e, double mu_b, int seed) {
    Spec s;
    s.group = group;
    s.mu_e = mu_e;
    s.mu_b = mu_b;
    s.seed = seed;
    char name[128];
    std::snprintf(name, sizeof name, "mue%s-mub%s%s", g(mu_e).c_str(), g(mu_b).c_str(),
                  seed > 0 ? ("-s" + std::to_string(seed)).c_str() : "");
    s.run.name = name;
    s.run.max_steps = steps;
    if (size == Size::Full) {
      // preset names write whole numbers with one decimal: mue0.5-mub1.0
      const auto p = [](double v) { return v == std::floor(v) ? num(v, 1) : g(v); };
      s.run.preset = mu_e == 10.0 ? "fig18-mue10-mub0.8" : "mue" + p(mu_e) + "-mub" + p(mu_b);
    } else {
      s.run.preset = "classroom-weak-base";
      s.run.overrides = {"material.mu=" + g(mu_e), "base.mu=" + g(mu_b), "left.mu=" + g(mu_b), "backstop.mu=" + g(mu_b),
                         mu_b >= 1.5 ? "backstop.foot_radius_m=152" : "backstop.foot_radius_m=76"};
      if (size == Size::Tiny) s.run.overrides.insert(s.run.overrides.end(), tiny.begin(), tiny.end());
    }
    if (seed > 0) {
      s.run.overrides.push_back("pack.perturbation=" + g(perturbation));
      s.run.overrides.push_back("pack.seed=" + std::to_string(seed));
    }
    specs.push_back(s);
  };
  const int members = std::max(1, seeds);
  // Full size: the presets as they are unless an ensemble is asked for.
  const int first = (size == Size::Full && seeds <= 1) ? 0 : 1;
  const std::vector<double> mub =
      size == Size::Tiny ? std::vector<double>{0.2, 0.8} : std::vector<double>{0.2, 0.3, 0.4, 0.5, 0.6, 0.8, 1.0, 1.5};
  for (double b : mub)
    for (int k = 0; k < members; ++k) wedge("mub", 0.5, b, first == 0 ? 0 : k + 1);
  // the other materials: at full size an ensemble as large as the series' (the paper's
  // weak, intermediate and strong base), reduced one member at the weak and strong base
  const std::vector<double> mue_mub =
      size == Size::Full ? std::vector<double>{0.2, 0.5, 1.0} : std::vector<double>{0.2, 1.0};
  const int mue_members = size == Size::Full ? members : 1;
  for (double e : {0.2, 0.8})
    for (double b : mue_mub)
      for (int k = 0; k < mue_members; ++k) wedge("mue", e, b, first == 0 ? 0 : k + 1);
  for (int k = 0; k < mue_members; ++k) wedge("mue10", 10.0, 0.8, first == 0 ? 0 : k + 1);

  // Fig. 17: the stepped pack, no perturbation (the steps are the only inhomogeneity).
  Spec st;
  st.group = "fig17";
  st.mu_e = 0.5;
  st.mu_b = 0.2;
  st.run.name = "fig17-stepped";
  st.run.max_steps = steps;
  if (size == Size::Full) {
    st.run.preset = "fig17-stepped";
  } else {
    st.run.preset = "classroom-weak-base";
    // Reduced: 6 to 12 layers in 7 segments of 3.3 km (the paper: 10 to 20 in 11 of 4.1 km)
    st.run.overrides = {"material.mu=0.5", "pack.layer_steps=[6, 7, 8, 9, 10, 11, 12]"};
    if (size == Size::Tiny) {
      st.run.overrides = {"material.mu=0.5", "pack.layer_steps=[2, 3, 4]"};
      for (std::size_t k = 1; k < tiny.size(); ++k) st.run.overrides.push_back(tiny[k]);  // not pack.rows
    }
  }
  specs.push_back(st);

  // The shear box (Fig. 3) for the bulk friction of the same packing and material.
  Spec sb;
  sb.group = "shear";
  sb.mu_e = 0.5;
  sb.run.name = "fig3-shear-box";
  sb.run.preset = "fig3-shear-box";
  sb.run.max_steps = steps;
  if (size == Size::Tiny) sb.run.overrides = {"pack.rows=10", "pack.bottom_row=30"};
  specs.push_back(sb);
  return specs;
}

}  // namespace decm::app::validate
