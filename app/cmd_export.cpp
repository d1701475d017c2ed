// `decm export RUN_DIR --format vtu|csv|lammps-dump --out DIR`: a run's stages for the
// programs this field analyses particle runs in. VTU (VTK's XML unstructured grid, one
// vertex cell per element, read by ParaView, OVITO and VTK) with a ParaView collection
// (.pvd) that orders the stages by convergence; CSV, one table per stage and an index;
// or one LAMMPS text dump of all the stages (LAMMPS's read_dump and rerun, OVITO).
//
// Per element and stage: position, radius, rotation, velocity and speed, the sum of its
// contact forces, layer, initial position (the initial height is its y), and the
// neighbour shift and uplift over --interval of convergence (zero at the first stage).
// Stage files before format 3 hold speeds only: their velocities are written as NaN.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>
#include <vector>

#include "app/cli.h"
#include "app/commands.h"
#include "app/figure_runs.h"

namespace decm::app {

namespace {

// Stage k with its interval fields (shift and uplift over interval_m).
Frame export_frame(const StageReader& r, std::size_t k, double interval_m) {
  render::DrawOptions o;
  o.mode = render::ColourMode::Shift;  // asks stage_frame for the interval fields
  Frame f = stage_frame(r, k, o, interval_m);
  if (f.vx.size() != f.size()) {
    f.vx.assign(f.size(), std::numeric_limits<float>::quiet_NaN());
    f.vy.assign(f.size(), std::numeric_limits<float>::quiet_NaN());
  }
  return f;
}

// A float as text that reads back to the same float (nan and inf as VTK and Python read them).
std::string num(float v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char b[32];
  std::snprintf(b, sizeof b, "%.9g", static_cast<double>(v));
  return b;
}

void write_or_throw(std::ofstream& out, const std::string& path) {
  out.flush();
  if (!out) throw std::runtime_error(path + ": cannot write");
}

void array(std::ofstream& o, const char* name, const std::vector<float>& v) {
  o << "        <DataArray type=\"Float32\" Name=\"" << name << "\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < v.size(); ++k) o << (k % 8 ? " " : k ? "\n" : "") << num(v[k]);
  o << "\n        </DataArray>\n";
}

void write_vtu(const Frame& f, const std::string& path) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error(path + ": cannot create");
  const std::size_t n = f.size();
  o << "<?xml version=\"1.0\"?>\n"
       "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
       "  <UnstructuredGrid>\n"
       "    <FieldData>\n";
  const auto field = [&](const char* name, const char* type, const std::string& value) {
    o << "      <DataArray type=\"" << type << "\" Name=\"" << name << "\" NumberOfTuples=\"1\" format=\"ascii\">" << value
      << "</DataArray>\n";
  };
  char b[64];
  std::snprintf(b, sizeof b, "%.17g", f.convergence_m);
  field("convergence_m", "Float64", b);
  std::snprintf(b, sizeof b, "%.17g", f.time_s);
  field("time_s", "Float64", b);
  field("step", "Int64", std::to_string(f.step));
  o << "    </FieldData>\n"
    << "    <Piece NumberOfPoints=\"" << n << "\" NumberOfCells=\"" << n << "\">\n"
    << "      <PointData Scalars=\"radius_m\" Vectors=\"velocity_m_s\">\n";
  array(o, "radius_m", f.r);
  array(o, "rotation_rad", f.theta);
  o << "        <DataArray type=\"Float32\" Name=\"velocity_m_s\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << (k % 4 ? " " : k ? "\n" : "") << num(f.vx[k]) << ' ' << num(f.vy[k]) << " 0";
  o << "\n        </DataArray>\n";
  array(o, "speed_m_s", f.speed);
  array(o, "contact_force_N", f.force);
  o << "        <DataArray type=\"Int32\" Name=\"layer\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << (k % 16 ? " " : k ? "\n" : "") << f.layer[k];
  o << "\n        </DataArray>\n";
  array(o, "initial_x_m", f.x0);
  array(o, "initial_height_m", f.y0);
  array(o, "neighbour_shift_m", f.shift);
  array(o, "uplift_m", f.uplift);
  o << "      </PointData>\n"
       "      <Points>\n"
       "        <DataArray type=\"Float32\" NumberOfComponents=\"3\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << (k % 4 ? " " : k ? "\n" : "") << num(f.x[k]) << ' ' << num(f.y[k]) << " 0";
  o << "\n        </DataArray>\n"
       "      </Points>\n"
       "      <Cells>\n"
       "        <DataArray type=\"Int64\" Name=\"connectivity\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << (k % 16 ? " " : k ? "\n" : "") << k;
  o << "\n        </DataArray>\n"
       "        <DataArray type=\"Int64\" Name=\"offsets\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << (k % 16 ? " " : k ? "\n" : "") << k + 1;
  o << "\n        </DataArray>\n"
       "        <DataArray type=\"UInt8\" Name=\"types\" format=\"ascii\">\n";
  for (std::size_t k = 0; k < n; ++k) o << (k % 32 ? " " : k ? "\n" : "") << 1;  // VTK_VERTEX
  o << "\n        </DataArray>\n"
       "      </Cells>\n"
       "    </Piece>\n"
       "  </UnstructuredGrid>\n"
       "</VTKFile>\n";
  write_or_throw(o, path);
}

void write_csv(const Frame& f, const std::string& path) {
  std::ofstream o(path);
  if (!o) throw std::runtime_error(path + ": cannot create");
  o << "id,x_m,y_m,radius_m,rotation_rad,vx_m_s,vy_m_s,speed_m_s,contact_force_N,layer,initial_x_m,initial_height_m,"
       "neighbour_shift_m,uplift_m\n";
  for (std::size_t k = 0; k < f.size(); ++k)
    o << k << ',' << num(f.x[k]) << ',' << num(f.y[k]) << ',' << num(f.r[k]) << ',' << num(f.theta[k]) << ','
      << num(f.vx[k]) << ',' << num(f.vy[k]) << ',' << num(f.speed[k]) << ',' << num(f.force[k]) << ',' << f.layer[k]
      << ',' << num(f.x0[k]) << ',' << num(f.y0[k]) << ',' << num(f.shift[k]) << ',' << num(f.uplift[k]) << '\n';
  write_or_throw(o, path);
}

// One snapshot of a LAMMPS text dump (dump custom): the box holding every element, the
// ids from 1, type 1, z = 0 and the columns LAMMPS's read_dump and OVITO take by name.
void write_dump_snapshot(const Frame& f, std::ofstream& o) {
  double x0 = 0, x1 = f.length0_m, y1 = f.height0_m;
  for (std::size_t k = 0; k < f.size(); ++k) {
    x0 = std::min(x0, double(f.x[k] - f.r[k]));
    x1 = std::max(x1, double(f.x[k] + f.r[k]));
    y1 = std::max(y1, double(f.y[k] + f.r[k]));
  }
  char b[160];
  std::snprintf(b, sizeof b, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\nITEM: BOX BOUNDS ff ff pp\n%.9g %.9g\n%.9g %.9g\n",
                static_cast<long long>(f.step), f.size(), x0, x1, 0.0, y1);
  o << b << "-1 1\n"
    << "ITEM: ATOMS id type x y z radius vx vy vz theta contact_force layer initial_x initial_height "
       "neighbour_shift uplift\n";
  for (std::size_t k = 0; k < f.size(); ++k)
    o << k + 1 << " 1 " << num(f.x[k]) << ' ' << num(f.y[k]) << " 0 " << num(f.r[k]) << ' ' << num(f.vx[k]) << ' '
      << num(f.vy[k]) << " 0 " << num(f.theta[k]) << ' ' << num(f.force[k]) << ' ' << f.layer[k] << ' '
      << num(f.x0[k]) << ' ' << num(f.y0[k]) << ' ' << num(f.shift[k]) << ' ' << num(f.uplift[k]) << '\n';
}

}  // namespace

