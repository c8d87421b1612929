#include "pipeline/pipeline.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <exception>
#include <functional>
#include <cstring>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <mutex>
#include <regex>
#include <set>
#include <sstream>
#include <thread>

#include "common/atomic_file.h"
#include "common/cli.h"
#include "common/errors.h"
#include "common/json.h"
#include "common/law_file.h"
#include "common/sha256.h"
#include "pipeline/pass_through.h"
#include "pipeline/subprocess.h"

namespace greenbody::pipeline {
namespace fs = std::filesystem;
namespace {

constexpr const char* tag = "greenbody";

std::mutex g_say;  // whole lines when stages run side by side
void say(const std::string& line) {
  const std::string text = std::string("[") + tag + "] " + line + "\n";  // one write: whole lines
  std::lock_guard<std::mutex> lock(g_say);
  std::cerr << text << std::flush;
}

// Output of a short query of a tool (--version, --print-defaults); "" when it fails.
std::string query(const fs::path& exe, const std::vector<std::string>& args) {
  if (!fs::exists(exe)) return "";
  std::vector<std::string> argv{exe.string()};
  argv.insert(argv.end(), args.begin(), args.end());
  const auto r = run_process(argv, {}, false);
  return r.exit_code == 0 ? r.output : "";
}

std::string trimmed(std::string s) {
  while (!s.empty() && std::isspace(static_cast<unsigned char>(s.back()))) s.pop_back();
  return s;
}

// "0.50" -> "D050": the stage folder names of the brief (compact_D050).
std::string density_label(double D) {
  char buffer[16];
  std::snprintf(buffer, sizeof buffer, "D%03ld", std::lround(D * 100.0));
  return buffer;
}

// A file given in pipeline.toml is relative to pipeline.toml's folder.
fs::path input_path(const config::Case& c, const std::string& key) {
  const std::string& value = c.string(key);
  if (value.empty()) return {};
  fs::path p = fs::absolute(config::resolve_relative_to(c.source(), value)).lexically_normal();
  if (!fs::is_regular_file(p)) {
    throw io::InputError(c.source().string() + ": key '" + key + "': file '" + p.string() +
                         "' does not exist. Give a path relative to the pipeline file, or \"\" for none.");
  }
  return p;
}

// ------------------------------------------------------------------ stage records

enum class Status { pending, running, finished, failed, not_available, not_run };

const char* status_name(Status s) {
  switch (s) {
    case Status::pending: return "pending";
    case Status::running: return "running";
    case Status::finished: return "finished";
    case Status::failed: return "failed";
    case Status::not_available: return "not_available";
    case Status::not_run: return "not_run";
  }
  return "";
}

struct Stage {
  std::string name;   // folder under DIR: calibrate, compact_D050, crush_D050_axial
  std::string kind;   // calibrate | compact | crush
  double relative_density = NAN;
  std::string direction;
  std::string depends_on;  // the stage it starts from ("" none)
  std::vector<std::string> argv;  // without --resume
  std::string case_text;          // the generated case file ("" none)
  std::string tool_version;
  std::string input_hash;
  bool can_resume = false;        // the tool has --resume and a checkpoint may exist
  Status status = Status::pending;
  bool skipped = false;           // reused from an earlier run
  double wall_time = 0;
  double cpu_time = 0;  // of the tool and its children: wall time alone misleads on a shared machine
  int exit_code = 0;
  std::string note;
  std::string fracture_threshold;  // crush: where its granule fracture threshold comes from (report.md)
};

struct Record {
  std::string input_hash, status;
  double wall_time = 0, cpu_time = 0;
};

// stage.json as written by write_record (flat, one key per line): only the
// fields the pipeline needs back.
Record read_record(const fs::path& file) {
  std::ifstream in(file);
  if (!in) return {};
  std::stringstream s;
  s << in.rdbuf();
  const std::string text = s.str();
  Record r;
  std::smatch m;
  if (std::regex_search(text, m, std::regex("\"input_sha256\": \"([0-9a-f]+)\""))) r.input_hash = m[1];
  if (std::regex_search(text, m, std::regex("\"status\": \"([a-z_]+)\""))) r.status = m[1];
  if (std::regex_search(text, m, std::regex("\"wall_time_s\": ([-+.0-9eE]+)"))) r.wall_time = std::stod(m[1]);
  if (std::regex_search(text, m, std::regex("\"cpu_time_s\": ([-+.0-9eE]+)"))) r.cpu_time = std::stod(m[1]);
  return r;
}

io::JsonObject stage_json(const Stage& s, const fs::path& out) {
  io::JsonObject j;
  j.add("stage", s.name).add("kind", s.kind).add("status", status_name(s.status)).add("input_sha256", s.input_hash);
  if (std::isfinite(s.relative_density)) j.add("relative_density", s.relative_density);
  if (!s.direction.empty()) j.add("direction", s.direction);
  j.add("depends_on", s.depends_on).add("dir", (out / s.name).string()).add("tool_version", s.tool_version);
  std::string cmd;
  for (const auto& a : s.argv) cmd += (cmd.empty() ? "" : " ") + a;
  j.add("command", cmd).add("skipped", s.skipped).add("wall_time_s", s.wall_time).add("cpu_time_s", s.cpu_time);
  j.add("exit_code", s.exit_code);
  if (!s.fracture_threshold.empty()) j.add("fracture_threshold", s.fracture_threshold);
  j.add("note", s.note).add("date", io::utc_timestamp());
  return j;
}

void write_record(const Stage& s, const fs::path& out) {
  io::OutputDir dir(out / s.name);
  dir.write("stage.json", stage_json(s, out).str(2) + "\n");
}

// One run per DIR at a time: a second pipeline on the same folder would race
// the first one's stages.
class DirLock {
 public:
  explicit DirLock(const fs::path& dir) {
    const auto file = dir / ".greenbody.lock";
    fd_ = ::open(file.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
    if (fd_ < 0) throw io::OutputError("cannot create '" + file.string() + "': " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      throw io::OutputError("'" + dir.string() + "' is in use by another `greenbody run` (lock " + file.string() +
                            "); wait for it or choose another --out");
    }
  }
  ~DirLock() { ::close(fd_); }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

std::string file_hash(const fs::path& p) { return p.empty() ? "none" : io::sha256_of_file(p); }

std::string case_header(const std::string& tool, const config::Case& c) {
  return "# " + tool + " case generated by `greenbody run` from " + c.source().string() +
         "\n# (the pass-through tables of the pipeline file; every other key at the tool's default)\n";
}

// What the report shows of a calibrated law (the report script cannot read
// HDF5): identified parameters with standard errors, the fit residual per FE
// run and branch against its tolerance, the fracture threshold, provenance.
void write_law_summary(const fs::path& law_path, const fs::path& json_path) {
  const io::LawFile law = io::read_law_file(law_path);
  io::JsonObject parameters;
  for (std::size_t i = 0; i < law.parameters.names.size(); ++i) {
    io::JsonObject p;
    p.add("value", law.parameters.values[i]).add("standard_error", law.parameters.standard_errors[i]);
    p.add("unit", i < law.parameters.units.size() ? law.parameters.units[i] : "");
    parameters.add(law.parameters.names[i], p);
  }
  const auto& fit = law.fit;
  io::JsonObject residuals, tolerance;
  for (std::size_t r = 0; r < fit.runs.size(); ++r) {
    io::JsonObject row;
    for (std::size_t b = 0; b < fit.branches.size(); ++b) row.add(fit.branches[b], fit.rms[r * fit.branches.size() + b]);
    residuals.add(fit.runs[r], row);
  }
  for (std::size_t b = 0; b < fit.branches.size() && b < fit.tolerance.size(); ++b) {
    tolerance.add(fit.branches[b], fit.tolerance[b]);
  }
  io::JsonObject fracture;
  fracture.add("criterion", law.fracture.criterion).add("weibull_modulus", law.fracture.weibull_modulus);
  fracture.add("scale", law.fracture.scale).add("scale_units", law.fracture.scale_units);
  fracture.add("reference_diameter_m", law.fracture.reference_diameter_m).add("size_exponent", law.fracture.size_exponent);
  fracture.add("modulus_identifiable", law.fracture.modulus_identifiable);  // SE/m <= 0.3 (calibrate/fracture_fit.h)
  io::JsonObject j;
  j.add("file", law_path.string()).add("law_family", law.law_family).add("file_sha256", io::sha256_of_file(law_path));
  j.add("tool_version", law.provenance.tool_version).add("source_data_sha256", law.provenance.source_data_sha256);
  j.add("parameters", parameters).add("fit_rms", residuals).add("fit_tolerance", tolerance).add("fracture", fracture);
  io::write_file_atomically(json_path, j.str(2) + "\n");
}

}  // namespace

// ------------------------------------------------------------------ tools and schema

Tools locate_tools() {
  Tools t;
  const fs::path here = fs::canonical("/proc/self/exe").parent_path();
  t.dem = here / "greenbody-dem";
  t.calibrate = here / "greenbody-calibrate";
  t.python = GREENBODY_PYTHON;
  t.report_script = fs::path(GREENBODY_SOURCE_DIR) / "scripts" / "make_report.py";
  t.dem_defaults = query(t.dem, {"compact", "--print-defaults"});
  t.crush_defaults = query(t.dem, {"crush", "--print-defaults"});
  t.calibrate_defaults = query(t.calibrate, {"all", "--print-defaults"});
  return t;
}

config::Schema pipeline_schema(const Tools& tools) {
  using config::Range;
  config::Schema s("greenbody run");
  s.table("pipeline", "The run: granule tests -> material -> contact law -> die compaction to each relative density "
                      "-> crush in each direction -> report")
      .string("name", "powder", "name of the powder, for the report")
      .real_list("relative_densities", {0.45, 0.50, 0.55}, "",
                 "compact to each of these relative densities (compact.target_relative_density)", Range::between(0.05, 1.0))
      .string_list("directions", {"axial", "diametral"}, "crush each compact in these directions (crush.direction)",
                   {"axial", "diametral"})
      .integer("jobs", 2,
               "stages run at a time: the compactions (and then the crushes) are independent, each a single-threaded "
               "DEM; calibrate always runs alone (its FE runs use calibrate.fem.jobs processes). Results do not "
               "depend on it (each stage is its own seeded process)",
               Range::between(1, 16));
  s.table("law", "Where the DEM's contact law comes from")
      .string("source", "calibrate",
              "calibrate: greenbody-calibrate all fits it to the granule tests (DIR/calibrate/law/contact_law.h5, "
              "law.family = \"tabulated\"); preset: skip the calibration and use the analytic law of [dem.law]",
              {"calibrate", "preset"})
      .string("preset", "elastic_plastic_adhesive", "the analytic family when source = \"preset\"",
              {"hertz_mindlin", "elastic_plastic_adhesive"});
  s.table("inputs", "Granule test data (DESIGN.md, 'Files that the tools exchange'); paths relative to this file")
      .string("plate_tests", "", "plate tests CSV test_id,granule_diameter_m,approach_m,force_N (needed by calibrate)")
      .string("fractures", "", "fracture tests CSV (optional, \"\" = none): the fracture threshold")
      .string("pulloff", "", "pull-off tests CSV (optional, \"\" = none): the bond strength");
  s.table("quick", "Applied with --quick: coarse settings for a run of minutes (each entry is a --set of the tool)")
      .string_list("dem_set", {}, "greenbody-dem compact overrides, e.g. \"fill.count=2000\"")
      .string_list("crush_set", {}, "greenbody-dem crush overrides, e.g. \"crush.platen_speed_m_per_s=0.1\"")
      .string_list("calibrate_set", {}, "greenbody-calibrate overrides, e.g. \"fe.refinement=1\"");
  s.table("report", "The report DIR/report (index.html, report.md, PNG figures)")
      .boolean("make", true, "run scripts/make_report.py at the end");
  if (!tools.dem_defaults.empty()) add_prefixed_tables(s, "dem", tools.dem_defaults, "greenbody-dem compact");
  // crush has its own case (its [run] differs from compact's): its own prefix.
  if (!tools.crush_defaults.empty()) add_prefixed_tables(s, "dem_crush", tools.crush_defaults, "greenbody-dem crush");
  if (!tools.calibrate_defaults.empty()) {
    add_prefixed_tables(s, "calibrate", tools.calibrate_defaults, "greenbody-calibrate all");
  }
  return s;
}

config::Case load_pipeline_case(const config::Schema& schema, const RunOptions& options) {
  auto c = options.pipeline_file.empty() ? config::from_string(schema, "", "defaults", options.overrides)
                                         : config::load(schema, options.pipeline_file, options.overrides);
  if (!options.quick) return c;
  std::vector<std::string> overrides;
  for (const auto& o : c.string_list("quick.dem_set")) overrides.push_back("dem." + o);
  for (const auto& o : c.string_list("quick.crush_set")) overrides.push_back("dem_crush." + o);
  for (const auto& o : c.string_list("quick.calibrate_set")) overrides.push_back("calibrate." + o);
  overrides.insert(overrides.end(), options.overrides.begin(), options.overrides.end());
  return options.pipeline_file.empty() ? config::from_string(schema, "", "defaults", overrides)
                                       : config::load(schema, options.pipeline_file, overrides);
}

// ------------------------------------------------------------------ the run

namespace {

class Runner {
 public:
  Runner(const Tools& tools, const config::Schema& schema, const RunOptions& options, const config::Case& c)
      : tools_(tools), schema_(schema), options_(options), case_(c), out_(options.out_dir) {}

