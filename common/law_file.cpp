#include "common/law_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <cerrno>
#include <cmath>
#include <cstring>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/hdf5.h"

namespace greenbody::io {
namespace {

using h5::Dataset;
using h5::Group;
using h5::Object;

// ---------------------------------------------------------------- the schema, shared by writer and reader

// "tabulated" carries the law as tables; the presets record only their parameters.
const std::string law_families[] = {"tabulated", "hertz_mindlin", "elastic_plastic_adhesive"};
const std::string& tabulated = law_families[0];

const char* const none = "none";          // `units` of string data
const char* const dimensionless = "1";    // `units` of pure numbers (UDUNITS spelling)

// What a number may be. NaN is never allowed.
enum class Range { finite, non_negative, positive, non_negative_or_inf };

struct ProvenanceField {
  const char* name;
  std::string Provenance::*value;
};
const ProvenanceField provenance_fields[] = {
    {"tool_version", &Provenance::tool_version},
    {"git_revision", &Provenance::git_revision},
    {"created_utc", &Provenance::created_utc},
    {"source_data_sha256", &Provenance::source_data_sha256},
    {"case_sha256", &Provenance::case_sha256},
    {"command", &Provenance::command},
};

struct TableAttribute {
  const char* name;
  double LawTables::*value;
  Range range;
};
const TableAttribute table_attributes[] = {
    {"reference_stress_Pa", &LawTables::reference_stress_Pa, Range::positive},
    {"reference_radius_m", &LawTables::reference_radius_m, Range::positive},
    {"youngs_modulus_Pa", &LawTables::youngs_modulus_Pa, Range::positive},
    {"poisson_ratio", &LawTables::poisson_ratio, Range::finite},  // (-1, 0.5]: checked on read
};

struct TableColumn {
  const char* name;
  std::vector<double> LawTables::*values;
  Range range;
  const char* units;
  const char* description;
};
// h_over_R first: it defines the grid length m that every other column must have.
const TableColumn table_columns[] = {
    {"h_over_R", &LawTables::h_over_R, Range::positive, dimensionless,
     "grid of the approach h/R_ref; also the h_max/R_ref of the h_max-indexed columns; "
     "strictly ascending (uniform in log10)"},
    {"loading_force", &LawTables::loading_force, Range::non_negative, dimensionless,
     "virgin-loading force F_L/(sigma_ref R_ref^2) at h/R_ref"},
    {"loading_contact_radius", &LawTables::loading_contact_radius, Range::non_negative,
     dimensionless, "contact radius a/R_ref on virgin loading at h/R_ref"},
    {"residual_approach", &LawTables::residual_approach, Range::non_negative, dimensionless,
     "residual approach h_r/R_ref after unloading from h_max/R_ref (below h_max/R_ref)"},
    {"unloading_force_exponent", &LawTables::unloading_force_exponent, Range::finite,
     dimensionless, "exponent of the elastic unloading/reloading force branch from h_max/R_ref"},
    {"unloading_radius_exponent", &LawTables::unloading_radius_exponent, Range::finite,
     dimensionless, "exponent of the contact radius on unloading from h_max/R_ref"},
    {"pull_off_force", &LawTables::pull_off_force, Range::non_negative, dimensionless,
     "magnitude of the pull-off force F_b/(sigma_ref R_ref^2) of a contact bonded at h_max/R_ref"},
    {"bond_energy_J_per_m2", &LawTables::bond_energy_J_per_m2, Range::non_negative, "J/m^2",
     "work of separation per unit bonded area after loading to h_max/R_ref (not scaled)"},
    {"tangential_bond_force", &LawTables::tangential_bond_force, Range::non_negative,
     dimensionless,
     "magnitude of the tangential bond strength /(sigma_ref R_ref^2) of a contact bonded at "
     "h_max/R_ref"},
};

const char* const phase_meaning = "0 = load, 1 = unload, 2 = reload, 3 = tension";

// Preset families record only their parameters; their /tables may be empty.
bool has_tables(const std::string& law_family, const LawTables& tables) {
  return law_family == tabulated || !tables.h_over_R.empty();
}

bool is_empty(const FitReport& fit) {
  return fit.runs.empty() && fit.branches.empty() && fit.rms.empty() && fit.tolerance.empty();
}

// ---------------------------------------------------------------- writer

void describe(const Object& object, const std::string& units, const std::string& description) {
  object.set_attribute("units", units);
  object.set_attribute("description", description);
}

template <class T>
void put(const Group& group, const std::string& name, const std::vector<T>& data,
         const std::string& units, const std::string& description,
         std::vector<hsize_t> dims = {}) {
  describe(group.create_dataset(name, data, std::move(dims)), units, description);
}

// rows x cols if data fills it; otherwise 1-D, so that the read-back check
// reports the inconsistency in the same words as any other (instead of a throw here).
std::vector<hsize_t> matrix_dims(std::size_t size, std::size_t rows, std::size_t cols) {
  if (size == rows * cols) return {rows, cols};
  return {size};
}

void write_contents(const Group& root, const LawFile& law) {
  describe(root, law.units, "greenbody contact law for the DEM (contact_law.h5, see common/law_file.h)");
  root.set_attribute("schema_version", law.schema_version);
  root.set_attribute("law_family", law.law_family);
  for (const ProvenanceField& field : provenance_fields)
    root.set_attribute(field.name, law.provenance.*field.value);

  const FittedParameters& p = law.parameters;
  const Group parameters = root.create_group("parameters");
  describe(parameters, "per parameter, see /parameters/units",
           "law parameters fitted by greenbody-calibrate, with standard errors and covariance");
  put(parameters, "names", p.names, none, "parameter names");
  put(parameters, "units", p.units, none, "SI unit of each parameter");
  put(parameters, "values", p.values, "see /parameters/units", "fitted values");
  put(parameters, "standard_errors", p.standard_errors, "see /parameters/units",
      "standard errors; +inf = not identifiable from the data");
  const std::size_t n = p.names.size();
  put(parameters, "covariance", p.covariance, "units[i] * units[j]", "covariance of the parameters, n x n",
      matrix_dims(p.covariance.size(), n, n));

  const LawTables& t = law.tables;
  const Group tables = root.create_group("tables");
  describe(tables, "1 (h/R_ref, a/R_ref, F/(sigma_ref R_ref^2)) unless a dataset says otherwise",
           "the law sampled on one grid; R_ref = 2 R* (= R for an equal pair)");
  if (has_tables(law.law_family, t)) {
    for (const TableAttribute& a : table_attributes) tables.set_attribute(a.name, t.*a.value);
    tables.set_attribute("interpolation", t.interpolation);
    for (const TableColumn& c : table_columns) put(tables, c.name, t.*c.values, c.units, c.description);
  }

  const Group fe_runs = root.create_group("fe_runs");
  describe(fe_runs, "SI", "FE two-granule runs the law was fitted to, one group per run");
  for (const auto& [name, run] : law.fe_runs) {
    const Group g = fe_runs.create_group(name);
    describe(g, "SI", "FE curve of run " + name + " (full approach and full axial force)");
    g.set_attribute("radius_m", run.radius_m);
    g.set_attribute("h_max_over_R", run.h_max_over_R);
    g.set_attribute("case_sha256", run.case_sha256);
    g.set_attribute("role", run.role);
    put(g, "h_m", run.h_m, "m", "approach h");
    put(g, "F_N", run.F_N, "N", "axial contact force F");
    put(g, "a_m", run.a_m, "m", "contact radius a");
    put(g, "phase", run.phase, dimensionless, phase_meaning);
  }

  const FitReport& f = law.fit;
  const Group fit = root.create_group("fit");
  describe(fit, dimensionless,
           "relative RMS residual of the law per FE run and branch, and the tolerance per branch");
  if (!is_empty(f)) {
    put(fit, "runs", f.runs, none, "FE runs (rows of rms)");
    put(fit, "branches", f.branches, none, "law branches (columns of rms)");
    put(fit, "rms", f.rms, dimensionless, "relative RMS residual, runs x branches",
        matrix_dims(f.rms.size(), f.runs.size(), f.branches.size()));
    put(fit, "tolerance", f.tolerance, dimensionless, "largest acceptable rms per branch");
  }

  const FractureModel& m = law.fracture;
  const Group fracture = root.create_group("fracture");
  describe(fracture, "SI; scale in scale_units",
           "granule fracture criterion with a Weibull threshold distribution; criterion \"\" = none");
  fracture.set_attribute("criterion", m.criterion);
  fracture.set_attribute("weibull_modulus", m.weibull_modulus);
  fracture.set_attribute("scale", m.scale);
  fracture.set_attribute("scale_units", m.scale_units);
  fracture.set_attribute("reference_diameter_m", m.reference_diameter_m);
  fracture.set_attribute("size_exponent", m.size_exponent);
  fracture.set_attribute("modulus_identifiable", m.modulus_identifiable ? 1 : 0);
  fracture.set_attribute("modulus_relative_standard_error", m.modulus_relative_standard_error);
}

// The data must be on disk before the rename makes them visible under the final
// name; otherwise a system crash could leave a complete-looking, empty file.
void flush_to_disk(const std::filesystem::path& path, const std::string& label) {
  const int fd = ::open(path.c_str(), O_RDONLY);
  const bool ok = fd >= 0 && ::fsync(fd) == 0;
  const int error = errno;
  if (fd >= 0) ::close(fd);
  if (!ok) throw OutputError(label + ": cannot flush to disk: " + std::strerror(error));
}

// ---------------------------------------------------------------- reader

// The extent a dataset must have; `any` marks the dataset that sets a length.
constexpr hsize_t any = ~hsize_t{0};
struct Shape {
  std::vector<hsize_t> dims;
  std::string meaning;  // why, for the message: "one per entry of /parameters/names"
};

std::string format_dims(const std::vector<hsize_t>& dims) {
  if (dims.empty()) return "scalar";
  std::string s = "[";
  for (std::size_t i = 0; i < dims.size(); ++i)
    s += (i ? " x " : "") + (dims[i] == any ? std::string("any") : std::to_string(dims[i]));
  return s + "]";
}

std::string format_value(double v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "+inf" : "-inf";
  char buffer[32];  // shortest text that reads back as v: 0.1, not 0.10000000000000001
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v).ptr;
  return std::string(buffer, end);
}

bool in_range(double v, Range range) {
  switch (range) {
    case Range::finite: return std::isfinite(v);
    case Range::non_negative: return std::isfinite(v) && v >= 0;
    case Range::positive: return std::isfinite(v) && v > 0;
    case Range::non_negative_or_inf: return !std::isnan(v) && v >= 0;
  }
  return false;
}

const char* expected(Range range) {
  switch (range) {
    case Range::finite: return "finite";
    case Range::non_negative: return "finite and >= 0";
    case Range::positive: return "finite and > 0";
    case Range::non_negative_or_inf: return ">= 0, or +inf for not identifiable";
  }
  return "";
}

Dataset open_with_shape(const Group& group, const std::string& name, const Shape& shape) {
  Dataset dataset = group.open_dataset(name);
  const std::vector<hsize_t> found = dataset.shape();
  bool ok = found.size() == shape.dims.size();
  for (std::size_t i = 0; ok && i < found.size(); ++i)
    ok = shape.dims[i] == any || shape.dims[i] == found[i];
  if (!ok)
    dataset.fail("shape is " + format_dims(found) + ", expected " + format_dims(shape.dims) +
                 (shape.meaning.empty() ? "" : " (" + shape.meaning + ")"));
  return dataset;
}

template <class T>
std::vector<T> read_array(const Group& group, const std::string& name, const Shape& shape) {
  return open_with_shape(group, name, shape).read<T>();
}

// The one way numeric datasets are read: shape first, then every value.
std::vector<double> read_numbers(const Group& group, const std::string& name, const Shape& shape,
                                 Range range) {
  const Dataset dataset = open_with_shape(group, name, shape);
  std::vector<double> values = dataset.read<double>();
  const std::size_t cols = shape.dims.size() == 2 ? shape.dims[1] : 0;
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (in_range(values[i], range)) continue;
    const std::string index = cols ? "[" + std::to_string(i / cols) + "][" + std::to_string(i % cols) + "]"
                                   : "index " + std::to_string(i);
    dataset.fail(format_value(values[i]) + " at " + index + ", expected " + expected(range));
  }
  return values;
}

