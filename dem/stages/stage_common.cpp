#include "dem/stages/stage_common.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <functional>

#include "common/atomic_file.h"
#include "common/csv.h"
#include "common/errors.h"
#include "common/sha256.h"
#include "dem/io/vtk_output.h"
#include "dem/law/law_case.h"

namespace greenbody::dem::stages {

const char* const adaptive_team_doc =
    "with threads > 1: run on one thread while that is measured faster (a core busy with another process), "
    "probing the other size now and then (Engine, team_policy.h); the results are the same bits either way; "
    "false: always `threads`";

void add_team_summary(io::JsonObject& summary, const Engine& e) {
  summary.add("adaptive_team", e.settings().adaptive_team);
  const std::vector<long>& on_team = e.steps_on_team();
  for (std::size_t t = 1; t < on_team.size(); ++t)
    if (on_team[t] > 0) summary.add("team_steps_" + std::to_string(t) + (t == 1 ? "_thread" : "_threads"), on_team[t]);
  summary.add("team_probes", e.team_policy().probes()).add("team_switches", e.team_policy().switches());
}

void apply_local_damping(Particles& P, double alpha, double dt) {
  if (!(alpha > 0)) return;
  const auto damp = [&](double& v, double f, double inverse_inertia) {
    const double dv = alpha * std::abs(f) * inverse_inertia * dt;
    v = std::abs(v) <= dv ? 0.0 : v - std::copysign(dv, v);
  };
  for (std::size_t i = 0; i < P.size(); ++i)
    for (int k = 0; k < 3; ++k) {
      damp(P.velocity[i][k], P.force[i][k], P.inverse_mass[i]);
      damp(P.angular_velocity[i][k], P.torque[i][k], P.inverse_inertia[i]);
    }
}

void apply_viscous_damping(Particles& P, double rate, double dt) {
  if (!(rate > 0)) return;
  const double factor = std::exp(-rate * dt);
  for (std::size_t i = 0; i < P.size(); ++i) {
    P.velocity[i] *= factor;
    P.angular_velocity[i] *= factor;
  }
}

double step_work(const Engine& e, const Vec3& gravity) {
  const double dt = e.settings().time_step;
  const Particles& P = e.particles();
  double work = 0;
  for (const Wall& w : e.walls()) work -= dt * w.force.dot(w.velocity);
  for (std::size_t i = 0; i < P.size(); ++i) work += dt * P.mass[i] * gravity.dot(P.velocity[i]);
  return work;
}

void CurveTable::add(std::vector<double> values, const std::string& label) {
  values_.insert(values_.end(), values.begin(), values.end());
  labels_.push_back(label);
}

void CurveTable::write(const std::filesystem::path& path) const {
  std::vector<std::string> header = columns_;
  header.push_back("stage");
  io::CsvWriter csv(path, header);
  csv.comment(comment_);
  const std::size_t m = columns_.size();
  // CsvWriter takes a row as an initializer list: write the numbers through
  // one fixed-width row per column count used here.
  std::vector<double> row(m);
  for (std::size_t r = 0; r < labels_.size(); ++r) {
    // -0 (a wall at rest, a force of nothing times -1) is written as 0.
    for (std::size_t k = 0; k < m; ++k) row[k] = values_[r * m + k] == 0 ? 0.0 : values_[r * m + k];
    const double* v = row.data();
    const std::string& s = labels_[r];
    switch (m) {
      case 7: csv.row({v[0], v[1], v[2], v[3], v[4], v[5], v[6], s}); break;
      case 9: csv.row({v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8], s}); break;
      default: throw std::logic_error("CurveTable: no row writer for this column count");
    }
  }
  csv.commit();
}

void CurveTable::save(binary::Writer& out) const {
  out.put(values_);
  out.put(labels_);
}

void CurveTable::load(binary::Reader& in) {
  in.get(values_);
  in.get(labels_);
  if (values_.size() != labels_.size() * columns_.size()) in.fail("holds a curve of another shape");
}

