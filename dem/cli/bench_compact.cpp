#include "dem/cli/bench_compact.h"

#include <malloc.h>
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "common/cli.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/json.h"
#include "dem/engine/engine.h"
#include "dem/law/law_case.h"
#include "dem/stages/stage_common.h"

namespace greenbody::dem {

using config::Range;

config::Schema bench_compact_schema() {
  config::Schema s("greenbody-dem bench-compact");
  add_law_schema(s);
  // Defaults: the benchmark at N = 5000 and 20 000 steps (README "model
  // comparison" rate); run.sh sets the N- and STEPS-dependent keys from the
  // .env file gen_packing.py writes, so both codes read the same numbers.
  s.table("packing", "The initial packing: gen_packing.py's PREFIX.xyz (x y z r per line, m)")
      .string("file", "", "the .xyz file (relative to this case file)")
      .real("density_kg_per_m3", 6936.0, "kg/m^3", "granule density (README: 14450 x 0.48)", Range::above(0));
  s.table("box", "Periodic in x and y, [0, L)^2; a fixed flat bottom wall at z = 0")
      .real("length_m", 2.0e-3, "m", "L (README: 2 mm sqrt(N/5000))", Range::above(0))
      .real("wall_friction", 0.58, "", "friction of the bottom wall and the punch (same material)",
            Range::at_least(0));
  s.table("punch", "The flat top punch, moving down at constant speed")
      .real("start_height_m", 1.9833333333e-3, "m", "H0, its initial height", Range::above(0))
      .real("speed_m_per_s", 0.32183, "m/s", "v = (H0 - H_end)/(STEPS dt), downwards", Range::at_least(0));
  s.table("run", "Time stepping")
      .integer("steps", 20000, "number of steps", Range::at_least(1))
      .real("time_step_s", 1.44145e-7, "s", "dt (README: 0.2 T_R)", Range::above(0))
      .real("skin_m", 1.0e-5, "m", "Verlet skin (README: 0.2 R)", Range::above(0))
      .real("gravity_m_per_s2", 9.81, "m/s^2", "gravity, along -z", Range::at_least(0))
      .real("friction", 0.58, "", "particle-particle Coulomb friction mu", Range::at_least(0))
      .real("rayleigh_fraction_limit", 0.3, "", "refuse dt above this fraction of the Rayleigh time",
            Range::above(0))
      .integer("threads", 0, "OpenMP threads; 0 = OMP_NUM_THREADS or all cores", Range::at_least(0))
      .boolean("adaptive_team", true, stages::adaptive_team_doc)
      .integer("report_every", 0, "print a progress line every this many steps; 0 = 20 lines per run",
               Range::at_least(0));
  return s;
}

namespace {

Particles read_xyz(const std::filesystem::path& file, double density) {
  std::ifstream in(file);
  if (!in) throw io::InputError(file.string() + ": cannot open the packing file (make it with gen_packing.py)");
  Particles p;
  std::string line;
  long number = 0;
  while (std::getline(in, line)) {
    ++number;
    if (line.empty() || line[0] == '#') continue;
    std::istringstream fields(line);
    double x, y, z, r;
    if (!(fields >> x >> y >> z >> r) || !(r > 0))
      throw io::InputError(file.string() + ":" + std::to_string(number) +
                           ": expected 'x y z r' in metres with r > 0, got '" + line + "'");
    p.add(Vec3(x, y, z), r, density);
  }
  if (p.size() == 0) throw io::InputError(file.string() + ": no particles");
  return p;
}

long peak_resident_kB() {
  std::ifstream status("/proc/self/status");
  std::string key;
  long value = -1;
  while (status >> key) {
    if (key == "VmHWM:") {
      status >> value;
      break;
    }
  }
  return value;
}

}  // namespace

int run_bench_compact(const config::Case& c, const io::OutputDir& out, const std::string& command) {
  // Every list rebuild frees the old history array and allocates a new one of
  // about the same size (MBs): keep freed memory in the heap instead of giving
  // it back to the kernel, so the new array does not fault in fresh pages.
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  const ContactLaw law = make_contact_law(c);
  std::filesystem::path file(c.string("packing.file"));
  if (file.empty()) throw case_error(c, "packing.file", "is empty; give the PREFIX.xyz of gen_packing.py");
  file = config::resolve_relative_to(c.source(), file);
  Particles particles = read_xyz(file, c.real("packing.density_kg_per_m3"));
  const std::size_t n = particles.size();
  if (c.integer("run.threads") > 0) omp_set_num_threads(static_cast<int>(c.integer("run.threads")));

  const double L = c.real("box.length_m");
  const double H0 = c.real("punch.start_height_m");
  const double v = c.real("punch.speed_m_per_s");
  const double mu_wall = c.real("box.wall_friction");
  std::vector<Wall> walls{Wall::plane("bottom", Vec3::Zero(), Vec3::UnitZ(), mu_wall),
                          Wall::plane("punch", Vec3(0, 0, H0), -Vec3::UnitZ(), mu_wall)};
  walls[1].velocity = Vec3(0, 0, -v);

  EngineSettings s;
  s.time_step = c.real("run.time_step_s");
  s.skin = c.real("run.skin_m");
  s.gravity = Vec3(0, 0, -c.real("run.gravity_m_per_s2"));
  s.box = PeriodicBox::periodic_xy(L, L);
  s.particle_friction = c.real("run.friction");
  s.particle_bonding = true;
  s.sort_particles = true;  // outputs here are totals, the numbering does not matter
  s.rayleigh_fraction_limit = c.real("run.rayleigh_fraction_limit");
  s.adaptive_team = c.boolean("run.adaptive_team");
  Engine engine(law, std::move(particles), std::move(walls), s);
  try {
    engine.setup();
  } catch (const std::invalid_argument& e) {
    throw case_error(c, "run.time_step_s", e.what());
  }

  double particle_volume = 0;
  for (const double r : engine.particles().radius) particle_volume += 4.0 / 3.0 * M_PI * r * r * r;
  const auto packing_fraction = [&] { return particle_volume / (L * L * engine.walls()[1].point.z()); };

  const long steps = c.integer("run.steps");
  const long report = c.integer("run.report_every") > 0 ? c.integer("run.report_every") : std::max(1L, steps / 20);
  const long dense_from = steps - steps / 10;  // the last 10 % (README's dense phase)
  io::CsvWriter csv(out.path_of("compaction.csv"),
                    {"step", "time_s", "punch_z_m", "phi", "punch_force_N", "bottom_force_N", "Z", "kinetic_energy_J",
                     "wall_s"});
  csv.comment("greenbody-dem bench-compact, law.family = " + law.family() +
              "; forces are those of the particles ON the wall, +z up (the punch is pushed up, the bottom down)");
  std::printf("bench-compact: N = %zu, %ld steps, dt = %.6g s, punch %.6g m/s, law %s, %d thread(s)\n", n, steps,
              s.time_step, v, law.family().c_str(), omp_get_max_threads());
  std::printf("%10s %12s %8s %12s %8s %12s %9s\n", "step", "punch_z_m", "phi", "F_punch_N", "Z", "KE_J", "wall_s");

  using clock = std::chrono::steady_clock;
  const auto t0 = clock::now();
  double dense_seconds = 0;
  auto dense_start = t0;
  const auto elapsed = [&] { return std::chrono::duration<double>(clock::now() - t0).count(); };
  const auto record = [&](long step) {
    const double z = engine.walls()[1].point.z();
    const double F = engine.walls()[1].force.z(), F_bottom = -engine.walls()[0].force.z();
    const double Z = 2.0 * static_cast<double>(engine.touching_pairs()) / static_cast<double>(n);
    const double ke = engine.particles().translational_energy();
    const double wall_s = elapsed();
    csv.row({step, engine.time(), z, packing_fraction(), F, F_bottom, Z, ke, wall_s});
    std::printf("%10ld %12.6e %8.5f %12.6g %8.4f %12.5e %9.2f\n", step, z, packing_fraction(), F, Z, ke, wall_s);
    std::fflush(stdout);
  };
  // Progress output is outside the timed loop (its cost is subtracted).
  double output_seconds = 0;
  const auto timed_record = [&](long step) {
    const auto a = clock::now();
    record(step);
    output_seconds += std::chrono::duration<double>(clock::now() - a).count();
  };
  timed_record(0);
  // The steps up to the next report (or the start of the dense phase) in one
  // Engine::run: one OpenMP team for all of them (a fork and join per list
  // rebuild, not per step).
  for (long step = 1; step <= steps;) {
    if (step == dense_from + 1) dense_start = clock::now();
    long last = std::min(steps, (step + report - 1) / report * report);
    if (step <= dense_from) last = std::min(last, dense_from);
    engine.run(last - step + 1);
    step = last + 1;
    if (last % report == 0 || last == steps) {
      if (last == steps) dense_seconds = std::chrono::duration<double>(clock::now() - dense_start).count();
      timed_record(last);
    }
  }
  const double loop_seconds = elapsed() - output_seconds;
  csv.commit();

  const double phi_end = packing_fraction();
  const double F_end = engine.walls()[1].force.z();
  const double Z_end = 2.0 * static_cast<double>(engine.touching_pairs()) / static_cast<double>(n);
  const double rate = static_cast<double>(n) * static_cast<double>(steps) / loop_seconds;
  const double dense_rate = static_cast<double>(n) * static_cast<double>(steps - dense_from) / dense_seconds;
  const double bytes_per_particle = static_cast<double>(engine.memory_bytes()) / static_cast<double>(n);

  out.write_effective_case(c, command);
  // Where the loop's time went (Engine::PhaseSeconds: wall seconds on the
  // master thread, barrier waits included), the set-up's evaluation included.
  const PhaseSeconds& phase = engine.phase_seconds();
  io::JsonObject phases;
  phases.add("drift", phase.drift)
      .add("rebuild", phase.rebuild)
      .add("forces", phase.forces)
      .add("reduction", phase.reduction)
      .add("walls", phase.walls);
  io::JsonObject summary;
  summary.add("tool", cli::version_string("greenbody-dem bench-compact"))
      .add("law_family", law.family())
      .add("particles", static_cast<long>(n))
      .add("steps", steps)
      .add("threads", omp_get_max_threads())
      .add("loop_s", loop_seconds)
      .add("particle_steps_per_s", rate)
      .add("dense_particle_steps_per_s", dense_rate)
      .add("phi_end", phi_end)
      .add("punch_force_N", F_end)
      .add("Z_end", Z_end)
      .add("rebuilds", engine.rebuilds())
      .add("phase_s", phases)
      .add("engine_bytes_per_particle", bytes_per_particle)
      .add("peak_resident_kB", peak_resident_kB())
      .add("rayleigh_time_s", engine.time_step_limits().rayleigh_time)
      .add("stable_step_s", engine.time_step_limits().oscillator_limit)
      .add("case_sha256", c.sha256());
  stages::add_team_summary(summary, engine);
  out.write("summary.json", summary.str());
  std::printf("Loop time of %.6g s for %ld steps with %zu particles: %.4e particle-steps/s "
              "(dense phase %.4e), %ld rebuilds, %.0f B/particle\n",
              loop_seconds, steps, n, rate, dense_rate, engine.rebuilds(), bytes_per_particle);
  std::printf("phases [s]: drift %.3f, rebuild %.3f, forces %.3f, reduction %.3f, walls %.3f\n", phase.drift,
              phase.rebuild, phase.forces, phase.reduction, phase.walls);
  const std::vector<long>& on_team = engine.steps_on_team();
  for (std::size_t t = 1; t < on_team.size(); ++t)
    if (on_team[t] > 0) std::printf("team: %ld steps on %zu thread(s)\n", on_team[t], t);
  if (s.adaptive_team)
    std::printf("team: adaptive, %ld probes, %ld switches\n", engine.team_policy().probes(),
                engine.team_policy().switches());
  std::printf("RESULT code=greenbody N=%zu steps=%ld phi_end=%.6f ftop_N=%.6g Z=%.6g loop_s=%.6g pst_per_s=%.6g "
              "dense_pst_per_s=%.6g bytes_per_particle=%.0f\n",
              n, steps, phi_end, F_end, Z_end, loop_seconds, rate, dense_rate, bytes_per_particle);
  return 0;
}

}  // namespace greenbody::dem