double read_number(const Object& object, const std::string& name, Range range) {
  const double value = object.attribute<double>(name);
  if (!in_range(value, range))
    object.fail("attribute " + name + " is " + format_value(value) + ", expected " + expected(range));
  return value;
}

FittedParameters read_parameters(const Group& g) {
  FittedParameters p;
  p.names = read_array<std::string>(g, "names", {{any}, ""});
  const hsize_t n = p.names.size();
  const Shape per_parameter{{n}, "one per entry of " + g.path() + "/names"};
  p.units = read_array<std::string>(g, "units", per_parameter);
  p.values = read_numbers(g, "values", per_parameter, Range::finite);
  p.standard_errors = read_numbers(g, "standard_errors", per_parameter, Range::non_negative_or_inf);
  p.covariance = read_numbers(g, "covariance", {{n, n}, "n x n for the n entries of " + g.path() + "/names"},
                              Range::finite);
  return p;
}

LawTables read_tables(const Group& g, bool required) {
  LawTables t;
  if (!required && g.children().empty()) return t;

  for (const TableAttribute& a : table_attributes) t.*a.value = read_number(g, a.name, a.range);
  if (!(t.poisson_ratio > -1 && t.poisson_ratio <= 0.5))
    g.fail("attribute poisson_ratio is " + format_value(t.poisson_ratio) + ", expected -1 < nu <= 0.5");
  t.interpolation = g.attribute<std::string>("interpolation");

  const TableColumn& grid_column = table_columns[0];
  std::vector<double>& x = t.*grid_column.values;
  x = read_numbers(g, grid_column.name, {{any}, ""}, grid_column.range);
  if (x.size() < 2)
    g.open_dataset(grid_column.name)
        .fail("has " + std::to_string(x.size()) + " points, expected at least 2 to interpolate");
  for (std::size_t i = 1; i < x.size(); ++i)
    if (!(x[i] > x[i - 1]))
      g.open_dataset(grid_column.name)
          .fail("not strictly ascending: " + format_value(x[i]) + " at index " + std::to_string(i) +
                " follows " + format_value(x[i - 1]));

  const Shape grid{{x.size()}, "one per entry of " + g.path() + "/" + grid_column.name};
  for (const TableColumn& c : table_columns)
    if (&c != &grid_column) t.*c.values = read_numbers(g, c.name, grid, c.range);

  // The unloading branch runs from h_max down to h_r: h_r must lie below h_max.
  for (std::size_t i = 0; i < x.size(); ++i)
    if (!(t.residual_approach[i] < x[i]))
      g.open_dataset("residual_approach")
          .fail(format_value(t.residual_approach[i]) + " at index " + std::to_string(i) +
                ", expected below its h_max/R_ref = " + format_value(x[i]));
  return t;
}