namespace {
constexpr std::uint64_t checkpoint_magic = 0x6762646d636b7074ULL;  // "gbdmckpt"
// 2: compact's force-controlled unload/eject state; 3: the law file stamp
// (version 2 still reads: no stamp, nothing to check).
constexpr std::uint32_t checkpoint_version = 3;
constexpr std::uint32_t oldest_checkpoint_version = 2;
}  // namespace

std::filesystem::path law_file_path(const config::Case& c) {
  if (c.string("law.family") != "tabulated") return {};
  return config::resolve_relative_to(c.source(), c.string("law.file"));
}

LawFileStamp law_file_stamp(const config::Case& c) {
  const std::filesystem::path file = law_file_path(c);
  if (file.empty()) return {};
  return {file.string(), io::sha256_of_file(file)};
}

void write_checkpoint(const std::filesystem::path& path, const CheckpointHeader& header, const FieldVisitor& fields,
                      const CurveTable& table, const Engine& engine) {
  std::ostringstream buffer(std::ios::binary);
  binary::Writer out(buffer);
  out.put(checkpoint_magic);
  out.put(checkpoint_version);
  out.put(header.command);
  out.put(header.case_sha256);
  out.put(header.stage);
  out.put(header.specimen);
  out.put(header.law.path);
  out.put(header.law.sha256);
  std::ostringstream block(std::ios::binary);
  binary::Writer block_out(block);
  fields(&block_out, nullptr);
  out.put(block.str());
  table.save(out);
  engine.save_state(buffer);
  std::filesystem::create_directories(path.parent_path());
  io::write_file_atomically(path, buffer.str());
}

CheckpointHeader read_checkpoint(const std::filesystem::path& path, const CheckpointHeader& expected,
                                 const FieldVisitor& fields, CurveTable* table, Engine* engine) {
  std::ifstream file(path, std::ios::binary);
  if (!file)
    throw io::InputError(path.string() + ": cannot open the checkpoint (run the stages first, or drop --resume)");
  binary::Reader in(file, path.string());
  if (in.get<std::uint64_t>() != checkpoint_magic) in.fail("is not a greenbody-dem checkpoint");
  const auto version = in.get<std::uint32_t>();
  if (version < oldest_checkpoint_version || version > checkpoint_version)
    in.fail("has checkpoint version " + std::to_string(version) + "; this greenbody-dem reads versions " +
            std::to_string(oldest_checkpoint_version) + " to " + std::to_string(checkpoint_version) +
            " (rerun the stages that wrote it)");
  CheckpointHeader h;
  in.get(h.command);
  in.get(h.case_sha256);
  in.get(h.stage);
  in.get(h.specimen);
  if (version >= 3) {
    in.get(h.law.path);
    in.get(h.law.sha256);
  } else if (fields) {
    // Version 2 still serves as a crush's --from (its driver fields are
    // skipped), but its fields are not this version's.
    in.fail("is a version " + std::to_string(version) + " checkpoint of an older greenbody-dem: it cannot be "
            "resumed; run again without --resume");
  }
  if (!expected.command.empty() && h.command != expected.command)
    throw io::InputError(path.string() + ": is a checkpoint of 'greenbody-dem " + h.command + "', not of '" +
                         expected.command + "'");
  if (!expected.case_sha256.empty() && h.case_sha256 != expected.case_sha256)
    throw io::InputError(path.string() + ": was written for another case (sha256 " + h.case_sha256 +
                         ", this case " + expected.case_sha256 +
                         "); resume with the case of that run (its effective_case.toml)");
  if (!expected.law.sha256.empty() && !h.law.sha256.empty() && h.law.sha256 != expected.law.sha256)
    throw io::InputError(path.string() + ": was made with the law file '" + h.law.path + "' (sha256 " +
                         h.law.sha256 + "), but the law file of its case, '" + expected.law.path +
                         "', now has sha256 " + expected.law.sha256 +
                         ": the contact law changed since this state was made, and its contact histories (h_max, "
                         "bonds) belong to the old law. Put back the law file it was made with, or run greenbody-dem "
                         "compact again with the new law");
  std::string block;
  in.get(block);
  if (fields) {
    std::istringstream block_in(block, std::ios::binary);
    binary::Reader block_reader(block_in, path.string());
    fields(nullptr, &block_reader);
  }
  if (table) table->load(in);
  else {
    std::vector<double> v;
    std::vector<std::string> l;
    in.get(v);
    in.get(l);
  }
  if (engine) engine->restore_state(file, path.string());
  return h;
}