  int run(const std::string& command) {
    const auto start = std::chrono::steady_clock::now();
    plan();
    out_.write_effective_case(case_, command);
    fs::create_directories(out_.dir() / "cases");
    write_manifest(command, 0);
    run_stages(command);
    int code = 0;
    for (const auto& s : stages_) {
      if (s.status == Status::failed) code = std::max(code, s.exit_code == cli::exit_output_error ? 3 : 1);
    }
    if (const int sig = received_signal()) {
      say("stopped by signal " + std::to_string(sig) + "; rerun the same command to continue");
      return 128 + sig;
    }
    const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    write_manifest(command, total);
    if (case_.boolean("report.make")) code = std::max(code, make_report());
    return code;
  }

 private:
  void plan() {
    if (tools_.dem_defaults.empty()) throw io::InputError("greenbody-dem not found (or broken) at " + tools_.dem.string());
    const std::string dem_version = trimmed(query(tools_.dem, {"--version"}));
    const std::string dem_hash = io::sha256_of_file(tools_.dem);

    // The law: calibrated, or the preset of [dem.law].
    std::vector<std::string> law_overrides;
    std::string law_hash;
    std::string calibrate_stage;
    if (case_.string("law.source") == "calibrate") {
      if (tools_.calibrate_defaults.empty()) {
        throw io::InputError(case_.source().string() + ": key 'law.source' = \"calibrate\" needs greenbody-calibrate "
                             "next to greenbody (" + tools_.calibrate.string() + " not found or broken); build it, or "
                             "set law.source = \"preset\"");
      }
      const fs::path tests = input_path(case_, "inputs.plate_tests");
      if (tests.empty()) {
        throw io::InputError(case_.source().string() + ": key 'inputs.plate_tests': law.source = \"calibrate\" needs "
                             "the plate tests CSV");
      }
      const fs::path fractures = input_path(case_, "inputs.fractures");
      const fs::path pulloff = input_path(case_, "inputs.pulloff");
      Stage s;
      s.name = calibrate_stage = "calibrate";
      s.kind = "calibrate";
      s.case_text = case_header("greenbody-calibrate", case_) + sub_case_toml(case_, "calibrate");
      s.tool_version = trimmed(query(tools_.calibrate, {"--version"}));
      s.argv = {tools_.calibrate.string(), "all", case_file(s).string(), "--tests", tests.string()};
      if (!fractures.empty()) s.argv.insert(s.argv.end(), {"--fractures", fractures.string()});
      if (!pulloff.empty()) s.argv.insert(s.argv.end(), {"--pulloff", pulloff.string()});
      s.argv.insert(s.argv.end(), {"--out", (out_.dir() / s.name).string()});
      s.input_hash = io::sha256_hex(s.case_text + s.tool_version + io::sha256_of_file(tools_.calibrate) +
                                    file_hash(tests) + file_hash(fractures) + file_hash(pulloff));
      law_hash = s.input_hash;
      const fs::path law = out_.dir() / "calibrate" / "law" / "contact_law.h5";
      law_overrides = {"dem.law.family=\"tabulated\"", "dem.law.file=" + io::json_quote(law.string())};
      stages_.push_back(s);
    } else {
      law_overrides = {"dem.law.family=\"" + case_.string("law.preset") + "\""};
      law_hash = "preset";
    }

    // The crushes' fracture threshold: the calibrated /fracture of contact_law.h5
    // when the calibration had fracture tests (the DEM criterion, fitted on the
    // FE plate state at each measured fracture), unless the pipeline case sets
    // the crush's threshold itself.
    const bool crush_available = !tools_.crush_defaults.empty();  // else no dem_crush tables
    const bool user_threshold = crush_available && (case_.was_set("dem_crush.fracture.from_law_file") ||
                                                    case_.was_set("dem_crush.fracture.force_N"));
    std::vector<std::string> crush_overrides;
    std::string fracture_threshold;
    if (!crush_available) {
      // no crush stages run (each is marked not available below)
    } else if (!case_.boolean("dem_crush.fracture.enabled")) {
      fracture_threshold = "none: fracture disabled (dem_crush.fracture.enabled = false)";
    } else if (!user_threshold && !calibrate_stage.empty() && !input_path(case_, "inputs.fractures").empty()) {
      crush_overrides.push_back("dem_crush.fracture.from_law_file=true");
      fracture_threshold = "calibrated: /fracture of contact_law.h5 (Weibull fit of the DEM criterion at the "
                           "fracture tests, see the law section)";
    } else if (case_.was_set("dem_crush.fracture.from_law_file") && case_.boolean("dem_crush.fracture.from_law_file")) {
      fracture_threshold = "/fracture of contact_law.h5 (dem_crush.fracture.from_law_file = true in the case)";
    } else {
      fracture_threshold = "fixed: dem_crush.fracture.force_N = " + toml_real(case_.real("dem_crush.fracture.force_N")) +
                           " N at R_ref = " + toml_real(case_.real("dem_crush.fracture.reference_radius_m")) +
                           " m, Weibull modulus " + toml_real(case_.real("dem_crush.fracture.weibull_modulus")) +
                           (calibrate_stage.empty() ? " (preset law: no calibration)"
                            : user_threshold        ? " (set in the pipeline case)"
                                                    : " (no fracture tests in [inputs])");
    }

    std::set<std::string> labels;
    for (const double D : case_.real_list("pipeline.relative_densities")) {
      if (!labels.insert(density_label(D)).second) {
        throw io::InputError(case_.source().string() + ": key 'pipeline.relative_densities': two densities share the "
                             "stage compact_" + density_label(D) + " (folders are named by D to 0.01); give each once");
      }
      std::vector<std::string> overrides = law_overrides;
      overrides.push_back("dem.compact.target_relative_density=" + toml_real(D));
      const config::Case stage_case = with_overrides(overrides);
      Stage compact;
      compact.name = "compact_" + density_label(D);
      compact.kind = "compact";
      compact.relative_density = D;
      compact.depends_on = calibrate_stage;
      compact.case_text = case_header("greenbody-dem compact", case_) + sub_case_toml(stage_case, "dem");
      compact.tool_version = dem_version;
      compact.argv = {tools_.dem.string(), "compact", case_file(compact).string(), "--out",
                      (out_.dir() / compact.name).string()};
      compact.input_hash = io::sha256_hex(compact.case_text + dem_version + dem_hash + law_hash);
      compact.can_resume = true;
      stages_.push_back(compact);

      for (const auto& direction : case_.string_list("pipeline.directions")) {
        Stage crush;
        crush.name = "crush_" + density_label(D) + "_" + direction;
        crush.kind = "crush";
        crush.relative_density = D;
        crush.direction = direction;
        crush.depends_on = compact.name;
        crush.tool_version = dem_version;
        crush.fracture_threshold = fracture_threshold;
        if (tools_.crush_defaults.empty()) {
          crush.status = Status::not_available;
          crush.note = "greenbody-dem has no subcommand 'crush' (yet): stage not available";
        } else {
          std::vector<std::string> crush_sets = overrides;
          crush_sets.insert(crush_sets.end(), crush_overrides.begin(), crush_overrides.end());
          crush.case_text =
              case_header("greenbody-dem crush", case_) + sub_case_toml(with_overrides(crush_sets), "dem_crush");
          crush.argv = {tools_.dem.string(), "crush", case_file(crush).string(), "--from",
                        (out_.dir() / compact.name).string(), "--set", "crush.direction=" + direction,
                        "--out", (out_.dir() / crush.name).string()};
          crush.input_hash = io::sha256_hex(crush.case_text + direction + dem_version + dem_hash + compact.input_hash);
          crush.can_resume = tools_.crush_defaults.find("resume") != std::string::npos ||
                             query(tools_.dem, {"crush", "--help"}).find("--resume") != std::string::npos;
        }
        stages_.push_back(crush);
      }
    }
  }

