#include "app/lammps.h"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <span>
#include <sstream>
#include <stdexcept>

#include "engine/fields.h"

namespace decm::app {

namespace fs = std::filesystem;

namespace {
// The elements as a LAMMPS data file (atom_style sphere: id type diameter density x y z);
// the mass is set per element by the input. With velocities, the Velocities section
// (vx vy vz and the spin wx wy wz: DECM's spin is counter-clockwise, LAMMPS's +z).
void write_data(const World& w, const fs::path& file, bool velocities) {
  const Config& c = w.config();
  const auto& x = w.x();
  const auto& y = w.y();
  const auto& r = w.radius();
  double ytop = 0;
  for (std::size_t k = 0; k < w.size(); ++k) ytop = std::max(ytop, y[k] + r[k]);
  std::ofstream d(file);
  d.precision(17);
  d << "DECM pack of preset " << c.name << "\n\n" << w.size() << " atoms\n1 atom types\n\n";
  d << -c.pack.radius_m << " " << w.length0_m() + c.pack.radius_m << " xlo xhi\n";
  d << -c.pack.radius_m << " " << 10.0 * ytop << " ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
  for (std::size_t k = 0; k < w.size(); ++k)
    d << k + 1 << " 1 " << 2.0 * r[k] << " 1.0 " << x[k] << " " << y[k] << " 0\n";
  if (velocities) {
    d << "\nVelocities\n\n";
    for (std::size_t k = 0; k < w.size(); ++k)
      d << k + 1 << " " << w.vx()[k] << " " << w.vy()[k] << " 0 0 0 " << w.spin()[k] << "\n";
  }
}

// The part of an input both runs share: elements, laws, walls, gravity, time step; the
// backstop stands still for `still` steps, then moves by DECM's step per step.
void write_setup(std::ostream& in, const World& w, const std::string& data, long long still) {
  const Config& c = w.config();
  const auto& r = w.radius();
  const double R = c.pack.radius_m, m = w.element_mass_kg();
  const double kn = c.material.kn_N_m, ks = c.material.ks_N_m;
  const double cdamp = 2.0 * c.material.damping * std::sqrt(kn * m);
  // gran/hooke*: F_damp = m_eff gamma v with m_eff = m/2 for two equal discs and m for a
  // disc against a wall, so the same dashpot needs gamma_pair = 2 gamma_wall
  const double g_pair = cdamp / (0.5 * m), g_wall = cdamp / m;
  const double step_m = w.speed_m_s() * w.dt_s();
  in << "units si\ndimension 2\nboundary f f p\natom_style sphere\natom_modify map array\ncomm_modify vel yes\n"
     << "newton off\nread_data " << data << "\n";
  // per metre of thickness, as DECM: a disc's mass, set explicitly (a 2-D density would
  // give a sphere's)
  in << "set type 1 mass " << m << "\n";
  for (std::size_t k = 0; k < w.size(); ++k)
    if (std::abs(r[k] - R) > 1e-12)
      in << "set atom " << k + 1 << " mass " << c.pack.density_kg_m2 * std::numbers::pi * r[k] * r[k] << "\n";
  in << "pair_style gran/hooke/history " << kn << " " << ks << " " << g_pair << " " << g_pair << " " << c.material.mu
     << " 1\npair_coeff * *\n";
  in << "timestep " << w.dt_s() << "\nneighbor " << 0.25 * R << " bin\nneigh_modify delay 0 every 1 check yes\n";
  in << "fix integ all nve/sphere disc\nfix grav all gravity " << c.time.gravity_m_s2 << " vector 0 -1 0\n";
  in << "fix base all wall/gran hooke/history " << kn << " " << ks << " " << g_wall << " " << g_wall << " " << c.base.mu
     << " 1 yplane 0.0 NULL contacts\n";
  in << "fix left all wall/gran hooke/history " << kn << " " << ks << " " << g_wall << " " << g_wall << " " << c.left.mu
     << " 1 xplane 0.0 NULL contacts\n";
  in << "variable bdx equal -" << step_m << "*(step-" << still << ")*(step>" << still << ")\n";
  in << "region bstop plane " << w.length0_m() << " 0 0 -1 0 0 move v_bdx NULL NULL units box\n";
  in << "fix back all wall/gran/region hooke/history " << kn << " " << ks << " " << g_wall << " " << g_wall << " "
     << c.backstop.mu << " 1 region bstop contacts\nfix e2d all enforce2d\n";
  in << "variable W equal count(all)*" << m * c.time.gravity_m_s2 << "\n";
}
}  // namespace

void write_lammps_input(const World& w, const std::string& dir, long long settle_damped, long long settle_free,
                        long long steps) {
  const Config& c = w.config();
  fs::create_directories(dir);
  write_data(w, fs::path(dir) / "decm.data", false);
  const double m = w.element_mass_kg();
  const double visc = c.settle.damping * std::sqrt(c.material.kn_N_m / m) * m;  // DECM's settling drag [kg/s]
  std::ofstream in(fs::path(dir) / "in.decm");
  in.precision(12);
  in << "# Written by decm bench --lammps from preset " << c.name << ": the same elements, laws, walls,\n"
     << "# gravity, time step and backstop speed. Settles as DECM does (drag, then none), then\n"
     << "# times the compression steps.\n";
  write_setup(in, w, "decm.data", settle_damped + settle_free);
  in << "compute fbase all reduce sum f_base[3]\ncompute ymax all reduce max y\nvariable ratio equal c_fbase/v_W\n";
  in << "thermo_style custom step atoms ke v_ratio c_ymax cpu\nthermo_modify norm no lost error\nthermo 5000\n";
  in << "fix visc all viscous " << visc << "\nrun " << settle_damped << "\nunfix visc\nrun " << settle_free << "\n";
  in << "print \"DECM-SETTLED ratio=$(v_ratio:%.6f)\"\n";
  in << "run " << steps << "\nprint \"DECM-DONE ymax=$(c_ymax:%.3f)\"\n";
}

LammpsRun run_lammps(const std::string& dir, int ranks) {
  const std::string log = "log." + std::to_string(ranks);
  std::string cmd = "cd '" + dir + "' && ";
  if (ranks > 1)
    cmd += "OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 mpirun --oversubscribe -np " +
           std::to_string(ranks) + " ";
  cmd += "lmp -in in.decm -log " + log + " -screen none > lmp.out 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(fs::path(dir) / log);
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  if (rc != 0 || text.find("DECM-DONE") == std::string::npos)
    throw std::runtime_error("LAMMPS failed in " + dir + " (see " + log +
                             " and lmp.out): is Debian's lammps installed?");
  LammpsRun out;
  std::istringstream lines(text);
  for (std::string l; std::getline(lines, l);) {
    double t = 0;
    int p = 0;
    long long s = 0, a = 0;
    if (std::sscanf(l.c_str(), "Loop time of %lf on %d procs for %lld steps with %lld atoms", &t, &p, &s, &a) == 4) {
      out.loop_s = t;  // the last one is the timed compression
      out.steps = s;
      out.atoms = a;
    }
    if (l.rfind("DECM-SETTLED", 0) == 0) std::sscanf(l.c_str(), "DECM-SETTLED ratio=%lf", &out.base_over_weight);
    if (l.rfind("DECM-DONE", 0) == 0) std::sscanf(l.c_str(), "DECM-DONE ymax=%lf", &out.ymax_m);
  }
  return out;
}

void write_lammps_compare(const World& w, const std::string& dir, long long steps, long long every) {
  fs::create_directories(dir);
  write_data(w, fs::path(dir) / "settled.data", true);
  std::ofstream in(fs::path(dir) / "in.compare");
  in.precision(12);
  in << "# Written by decm bench --lammps from preset " << w.config().name << ": DECM's settled pack\n"
     << "# (positions, velocities, spins; no shear history), compressed by the backstop at DECM's\n"
     << "# step per step; the backstop force and the highest centre every " << every << " steps.\n";
  write_setup(in, w, "settled.data", 0);
  in << "compute fback all reduce sum f_back[2]\ncompute ymax all reduce max y\n";
  in << "thermo_style custom step c_fback c_ymax\nthermo_modify norm no lost error format float %.10g\n";
  in << "thermo " << every << "\nrun " << steps << "\n";
  in << "write_dump all custom final.xy id x y modify sort id format float %.12g\nprint \"DECM-COMPARE-DONE\"\n";
}

LammpsTrack run_lammps_compare(const std::string& dir, std::size_t n) {
  const std::string cmd = "cd '" + dir + "' && lmp -in in.compare -log log.compare -screen none > lmp.out 2>&1";
  const int rc = std::system(cmd.c_str());
  std::ifstream in(fs::path(dir) / "log.compare");
  std::stringstream all;
  all << in.rdbuf();
  const std::string text = all.str();
  if (rc != 0 || text.find("DECM-COMPARE-DONE") == std::string::npos)
    throw std::runtime_error("LAMMPS failed in " + dir + " (see log.compare and lmp.out)");
  LammpsTrack t;
  std::istringstream lines(text);
  bool table = false;
  for (std::string l; std::getline(lines, l);) {
    if (l.find("Step") != std::string::npos && l.find("c_fback") != std::string::npos) {
      table = true;
      continue;
    }
    if (l.rfind("Loop time", 0) == 0) {
      table = false;
      double s = 0;
      std::sscanf(l.c_str(), "Loop time of %lf", &s);
      t.loop_s = s;
      continue;
    }
    long long st = 0;
    double f = 0, ym = 0;
    if (table && std::sscanf(l.c_str(), "%lld %lf %lf", &st, &f, &ym) == 3) {
      t.step.push_back(st);
      t.backstop_N.push_back(-f);  // the force on the elements points away from the backstop (-x)
      t.top_m.push_back(ym);
    }
  }
  std::ifstream d(fs::path(dir) / "final.xy");
  t.x.assign(n, NAN);
  t.y.assign(n, NAN);
  std::size_t got = 0;
  for (std::string l; std::getline(d, l);) {
    long long id = 0;
    double x = 0, y = 0;
    if (std::sscanf(l.c_str(), "%lld %lf %lf", &id, &x, &y) == 3 && id >= 1 && static_cast<std::size_t>(id) <= n &&
        l.find("ITEM") == std::string::npos) {
      t.x[static_cast<std::size_t>(id - 1)] = x;
      t.y[static_cast<std::size_t>(id - 1)] = y;
      ++got;
    }
  }
  if (got != n) throw std::runtime_error("LAMMPS's final.xy in " + dir + " does not hold every element");
  return t;
}

namespace {
double rms_between(const std::vector<double>& xa, const std::vector<double>& ya, const std::vector<double>& xb,
                   const std::vector<double>& yb) {
  double s = 0;
  for (std::size_t k = 0; k < xa.size(); ++k)
    s += (xa[k] - xb[k]) * (xa[k] - xb[k]) + (ya[k] - yb[k]) * (ya[k] - yb[k]);
  return xa.empty() ? 0.0 : std::sqrt(s / double(xa.size()));
}
double top_of(const std::vector<double>& y, double R) {
  double t = 0;
  for (double v : y) t = std::max(t, v + R);
  return t;
}
double mean_rel_diff(const std::vector<double>& a, const std::vector<double>& ref) {
  double d = 0, m = 0;
  const std::size_t n = std::min(a.size(), ref.size());
  for (std::size_t k = 0; k < n; ++k) {
    d += std::abs(a[k] - ref[k]);
    m += std::abs(ref[k]);
  }
  return m > 0 ? d / m : 0.0;
}
}  // namespace

ShortCompression compare_short_compression(const World& settled, const std::string& dir, double convergence_m,
                                           int samples) {
  const Config& c = settled.config();
  const double R = c.pack.radius_m;
  const double step_m = settled.speed_m_s() * settled.dt_s();
  ShortCompression out;
  out.convergence_m = convergence_m;
  out.every = std::max<long long>(1, static_cast<long long>(std::ceil(convergence_m / step_m / std::max(1, samples))));
  out.steps = out.every * std::max(1, samples);
  const std::size_t n = settled.size();
  const std::vector<double> x0 = settled.x(), y0 = settled.y();
  const std::vector<float> fx(x0.begin(), x0.end()), fy(y0.begin(), y0.end());
  const std::vector<float> fr(settled.radius().begin(), settled.radius().end());
  const auto pairs = find_neighbours(fx, fy, fr, 1.5);

  const std::string snap =
      (fs::temp_directory_path() / ("decm-compare-" + std::to_string(::getpid()) + ".bin")).string();
  settled.save(snap);
  // DECM, and DECM without its contact history; the backstop force of DECM's metrics()
  auto run_decm = [&](bool forget_history, std::vector<double>* force, std::vector<double>* top) {
    World b = World::load(snap, c);
    if (forget_history) b.clear_shear_history();
    for (long long k = 0; k <= out.steps; k += out.every) {
      if (k > 0) b.run(out.every);
      if (force) force->push_back(b.metrics().backstop_force_N);
      if (top) top->push_back(top_of(b.y(), R));
    }
    return std::make_pair(b.x(), b.y());
  };
  const auto t0 = std::chrono::steady_clock::now();
  const auto [xd, yd] = run_decm(false, &out.force_decm, &out.top_decm);
  out.decm_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::vector<double> force_fresh;
  const auto [xf, yf] = run_decm(true, &force_fresh, nullptr);
  std::remove(snap.c_str());
  for (long long k = 0; k <= out.steps; k += out.every) out.conv_m.push_back(double(k) * step_m);

  write_lammps_compare(settled, dir, out.steps, out.every);
  const LammpsTrack lt = run_lammps_compare(dir, n);
  out.lammps_s = lt.loop_s;
  out.force_lammps = lt.backstop_N;
  for (double v : lt.top_m) out.top_lammps.push_back(v + R);

  out.ans_decm = average_neighbour_shift(pairs, std::span<const double>(xd), std::span<const double>(yd));
  out.ans_fresh = average_neighbour_shift(pairs, std::span<const double>(xf), std::span<const double>(yf));
  out.ans_lammps = average_neighbour_shift(pairs, std::span<const double>(lt.x), std::span<const double>(lt.y));
  out.rms_disp_decm = rms_between(xd, yd, x0, y0);
  out.rms_diff_lammps = rms_between(lt.x, lt.y, xd, yd);
  out.rms_diff_fresh = rms_between(xf, yf, xd, yd);
  out.force_diff_lammps = mean_rel_diff(out.force_lammps, out.force_decm);
  out.force_diff_fresh = mean_rel_diff(force_fresh, out.force_decm);
  return out;
}

}  // namespace decm::app
