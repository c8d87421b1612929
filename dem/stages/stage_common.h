#pragma once
// What the stage drivers (compact, crush) share: Cundall's local damping, the
// curve table they record (kept in memory and written atomically, so a resumed
// run writes the whole curve again, never a truncated one), and checkpoints.
//
// A checkpoint (DIR/state/<name>.ckpt) holds: the command ("compact",
// "crush"), the sha256 of the effective case it ran, the law file it ran
// (path and sha256 of its bytes: a tabulated law is outside the case, so the
// case's hash does not cover it; version 3), the stage and the
// driver's own loop state (a list of fields the driver names once for both
// writing and reading), the rows of the curve so far, and the engine's state
// (Engine::save_state: particles, walls, contact histories, fracture state,
// time, counters). The runs use no random numbers after the fill packing (and
// the per-granule fracture thresholds are drawn once from the seed and saved),
// so nothing else is needed for a bitwise continuation.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "common/atomic_file.h"
#include "common/case_file.h"
#include "common/errors.h"
#include "common/json.h"
#include "dem/engine/binary_io.h"
#include "dem/engine/engine.h"

namespace greenbody::dem::stages {

// Cundall (1987) local non-viscous damping, PFC's "local damping": each
// velocity component is decelerated by alpha |F_k| / m over the step, never
// reversed; removes energy from oscillation, not from steady motion under a
// steady load.
void apply_local_damping(Particles& P, double alpha, double dt);

// Mass-proportional viscous ("background") damping: every velocity is
// multiplied by exp(-rate dt), a drag -rate m v that also stops free flight
// (Cundall's local damping acts only where a net force acts, so a granule
// snapped off a face by a breaking bond flies on). A quasi-static device for
// the release phases (damping proportional to mass, Rayleigh; PFC's viscous
// damping); it must not show in what is measured (tests).
void apply_viscous_damping(Particles& P, double rate, double dt);

// Work done on the granules in the last step by the moving walls (minus the
// force on a wall times its velocity) and by gravity [J].
double step_work(const Engine& e, const Vec3& gravity);

// Rows of numbers plus a text label (the stage), written at the end and at
// every checkpoint.
class CurveTable {
 public:
  CurveTable(std::vector<std::string> columns, std::string comment)
      : columns_(std::move(columns)), comment_(std::move(comment)) {}
  void add(std::vector<double> values, const std::string& label);
  void write(const std::filesystem::path& path) const;
  void save(binary::Writer& out) const;
  void load(binary::Reader& in);
  std::size_t rows() const { return labels_.size(); }

 private:
  std::vector<std::string> columns_;  // numeric columns, then "stage"
  std::string comment_;
  std::vector<double> values_;  // row-major
  std::vector<std::string> labels_;
};

// The driver's loop state, visited field by field for writing and reading.
using FieldVisitor = std::function<void(binary::Writer*, binary::Reader*)>;

// The contact law file a run used (law.family = "tabulated"): its path as
// resolved (relative to the case file, as make_contact_law does) and the
// sha256 of its bytes; both empty for the analytic families.
struct LawFileStamp {
  std::string path;
  std::string sha256;
};
std::filesystem::path law_file_path(const config::Case& c);  // "" unless tabulated
LawFileStamp law_file_stamp(const config::Case& c);

struct CheckpointHeader {
  std::string command;     // "compact" | "crush"
  std::string case_sha256;
  std::string stage;       // the stage running when it was written
  // The specimen a later command starts from: compact after eject: {height,
  // radius} of the ejected compact [m]; empty otherwise.
  std::vector<double> specimen;
  // The law file the state was made with (version 3; empty in version 2
  // checkpoints and for analytic laws): its contact histories (h_max, bonds)
  // belong to that law.
  LawFileStamp law;
};

// Writes atomically (a killed run leaves the previous checkpoint whole).
void write_checkpoint(const std::filesystem::path& path, const CheckpointHeader& header,
                      const FieldVisitor& fields, const CurveTable& table, const Engine& engine);
// Reads one; refuses another command or another case (InputError naming the
// file; an empty expected command or sha256 accepts any), and a law file whose
// bytes differ from the ones the state was made with (expected.law.sha256
// non-empty and the checkpoint's recorded: the message names both files and
// hashes). Reads versions 2 (no law stamp) and 3. The driver fields are
// a length-prefixed block, so a reader that does not know them (fields ==
// nullptr) skips them.
// The engine must be built with the case's law and settings.
// engine == nullptr: only the header, the fields and the table are read.
CheckpointHeader read_checkpoint(const std::filesystem::path& path, const CheckpointHeader& expected,
                                 const FieldVisitor& fields, CurveTable* table, Engine* engine);

// Helper for FieldVisitor lambdas: f(w, r, x, y, ...) puts or gets each.
template <class... T>
void visit_fields(binary::Writer* w, binary::Reader* r, T&... x) {
  if (w) (w->put(x), ...);
  else (r->get(x), ...);
}

// Per-particle and force-chain output every run.vtu_every steps:
// DIR/vtu/particles_<step>.vtu (radius, velocity, Love–Weber stress,
// fractured flag), DIR/vtu/contacts_<step>.vtu (one line per touching granule
// pair, normal force magnitude |F| and bond state), and DIR/particles.pvd,
// DIR/contacts.pvd listing them in time (dem/io/vtk_output.h). The lists of
// written files go into checkpoints, so a resumed run extends the series.
class VtuSeries {
 public:
  explicit VtuSeries(std::filesystem::path dir) : dir_(std::move(dir)) {}
  void write(const Engine& engine, const std::string& stage);
  void save(binary::Writer& out) const;
  void load(binary::Reader& in);