  // Runs the stages on pipeline.jobs workers. A worker takes the first pending
  // stage (in plan order, those that other stages start from first) whose
  // stage it starts from is done; calibrate runs
  // alone, since every other stage needs its law and it has its own FE jobs.
  // Each stage works on its own copy, published to stages_ under the lock
  // (stage.json and pipeline.json are written from the published state).
  void run_stages(const std::string& command) {
    std::mutex mutex;
    std::condition_variable changed;
    const auto done = [](Status st) { return st != Status::pending && st != Status::running; };
    const auto publish = [&](std::size_t i, const Stage& s) {
      std::lock_guard<std::mutex> lock(mutex);
      stages_[i] = s;
      write_manifest(command, 0);
    };
    // Stages that others start from (calibrate, the compactions) go first: they unlock the most work.
    std::set<std::string> needed;
    for (const auto& s : stages_) needed.insert(s.depends_on);
    // The next stage to run, or npos when there is none now (`finished_all`: none left at all).
    const auto next = [&](bool& finished_all) {
      finished_all = true;
      std::size_t best = std::string::npos;
      for (std::size_t i = 0; i < stages_.size(); ++i) {
        if (stages_[i].status != Status::pending) continue;
        finished_all = false;
        const Stage* from = find(stages_[i].depends_on);
        if (from && !done(from->status)) continue;
        if (needed.count(stages_[i].name)) return i;
        if (best == std::string::npos) best = i;
      }
      return best;
    };
    std::size_t busy = 0;  // workers running a stage
    bool calibrating = false;
    std::exception_ptr error;  // the first error of a worker (e.g. a full disk): stops the others, rethrown
    const auto worker = [&] {
      std::unique_lock<std::mutex> lock(mutex);
      for (;;) {
        bool finished_all = false;
        std::size_t i = std::string::npos;
        changed.wait(lock, [&] {
          if (received_signal() || error) return true;
          i = next(finished_all);
          if (finished_all) return true;
          if (i == std::string::npos || calibrating) return false;
          return stages_[i].kind != "calibrate" || busy == 0;
        });
        if (received_signal() || error || finished_all) break;
        Stage s = stages_[i];
        const Stage* from = find(s.depends_on);
        const Status from_status = from ? from->status : Status::finished;  // done: it no longer changes
        stages_[i].status = Status::running;  // claimed
        ++busy;
        calibrating = s.kind == "calibrate";
        lock.unlock();
        std::exception_ptr failure;
        try {
          run_stage(s, from_status, [&](const Stage& state) { publish(i, state); });
        } catch (...) {
          failure = std::current_exception();
        }
        lock.lock();
        stages_[i] = s;  // "running" only when interrupted by a signal: nothing waits for it then
        if (!failure) {
          try {
            write_manifest(command, 0);
          } catch (...) {
            failure = std::current_exception();
          }
        }
        if (failure && !error) error = failure;
        --busy;
        calibrating = false;
        changed.notify_all();
      }
      changed.notify_all();
    };
    // Stages the plan already found not available (the tool lacks the subcommand): say so, record it.
    for (auto& s : stages_) {
      if (s.status == Status::not_available) run_stage(s, Status::finished, [](const Stage&) {});
    }
    const long jobs = std::max(1L, case_.integer("pipeline.jobs"));
    std::vector<std::thread> workers;
    for (long w = 1; w < jobs; ++w) workers.emplace_back(worker);
    worker();
    for (auto& t : workers) t.join();
    if (error) std::rethrow_exception(error);
  }

