// Structure-aware fuzzing of contact_law.h5: the input is a list of edits to a
// valid law (any element of any numeric column or attribute set to an
// arbitrary double, columns resized, strings and the schema version changed),
// written through the HDF5 layer and read back. The writer must refuse what the
// reader would refuse (io::OutputError, no file left), the reader must return
// what was written, and the tabulated law must accept the tables or throw
// io::InputError. Raw byte corruption of the HDF5 container is not fuzzed: that
// exercises libhdf5's parser, not ours.
#include <unistd.h>

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <string>

#include "common/errors.h"
#include "common/law_file.h"
#include "dem/law/sampling.h"
#include "dem/law/tabulated_normal.h"

namespace {
using namespace greenbody;

io::LawFile valid_law() {
  const dem::ContactLaw preset(dem::ElasticPlasticAdhesiveNormal({}), {1.0});
  io::LawFile law;
  dem::TableGrid grid;
  grid.points_per_decade = 4;
  law.tables = dem::sample_tables(preset, 50e-6, dem::natural_reference_stress(preset), grid);
  law.parameters = {{"E"}, {"Pa"}, {1e9}, {0.0}, {0.0}};
  io::FeRun run;
  run.radius_m = 50e-6;
  run.h_max_over_R = 0.1;
  run.h_m = {0, 1e-6, 5e-7};
  run.F_N = {0, 1e-3, 1e-4};
  run.a_m = {0, 1e-6, 5e-7};
  run.phase = {0, 0, 1};
  law.fe_runs["run"] = run;
  law.fit = {{"run"}, {"load"}, {0.01}, {0.02}};
  return law;
}

struct Reader {
  const std::uint8_t* p;
  std::size_t n;
  bool take(void* out, std::size_t k) {
    if (n < k) return false;
    std::memcpy(out, p, k);
    p += k, n -= k;
    return true;
  }
};

std::vector<double>* column(io::LawFile& law, unsigned which) {
  io::LawTables& t = law.tables;
  std::vector<double>* columns[] = {&t.h_over_R, &t.loading_force, &t.loading_contact_radius, &t.residual_approach,
                                    &t.unloading_force_exponent, &t.unloading_radius_exponent, &t.pull_off_force,
                                    &t.bond_energy_J_per_m2, &t.tangential_bond_force, &law.parameters.values,
                                    &law.parameters.standard_errors, &law.parameters.covariance,
                                    &law.fe_runs["run"].h_m, &law.fe_runs["run"].F_N, &law.fit.rms};
  return columns[which % (sizeof columns / sizeof columns[0])];
}
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // On tmpfs when there is one: the writer fsyncs, which a disk makes slow.
  static const std::filesystem::path dir =
      std::filesystem::is_directory("/dev/shm") ? std::filesystem::path("/dev/shm") : std::filesystem::temp_directory_path();
  static const std::filesystem::path file = dir / ("greenbody-fuzz-" + std::to_string(::getpid()) + ".h5");
  static const io::LawFile start = valid_law();
  io::LawFile law = start;
  Reader in{data, size};
  std::uint8_t op = 0;
  while (in.take(&op, 1)) {
    std::uint16_t index = 0;
    double value = 0;
    if (!in.take(&index, 2) || !in.take(&value, 8)) break;
    switch (op % 6) {
      case 0: {  // set an element
        auto* c = column(law, op / 6);
        if (!c->empty()) (*c)[index % c->size()] = value;
        break;
      }
      case 1: column(law, op / 6)->resize(index % 12); break;
      case 2: law.schema_version = static_cast<int>(index % 4); break;
      case 3: law.law_family = (index % 3 == 0) ? "tabulated" : (index % 3 == 1 ? "hertz_mindlin" : "nonsense"); break;
      case 4: law.tables.reference_stress_Pa = value; break;
      case 5: law.fe_runs["run"].phase[index % 3] = static_cast<int>(index % 7) - 1; break;
    }
  }
  try {
    io::write_law_file(file, law);
  } catch (const io::OutputError&) {
    if (std::filesystem::exists(file)) __builtin_trap();  // a refused law left a file behind
    return 0;
  }
  try {
    const io::LawFile back = io::read_law_file(file);
    if (back.tables.h_over_R != law.tables.h_over_R || back.tables.loading_force != law.tables.loading_force)
      __builtin_trap();  // not what was written
    if (back.law_family == "tabulated") dem::TabulatedNormal normal(back.tables);
  } catch (const io::InputError&) {
  }
  std::filesystem::remove(file);
  return 0;
}