std::map<std::string, FeRun> read_fe_runs(const Group& g) {
  std::map<std::string, FeRun> runs;
  for (const std::string& name : g.children()) {
    const Group r = g.open_group(name);
    FeRun run;
    run.radius_m = read_number(r, "radius_m", Range::positive);
    run.h_max_over_R = read_number(r, "h_max_over_R", Range::positive);
    run.case_sha256 = r.attribute<std::string>("case_sha256");
    if (r.has_attribute("role")) {  // files written before held-out runs have none: all were fitted
      run.role = r.attribute<std::string>("role");
      if (run.role != fe_run_fit && run.role != fe_run_held_out)
        r.fail("attribute role is '" + run.role + "', expected " + fe_run_fit + " or " + fe_run_held_out);
    }
    run.h_m = read_numbers(r, "h_m", {{any}, ""}, Range::finite);
    const Shape per_sample{{run.h_m.size()}, "one per entry of " + r.path() + "/h_m"};
    run.F_N = read_numbers(r, "F_N", per_sample, Range::finite);
    run.a_m = read_numbers(r, "a_m", per_sample, Range::non_negative);
    run.phase = read_array<int>(r, "phase", per_sample);
    const auto bad = std::find_if(run.phase.begin(), run.phase.end(), [](int phase) {
      return phase < static_cast<int>(FePhase::load) || phase > static_cast<int>(FePhase::tension);
    });
    if (bad != run.phase.end())
      r.open_dataset("phase").fail("unknown phase " + std::to_string(*bad) + " at index " +
                                   std::to_string(bad - run.phase.begin()) + ", expected " + phase_meaning);
    runs.emplace(name, std::move(run));
  }
  return runs;
}