void VtuSeries::write(const Engine& engine, const std::string& stage) {
  const Particles& P = engine.particles();
  const std::size_t n = P.size();
  std::vector<Eigen::Matrix3d> stress;
  engine.love_weber_stress(stress);
  vtk::PointField velocity{"velocity_m_per_s", 3, {}}, sigma{"love_weber_stress_Pa", 9, {}},
      fractured{"fractured", 1, {}};
  for (std::size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) velocity.values.push_back(P.velocity[i][k]);
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) sigma.values.push_back(stress[i](a, b));
    fractured.values.push_back(engine.fractured(i) ? 1.0 : 0.0);
  }
  std::vector<Vec3> from, to;
  vtk::PointField force{"force_N", 1, {}}, bond{"bond_intact", 1, {}};
  const ContactLists& L = engine.lists();
  for (std::size_t i = 0; i < n; ++i)
    for (auto k = L.pair_begin(i); k < L.pair_end(i); ++k) {
      const std::size_t j = L.partner(k);
      const Vec3 f = engine.pair_force(i, j);
      if (f.squaredNorm() == 0) continue;
      from.push_back(P.position[i]);
      to.push_back(P.position[j]);
      force.values.push_back(f.norm());
      bond.values.push_back(L.pair_history(k).bond == BondState::intact ? 1.0 : 0.0);
    }
  const std::string name = stage + "_" + std::to_string(engine.steps_done());
  std::filesystem::create_directories(dir_ / "vtu");
  vtk::write_particles_vtu((dir_ / "vtu" / ("particles_" + name + ".vtu")).string(), P.position, P.radius,
                           {velocity, sigma, fractured});
  vtk::write_contacts_vtu((dir_ / "vtu" / ("contacts_" + name + ".vtu")).string(), from, to, {force, bond});
  times_.push_back(engine.time());
  names_.push_back(name);
  vtk::PvdSeries particles((dir_ / "particles.pvd").string()), contacts((dir_ / "contacts.pvd").string());
  for (std::size_t e = 0; e < names_.size(); ++e) {
    particles.add(times_[e], "vtu/particles_" + names_[e] + ".vtu");
    contacts.add(times_[e], "vtu/contacts_" + names_[e] + ".vtu");
  }
  particles.write();
  contacts.write();
}

void VtuSeries::save(binary::Writer& out) const {
  out.put(times_);
  out.put(names_);
}

void VtuSeries::load(binary::Reader& in) {
  in.get(times_);
  in.get(names_);
  if (times_.size() != names_.size()) in.fail("holds an inconsistent VTU series");
}

PublishedOutputs::PublishedOutputs(const io::OutputDir& out, const std::vector<std::string>& names) {
  for (const std::string& name : names) {
    Earlier e;
    e.path = out.path_of(name);
    std::ifstream in(e.path, std::ios::binary);
    if (in) {
      e.existed = true;
      std::ostringstream text;
      text << in.rdbuf();
      e.contents = text.str();
    }
    files_.push_back(std::move(e));
  }
}

PublishedOutputs::~PublishedOutputs() {
  if (keep_) return;
  for (const Earlier& e : files_) {
    // Best effort (the run is failing already; a full disk may refuse the
    // rewrite, and then the atomic writer leaves the file as it was).
    try {
      if (e.existed) io::write_file_atomically(e.path, e.contents);
      else {
        std::error_code ignored;
        std::filesystem::remove(e.path, ignored);
      }
    } catch (...) {
    }
  }
}