  config::Case with_overrides(const std::vector<std::string>& extra) const {
    RunOptions o = options_;
    o.overrides.insert(o.overrides.begin(), extra.begin(), extra.end());
    // The stage's own values (law, target density) come first so that a --set of the user still wins.
    return load_pipeline_case(schema_, o);
  }

  fs::path case_file(const Stage& s) const { return out_.dir() / "cases" / (s.name + ".toml"); }

  const Stage* find(const std::string& name) const {
    for (const auto& s : stages_) {
      if (s.name == name) return &s;
    }
    return nullptr;
  }

  // Runs (or reuses) one stage whose input stage ended with `from_status`
  // (finished when it has none); `publish` shows its intermediate state in pipeline.json.
  void run_stage(Stage& s, Status from_status, const std::function<void(const Stage&)>& publish) {
    const fs::path dir = out_.dir() / s.name;
    if (s.status == Status::not_available) {
      say(s.name + ": not available (" + s.note + ")");
      write_record(s, out_.dir());
      return;
    }
    if (from_status != Status::finished) {
      s.status = Status::not_run;
      s.note = "not run: stage " + s.depends_on + " did not finish";
      say(s.name + ": " + s.note);
      write_record(s, out_.dir());
      return;
    }
    const Record old = read_record(dir / "stage.json");
    if (old.status == "finished" && old.input_hash == s.input_hash) {
      s.status = Status::finished;
      s.skipped = true;
      s.wall_time = old.wall_time;  // the report's run times are those of the run that made the results
      s.cpu_time = old.cpu_time;
      say(s.name + ": finished earlier with the same inputs (sha256 " + s.input_hash.substr(0, 12) + "), skipped");
      if (s.kind == "calibrate" && !fs::exists(dir / "law_summary.json")) summarize_law(s);
      return;
    }
    // Not finished, or other inputs: continue from the tool's checkpoint when
    // asked and possible, else start over (calibrate reuses its own FE cache).
    bool resume = false;
    if (old.status == "running" && old.input_hash == s.input_hash && options_.resume && s.can_resume &&
        fs::exists(dir / "state" / "last.ckpt")) {
      resume = true;
    } else if (s.kind != "calibrate" && fs::exists(dir)) {
      fs::remove_all(dir);
    }
    out_.write("cases/" + s.name + ".toml", s.case_text);
    s.status = Status::running;
    write_record(s, out_.dir());
    publish(s);
    std::vector<std::string> argv = s.argv;
    if (resume) argv.push_back("--resume");
    say(s.name + ": " + (resume ? "resuming" : "running") + " " + fs::path(argv[0]).filename().string() + " " +
        argv[1] + " -> " + dir.string());
    const auto t0 = std::chrono::steady_clock::now();
    const int jobs = static_cast<int>(case_.integer("pipeline.jobs"));
    const ProcessResult r = run_process(argv, dir / "log.txt", options_.echo, jobs > 1 ? s.name + " " : "");
    s.wall_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    s.cpu_time = r.cpu_time_s;
    s.exit_code = r.exit_code;
    if (r.interrupted) {
      say(s.name + ": interrupted (stage.json stays 'running'; a rerun redoes or resumes it)");
      return;
    }
    if (r.exit_code == 0) {
      s.status = Status::finished;
      if (s.kind == "calibrate") summarize_law(s);
      say(s.name + ": finished in " + io::json_number(std::round(s.wall_time * 10) / 10) + " s (CPU " +
          io::json_number(std::round(s.cpu_time * 10) / 10) + " s)");
    } else if (s.kind == "crush" && unknown_subcommand(r.output)) {
      s.status = Status::not_available;
      s.note = "greenbody-dem crush is not available: " + last_line(r.output);
      say(s.name + ": " + s.note);
    } else {
      s.status = Status::failed;
      s.note = last_line(r.output);
      say(s.name + ": FAILED (exit " + std::to_string(r.exit_code) + "): " + s.note + " — see " +
          (dir / "log.txt").string());
    }
    write_record(s, out_.dir());
  }