FitReport read_fit(const Group& g) {
  FitReport fit;
  if (g.children().empty()) return fit;  // no fit recorded (e.g. a preset law)
  fit.runs = read_array<std::string>(g, "runs", {{any}, ""});
  fit.branches = read_array<std::string>(g, "branches", {{any}, ""});
  const hsize_t runs = fit.runs.size(), branches = fit.branches.size();
  const Shape runs_by_branches{{runs, branches},
                               "runs x branches, from " + g.path() + "/runs and " + g.path() + "/branches"};
  fit.rms = read_numbers(g, "rms", runs_by_branches, Range::non_negative);
  fit.tolerance = read_numbers(g, "tolerance", {{branches}, "one per entry of " + g.path() + "/branches"},
                               Range::non_negative);
  return fit;
}

FractureModel read_fracture(const Group& g) {
  FractureModel m;
  m.criterion = g.attribute<std::string>("criterion");
  // Without a criterion the numbers are placeholders; with one they must be usable.
  const Range required = m.criterion.empty() ? Range::finite : Range::positive;
  m.weibull_modulus = read_number(g, "weibull_modulus", required);
  m.scale = read_number(g, "scale", required);
  m.scale_units = g.attribute<std::string>("scale_units");
  if (!m.criterion.empty() && m.scale_units != "N" && m.scale_units != "Pa")
    g.fail("attribute scale_units is '" + m.scale_units + "', expected N or Pa");
  m.reference_diameter_m = read_number(g, "reference_diameter_m", required);
  m.size_exponent = read_number(g, "size_exponent", Range::finite);
  // Files written before the identifiability check have neither attribute:
  // their modulus reads as identifiable (what every reader assumed then).
  if (g.has_attribute("modulus_identifiable")) {
    const int identifiable = g.attribute<int>("modulus_identifiable");
    if (identifiable != 0 && identifiable != 1)
      g.fail("attribute modulus_identifiable is " + std::to_string(identifiable) + ", expected 0 or 1");
    m.modulus_identifiable = identifiable == 1;
  }
  if (g.has_attribute("modulus_relative_standard_error"))
    m.modulus_relative_standard_error = read_number(g, "modulus_relative_standard_error", Range::non_negative_or_inf);
  return m;
}

