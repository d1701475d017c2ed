#include "app/lammps.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace decm::app {

namespace fs = std::filesystem;

void write_lammps_input(const World& w, const std::string& dir, long long settle_damped, long long settle_free,
                        long long steps) {
  const Config& c = w.config();
  fs::create_directories(dir);
  const auto& x = w.x();
  const auto& y = w.y();
  const auto& r = w.radius();
  double ytop = 0;
  for (std::size_t k = 0; k < w.size(); ++k) ytop = std::max(ytop, y[k] + r[k]);
  {
    // the same elements as DECM's pack; the mass is set per element below
    std::ofstream d(fs::path(dir) / "decm.data");
    d.precision(17);
    d << "DECM pack of preset " << c.name << "\n\n" << w.size() << " atoms\n1 atom types\n\n";
    d << -c.pack.radius_m << " " << w.length0_m() + c.pack.radius_m << " xlo xhi\n";
    d << -c.pack.radius_m << " " << 10.0 * ytop << " ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n";
    for (std::size_t k = 0; k < w.size(); ++k)
      d << k + 1 << " 1 " << 2.0 * r[k] << " 1.0 " << x[k] << " " << y[k] << " 0\n";
  }
  const double R = c.pack.radius_m, m = w.element_mass_kg();
  const double kn = c.material.kn_N_m, ks = c.material.ks_N_m;
  const double cdamp = 2.0 * c.material.damping * std::sqrt(kn * m);
  // gran/hooke*: F_damp = m_eff gamma v with m_eff = m/2 for two equal discs and m for a
  // disc against a wall, so the same dashpot needs gamma_pair = 2 gamma_wall
  const double g_pair = cdamp / (0.5 * m), g_wall = cdamp / m;
  const double step_m = w.speed_m_s() * w.dt_s();
  const double visc = c.settle.damping * std::sqrt(kn / m) * m;  // DECM's settling drag [kg/s]
  std::ofstream in(fs::path(dir) / "in.decm");
  in.precision(12);
  in << "# Written by decm bench --lammps from preset " << c.name << ": the same elements, laws, walls,\n"
     << "# gravity, time step and backstop speed. Settles as DECM does (drag, then none), then\n"
     << "# times the compression steps.\n";
  in << "units si\ndimension 2\nboundary f f p\natom_style sphere\natom_modify map array\ncomm_modify vel yes\n"
     << "newton off\nread_data decm.data\n";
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
  in << "variable bdx equal -" << step_m << "*(step-" << settle_damped + settle_free << ")*(step>"
     << settle_damped + settle_free << ")\n";
  in << "region bstop plane " << w.length0_m() << " 0 0 -1 0 0 move v_bdx NULL NULL units box\n";
  in << "fix back all wall/gran/region hooke/history " << kn << " " << ks << " " << g_wall << " " << g_wall << " "
     << c.backstop.mu << " 1 region bstop contacts\nfix e2d all enforce2d\n";
  in << "variable W equal count(all)*" << m * c.time.gravity_m_s2 << "\n";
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

}  // namespace decm::app