int cmd_export(int argc, char** argv) {
  return guarded("export", [&] {
    Args a("export", "RUN_DIR --format vtu|csv --out DIR [options]",
           "Writes a run's stages (RUN_DIR/stages.bin) for ParaView, OVITO and other readers: VTU files with a\n"
           "ParaView collection DIR/stages.pvd ordered by convergence [km], CSV tables with DIR/index.csv, or a\n"
           "LAMMPS text dump DIR/stages.dump (timesteps: the steps).");
    a.positional("RUN_DIR", "a directory written by decm run");
    a.option("format", "F", "vtu, csv or lammps-dump", "vtu")
        .option("out", "DIR", "where the files go (made if missing; files of the same names are replaced)")
        .option("interval", "I", "shift/uplift interval: metres (1824, 1.8km) or steps (100000steps); default the run's output.shift_interval_m, else 1824")
        .option("stages", "a:b:step", "stage indices, inclusive, negative from the end (default all)")
        .option("at", "KM,...", "stages nearest these convergences [km] instead of --stages");
    if (!a.parse(argc, argv)) return 0;
    if (!a.has("out")) throw UsageError("decm export: --out DIR is required");
    const std::string format = a.get("format");
    if (format != "vtu" && format != "csv" && format != "lammps-dump")
      throw UsageError("--format " + format + ": vtu, csv or lammps-dump");
    auto stages = open_stages(a.pos(0));
    const double interval = interval_option(a, *stages, a.pos(0));
    const auto ks = a.has("at") ? stages_at_km(a.get("at"), *stages) : parse_stage_range(a.get("stages"), stages->count());
    const std::string out = a.get("out");
    std::filesystem::create_directories(out);
    const std::string index_path =
        out + (format == "vtu" ? "/stages.pvd" : format == "csv" ? "/index.csv" : "/stages.dump");
    std::ofstream index(index_path);
    if (!index) throw std::runtime_error(index_path + ": cannot create");
    if (format == "vtu")
      index << "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
               "  <Collection>\n";
    else if (format == "csv")
      index << "stage,step,time_s,convergence_m,file\n";
    for (std::size_t k : ks) {
      const Frame f = export_frame(*stages, k, interval);
      if (format == "lammps-dump") {
        write_dump_snapshot(f, index);
        continue;
      }
      char name[32];
      std::snprintf(name, sizeof name, "stage_%04zu.%s", k, format.c_str());
      if (format == "vtu") {
        write_vtu(f, out + "/" + name);
        char t[64];
        std::snprintf(t, sizeof t, "%.9g", f.convergence_m / 1000);
        index << "    <DataSet timestep=\"" << t << "\" group=\"\" part=\"0\" file=\"" << name << "\"/>\n";
      } else {
        write_csv(f, out + "/" + name);
        char t[96];
        std::snprintf(t, sizeof t, "%zu,%lld,%.17g,%.17g,", k, static_cast<long long>(f.step), f.time_s, f.convergence_m);
        index << t << name << '\n';
      }
    }
    if (format == "vtu") index << "  </Collection>\n</VTKFile>\n";
    write_or_throw(index, index_path);
    std::printf("%s  (%zu stages of %zu elements, shift and uplift over %.0f m)\n", index_path.c_str(), ks.size(),
                stages->header().size(), interval);
    return 0;
  });
}

}  // namespace decm::app