// Reads and validates everything; errors name the file and object (InputError).
LawFile read_contents(const Group& root) {
  LawFile law;
  // The version first: a file of another schema may differ in everything else.
  law.schema_version = root.attribute<int>("schema_version");
  if (law.schema_version != law_schema_version)
    root.fail("attribute schema_version is " + std::to_string(law.schema_version) +
              ", but this greenbody supports schema_version " + std::to_string(law_schema_version) +
              " only");
  law.law_family = root.attribute<std::string>("law_family");
  if (std::find(std::begin(law_families), std::end(law_families), law.law_family) == std::end(law_families)) {
    std::string known;
    for (const std::string& family : law_families) known += (known.empty() ? "" : ", ") + family;
    root.fail("attribute law_family is '" + law.law_family + "', expected one of " + known);
  }
  law.units = root.attribute<std::string>("units");
  for (const ProvenanceField& field : provenance_fields)
    law.provenance.*field.value = root.attribute<std::string>(field.name);

  law.parameters = read_parameters(root.open_group("parameters"));
  law.tables = read_tables(root.open_group("tables"), law.law_family == tabulated);
  law.fe_runs = read_fe_runs(root.open_group("fe_runs"));
  law.fit = read_fit(root.open_group("fit"));
  law.fracture = read_fracture(root.open_group("fracture"));
  return law;
}

}  // namespace

void write_law_file(const std::filesystem::path& file, const LawFile& law) {
  const std::string label = file.string();
  // Checked here because HDF5 would name the temporary file and its open() flags.
  const std::filesystem::path directory = file.has_parent_path() ? file.parent_path() : ".";
  if (std::error_code ec; !std::filesystem::is_directory(directory, ec))
    throw OutputError(label + ": cannot write: " + directory.string() + " is not an existing directory");
  TemporaryPath temporary(file);  // removed on every way out except the rename (common/atomic_file.h)
  {
    h5::File h5file = h5::File::create(temporary.path(), label);
    write_contents(h5file, law);
    h5file.close();
  }
  // Read the file back through the reader, so a file that read_law_file()
  // would reject (a NaN from a failed fit, inconsistent lengths) is never published.
  try {
    read_contents(h5::File::open_read(temporary.path(), label));
  } catch (const InputError& e) {
    throw OutputError(std::string(e.what()) + " (not written: the law given to write_law_file is invalid)");
  }
  flush_to_disk(temporary.path(), label);
  if (const int e = temporary.move_onto_target()) {
    throw OutputError(label + ": cannot move the finished file into place: " + std::strerror(e));
  }
}

LawFile read_law_file(const std::filesystem::path& file) {
  try {
    return read_contents(h5::File::open_read(file));
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) +
                     "; expected a contact law of schema_version 1: check the path, or regenerate "
                     "the file with `greenbody-calibrate law`");
  }
}

}  // namespace greenbody::io