  // A law file that does not read back is the calibration's failure, not the pipeline's.
  void summarize_law(Stage& s) {
    const fs::path dir = out_.dir() / s.name;
    try {
      write_law_summary(dir / "law" / "contact_law.h5", dir / "law_summary.json");
    } catch (const io::InputError& e) {
      s.status = Status::failed;
      s.exit_code = cli::exit_input_error;
      s.note = std::string("its contact_law.h5 does not read back: ") + e.what();
      say(s.name + ": FAILED: " + s.note);
    }
  }

  static bool unknown_subcommand(const std::string& output) {
    return output.find("not expected") != std::string::npos || output.find("unknown subcommand") != std::string::npos ||
           output.find("Unknown subcommand") != std::string::npos;
  }

  static std::string last_line(const std::string& output) {
    std::istringstream lines(output);
    std::string last;
    for (std::string line; std::getline(lines, line);) {
      if (!trimmed(line).empty()) last = trimmed(line);
    }
    return last;
  }

  void write_manifest(const std::string& command, double total_time) const {
    std::ostringstream stages;
    stages << "[";
    for (std::size_t i = 0; i < stages_.size(); ++i) {
      stages << (i ? ",\n" : "\n") << stage_json(stages_[i], out_.dir()).str(2);
    }
    stages << "\n]";
    io::JsonObject j;
    j.add("tool", cli::version_string("greenbody")).add("command", command).add("date", io::utc_timestamp());
    j.add("pipeline_file", case_.source().string()).add("pipeline_case_sha256", case_.sha256());
    j.add("name", case_.string("pipeline.name")).add("law_source", case_.string("law.source"));
    j.add("quick", options_.quick).add("relative_densities", case_.real_list("pipeline.relative_densities"));
    j.add("dem_version", trimmed(query(tools_.dem, {"--version"})));
    j.add("dem_sha256", io::sha256_of_file(tools_.dem));
    if (fs::exists(tools_.calibrate)) {
      j.add("calibrate_version", trimmed(query(tools_.calibrate, {"--version"})));
      j.add("calibrate_sha256", io::sha256_of_file(tools_.calibrate));
    }
    j.add("total_wall_time_s", total_time);
    std::string text = j.str(2);
    // JsonObject has no arrays of objects: splice the stage list in before the closing brace.
    text.insert(text.rfind('}'), ",\n  \"stages\": " + stages.str() + "\n");
    out_.write("pipeline.json", text + "\n");
  }

