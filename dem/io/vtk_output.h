#pragma once
// Per-particle and per-contact output for ParaView: VTK XML UnstructuredGrid
// (.vtu) files and a .pvd collection that strings them into a time series.
//
// Format: VTK "File Formats" (Kitware, VTK 9 User's Guide, XML formats):
// UnstructuredGrid, byte_order LittleEndian, header_type UInt64, every
// DataArray inline base64 ("binary") of [UInt64 byte count][data]. Particles
// are VTK_VERTEX cells with a "radius" point array (ParaView: Glyph filter,
// Sphere, Scale Array = radius, Scale Factor = 2 for the diameter); contacts are
// one VTK_LINE per contact between its two points (force chains: colour or tube
// by a cell field). Every file is written atomically (common/atomic_file.h):
// a killed run leaves the previous file or none, never a truncated one.
#include <string>
#include <vector>

#include "dem/law/contact.h"  // Vec3

namespace greenbody::dem::vtk {

// A named array of n tuples of `components` doubles (1: scalar, 3: vector,
// 9: tensor, row-major), values.size() == n * components.
struct PointField {
  std::string name;
  int components = 1;
  std::vector<double> values;
};

// One VTK_VERTEX per particle, point arrays "radius" [m] and `fields`.
// Throws std::invalid_argument on inconsistent sizes, io::OutputError when the
// file cannot be written.
void write_particles_vtu(const std::string& path, const std::vector<Vec3>& positions,
                         const std::vector<double>& radii, const std::vector<PointField>& fields);

// One VTK_LINE per contact, from[i] -> to[i] (e.g. the two particle centres,
// or a particle centre and its contact point on a wall); `cell_fields` hold one
// tuple per contact (normal force, bond state, ...).
void write_contacts_vtu(const std::string& path, const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                        const std::vector<PointField>& cell_fields);

// particles.pvd: the time series of .vtu files ParaView opens as one dataset.
// Files are referenced relative to the .pvd's folder. write() rewrites the
// whole collection atomically, so calling it after every add() keeps a valid
// series on disk while a run is going.
class PvdSeries {
 public:
  explicit PvdSeries(std::string pvd_path);
  void add(double time, const std::string& relative_file);
  void write() const;

 private:
  struct Entry {
    double time;
    std::string file;
  };
  std::string pvd_path_;
  std::vector<Entry> entries_;
};

}  // namespace greenbody::dem::vtk