 private:
  std::filesystem::path dir_;
  std::vector<double> times_;
  std::vector<std::string> names_;  // "<stage>_<step>"
};

// The files of --out that look like results and that a run writes before it
// has finished: effective_case.toml (written first, so a full disk or an
// unwritable --out fails before any stepping) and the curve CSV (rewritten
// beside every checkpoint). Taken at the start of a run; a run that ends in an
// error (destroyed without keep()) puts back what each file held before it,
// or removes it, so a failed run leaves nothing that looks like a result of
// it. Checkpoints (state/) are left for --resume, and so is everything of a
// run stopped by --stop-after-steps or a kill.
class PublishedOutputs {
 public:
  PublishedOutputs(const io::OutputDir& out, const std::vector<std::string>& names);
  ~PublishedOutputs();
  PublishedOutputs(const PublishedOutputs&) = delete;
  PublishedOutputs& operator=(const PublishedOutputs&) = delete;
  void keep() { keep_ = true; }

 private:
  struct Earlier {
    std::filesystem::path path;
    bool existed = false;
    std::string contents;
  };
  std::vector<Earlier> files_;
  bool keep_ = false;
};

// An invalid time step (Engine::set_time_step / setup's std::invalid_argument
// message) as an InputError that names where the step came from: the --set
// argument of the command line, the case file, or the automatic rule (the
// keys that set it) when run.time_step_s is 0.
io::InputError time_step_error(const config::Case& c, const std::string& command_line, const std::string& message);

// The doc of run.adaptive_team (compact, crush, bench-compact).
extern const char* const adaptive_team_doc;
// summary.json: whether the team adapts, and, like wall_time_s, what this
// process did (not checkpointed: a resumed run counts its own): the steps on
// each team size ("team_steps_1_thread", "team_steps_2_threads", ..) and the
// policy's "team_probes" and "team_switches".
void add_team_summary(io::JsonObject& summary, const Engine& e);

// "ETA" from the steps done and expected in a stage.
double eta_seconds(double elapsed, long step, long expected);

// The largest granule speed |v| [m/s].
double largest_speed(const Particles& P);

// The compact: the largest cluster of touching (or bonded) granules. Granules
// that came loose (and may lie anywhere) are not part of it.
std::vector<char> largest_cluster(const Engine& e);

// The bulk end face along one direction, from each granule's outer extent
// along it (larger = further out): the outermost extent that at least
// `enough` granules reach to within `band` of (a flat face pressed by a punch
// has many such granules; a protrusion standing out by more than `band` has
// fewer). The granules beyond it protrude.
struct BulkFace {
  double position = 0;
  long protruding = 0;
};
BulkFace bulk_end_face(std::vector<double> extent, long enough, double band);

// How far the granules stand off the bulk of a free compact on the die axis
// (z): the largest extent of any granule beyond the bulk faces (top, bottom,
// curved side; bulk_end_face with `enough` granules within `band`), and the
// granules outside the largest cluster. A tower thrown up by a sudden release
// stands about its height above the top face.
struct Detachment {
  double largest_protrusion = 0;  // [m]
  long loose = 0;
};
Detachment compact_detachment(const Engine& e, long enough, double band);

}  // namespace greenbody::dem::stages