  int make_report() {
    say("report: " + tools_.python.string() + " " + tools_.report_script.string());
    const auto r = run_process({tools_.python.string(), tools_.report_script.string(), out_.dir().string()},
                               out_.dir() / "report.log", false);
    std::cout << r.output;
    if (r.exit_code != 0) {
      say("report FAILED (exit " + std::to_string(r.exit_code) + "), see " + (out_.dir() / "report.log").string());
      return r.exit_code == cli::exit_output_error ? 3 : 1;
    }
    say("report: " + (out_.dir() / "report" / "index.html").string());
    return 0;
  }

  const Tools& tools_;
  const config::Schema& schema_;
  const RunOptions& options_;
  const config::Case& case_;
  io::OutputDir out_;
  std::vector<Stage> stages_;
};

}  // namespace

namespace {
// A pass-through table is unknown when its tool was not found: say so.
std::string missing_tool_hint(const Tools& tools, const std::string& message) {
  std::string hint;
  const auto note = [&](const std::string& prefix, const std::string& defaults, const fs::path& exe) {
    if (defaults.empty() && (message.find("'" + prefix + ".") != std::string::npos ||
                             message.find("'" + prefix + "'") != std::string::npos)) {
      hint += "\n(the [" + prefix + ".*] tables come from " + exe.filename().string() + ", which was not found or "
              "failed at " + exe.string() + ": build it, e.g. cmake --build BUILD --target " + exe.filename().string() + ")";
    }
  };
  note("calibrate", tools.calibrate_defaults, tools.calibrate);
  note("dem", tools.dem_defaults, tools.dem);
  note("dem_crush", tools.crush_defaults, tools.dem);
  return hint;
}
}  // namespace

int run_pipeline(const Tools& tools, const config::Schema& schema, const RunOptions& options,
                 const std::string& command) {
  install_signal_forwarding();
  const config::Case c = [&] {
    try {
      return load_pipeline_case(schema, options);
    } catch (const io::InputError& e) {
      throw io::InputError(std::string(e.what()) + missing_tool_hint(tools, e.what()));
    }
  }();
  RunOptions absolute = options;
  absolute.out_dir = fs::absolute(options.out_dir).lexically_normal();  // stage commands work from any folder
  io::OutputDir out(absolute.out_dir);  // unwritable --out: OutputError (exit 3) before anything runs
  DirLock lock(out.dir());
  Runner runner(tools, schema, absolute, c);
  return runner.run(command);
}

}  // namespace greenbody::pipeline