io::InputError time_step_error(const config::Case& c, const std::string& command_line, const std::string& message) {
  const std::string key = "run.time_step_s";
  if (!(c.real(key) > 0))
    return case_error(c, key, "is 0: the automatic step (run.rayleigh_fraction x T_R, at most half the oscillator "
                              "bound at run.stiffness_approach_over_radius; run.mass_scaling raises both) failed: " +
                                  message);
  // Given on the command line: --set applies after the file, so it is the origin.
  const std::size_t at = command_line.find(key + "=");
  if (command_line.find("--set") != std::string::npos && at != std::string::npos) {
    std::string argument = command_line.substr(at, command_line.find_first_of(" '\"", at) - at);
    return io::InputError("command line: the --set argument '" + argument + "': " + message);
  }
  return case_error(c, key, message);
}

double eta_seconds(double elapsed, long step, long expected) {
  return step > 0 && expected > step ? elapsed * double(expected - step) / double(step) : 0.0;
}

double largest_speed(const Particles& P) {
  double v2 = 0;
  for (std::size_t i = 0; i < P.size(); ++i) v2 = std::max(v2, P.velocity[i].squaredNorm());
  return std::sqrt(v2);
}

std::vector<char> largest_cluster(const Engine& e) {
  const Particles& P = e.particles();
  const ContactLists& L = e.lists();
  const std::size_t n = P.size();
  std::vector<std::size_t> parent(n);
  for (std::size_t i = 0; i < n; ++i) parent[i] = i;
  const auto root = [&](std::size_t i) {
    while (parent[i] != i) i = parent[i] = parent[parent[i]];
    return i;
  };
  for (std::size_t i = 0; i < n; ++i)
    for (auto k = L.pair_begin(i); k < L.pair_end(i); ++k) {
      const std::size_t j = L.partner(k);
      const double reach = P.radius[i] + P.radius[j];
      const bool touching = (P.position[i] - P.position[j]).squaredNorm() < reach * reach;
      if (touching || L.pair_history(k).bond == BondState::intact) parent[root(i)] = root(j);
    }
  std::vector<long> size(n, 0);
  for (std::size_t i = 0; i < n; ++i) ++size[root(i)];
  const std::size_t biggest = static_cast<std::size_t>(std::max_element(size.begin(), size.end()) - size.begin());
  std::vector<char> keep(n);
  for (std::size_t i = 0; i < n; ++i) keep[i] = root(i) == biggest;
  return keep;
}

BulkFace bulk_end_face(std::vector<double> extent, long enough, double band) {
  std::sort(extent.begin(), extent.end(), std::greater<>());
  const std::size_t m = static_cast<std::size_t>(std::max(1L, enough));
  for (std::size_t i = 0; i + m <= extent.size(); ++i)
    if (extent[i] - extent[i + m - 1] <= band) return {extent[i], static_cast<long>(i)};
  return {extent.front(), 0};  // too few granules for `enough`: the outermost one
}

Detachment compact_detachment(const Engine& e, long enough, double band) {
  const Particles& P = e.particles();
  Detachment d;
  if (P.size() == 0) return d;
  std::vector<double> top(P.size()), bottom(P.size()), side(P.size());
  for (std::size_t i = 0; i < P.size(); ++i) {
    top[i] = P.position[i].z() + P.radius[i];
    bottom[i] = -(P.position[i].z() - P.radius[i]);
    side[i] = std::hypot(P.position[i].x(), P.position[i].y()) + P.radius[i];
  }
  for (const std::vector<double>* extent : {&top, &bottom, &side}) {
    const double face = bulk_end_face(*extent, enough, band).position;
    for (const double x : *extent) d.largest_protrusion = std::max(d.largest_protrusion, x - face);
  }
  const std::vector<char> keep = largest_cluster(e);
  d.loose = static_cast<long>(std::count(keep.begin(), keep.end(), 0));
  return d;
}

}  // namespace greenbody::dem::stages
