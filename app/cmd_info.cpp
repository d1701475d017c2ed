// decm info: what a preset describes, before running it.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <numbers>

#include "app/cli.h"
#include "app/commands.h"
#include "app/progress.h"
#include "engine/preset.h"
#include "engine/stages.h"
#include "engine/world.h"

namespace decm::app {

int cmd_info(int argc, char** argv) {
  return guarded("info", [&] {
    Args a("info", "PRESET [options]", "Prints what a preset describes and what running it costs.");
    a.positional("PRESET", "a preset file or name, or a run's stages.bin (records, non-finite values)")
        .option("set", "KEY=VALUE", "override a preset key (repeatable)")
        .option("config", "", "print the complete configuration as TOML")
        .option("list", "", "list the presets found");
    if (!a.parse(argc, argv)) return 0;
    if (a.pos(0) == "list" || a.has("list")) {
      for (const auto& n : list_presets()) std::printf("%s\n", n.c_str());
      return 0;
    }
    // a run's stage file: what it holds, and whether every stored value is finite (the
    // hard-case tests check that no run writes NaN or inf, tests/cli/hard_cases.sh)
    if (const std::string& f = a.pos(0); f.size() > 4 && f.ends_with(".bin") && std::filesystem::exists(f)) {
      const StageReader st(f);
      const StageHeader& h = st.header();
      long long bad = 0;
      auto count = [&](const std::vector<float>& v) {
        for (float q : v) bad += !std::isfinite(q);
      };
      count(h.r);
      count(h.x0);
      count(h.y0);
      for (std::size_t k = 0; k < st.count(); ++k) {
        const Frame fr = st.read(k);
        bad += !std::isfinite(fr.time_s) + !std::isfinite(fr.convergence_m) + !std::isfinite(fr.backstop_x_m);
        for (const auto* v : {&fr.x, &fr.y, &fr.theta, &fr.speed, &fr.force}) count(*v);
      }
      std::printf("stages %s: %zu records of %zu elements, last at %.1f m of convergence, %lld non-finite values\n",
                  f.c_str(), st.count(), h.size(), st.count() ? st.convergence().back() : 0.0, bad);
      return bad == 0 ? 0 : 1;
    }
    const std::string path = resolve_preset(a.pos(0));
    const Config c = load_preset(path, a.all("set"));
    if (a.has("config")) {
      std::fputs(to_toml(c).c_str(), stdout);
      return 0;
    }
    World w(c);
    // a short measurement for the time estimate (settling steps cost the same)
    const auto t0 = std::chrono::steady_clock::now();
    const std::int64_t probe = std::max<std::int64_t>(20, 2000000 / static_cast<std::int64_t>(w.size() + 1));
    w.run(probe);
    const double per_step =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() / double(probe);
    const double m = w.element_mass_kg();
    const double period = 2.0 * std::numbers::pi * std::sqrt(m / c.material.kn_N_m);
    const double heating = 4.0 * c.material.damping * std::sqrt(m / c.material.kn_N_m);
    std::printf("experiment        %s\n", c.name.c_str());
    if (!c.description.empty()) std::printf("description       %s\n", c.description.c_str());
    std::printf("preset            %s\n", path.c_str());
    std::printf("elements          %zu\n", w.size());
    std::printf("pack              %.1f m long (L0), %.1f m high (h0)\n", w.length0_m(), w.height0_m());
    std::printf("element           R = %g m, mass %.6g kg per metre of thickness\n", c.pack.radius_m, m);
    std::printf("friction          mu_e = %g, mu_b = %g (left wall %g, backstop %g)\n", c.material.mu, c.base.mu,
                c.left.mu, c.backstop.mu);
    std::printf(
        "time step         %.6g s = %.6g of the oscillator period, %.4g of the %s integrator's stability limit "
        "for this pack (%.4g s)\n",
        w.dt_s(), w.dt_s() / period, w.dt_s() / w.stability_limit_s(), c.time.integrator.c_str(),
        w.stability_limit_s());
    if (c.time.integrator == "paper")
      std::printf(
          "                  paper scheme: stable against numerical heating while dt < 4 zeta sqrt(m/k) = %.4g s"
          " (%.3g of it)\n",
          heating, heating > 0 ? w.dt_s() / heating : INFINITY);
    std::printf("integrator        %s\n", c.time.integrator.c_str());
    // The paper's delta epsilon is per step of its own time step (0.01 sqrt(m/k)): the speed
    // in those units, whatever this preset's step, is what compares with Table 1's range.
    const double paper_dt = 0.01 * std::sqrt(m / c.material.kn_N_m);
    std::printf("backstop          %.6g m/s, %.6g m per step, delta epsilon %.4g per step\n", w.speed_m_s(),
                w.speed_m_s() * w.dt_s(), w.speed_m_s() * w.dt_s() / w.length0_m());
    std::printf("                  at Table 1's time step (%.4g s) delta epsilon %.3g per step (Table 1: 1e-7 to 2e-7, "
                "%.3g to %.3g m/s here)\n",
                paper_dt, w.speed_m_s() * paper_dt / w.length0_m(), 1e-7 * w.length0_m() / paper_dt,
                2e-7 * w.length0_m() / paper_dt);
    if (c.motion.ramp_m > 0)
      std::printf("                  starts from rest: full speed after %.4g m of convergence (backstop.ramp_m)\n",
                  c.motion.ramp_m);
    std::printf("compression       %lld steps to %.0f%% shortening (%.1f km)\n",
                static_cast<long long>(w.total_steps()), 100 * c.motion.shortening,
                c.motion.shortening * w.length0_m() / 1000);
    std::printf("estimate          %.3g ms per step on %d threads: about %s for the compression\n", 1e3 * per_step,
                omp_get_max_threads(), format_duration(per_step * double(w.total_steps())).c_str());
    return 0;
  });
}

}  // namespace decm::app
