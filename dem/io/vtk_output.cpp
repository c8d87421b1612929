#include "dem/io/vtk_output.h"

#include <cmath>
#include <cstdint>
#include <cstring>
#include <iomanip>
#include <limits>
#include <ostream>
#include <sstream>
#include <stdexcept>

#include "common/atomic_file.h"

namespace greenbody::dem::vtk {
namespace {

// RFC 4648 base64 of the bytes [p, p + n).
class Base64Writer {
 public:
  explicit Base64Writer(std::ostream& out) : out_(out) {}
  void put(const void* data, std::size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < n; ++i) {
      pending_[count_++] = p[i];
      if (count_ == 3) flush_group();
    }
  }
  void finish() {
    if (count_ == 0) return;
    const std::size_t used = count_;
    while (count_ < 3) pending_[count_++] = 0;
    char group[4];
    encode(group);
    for (std::size_t i = used + 1; i < 4; ++i) group[i] = '=';
    out_.write(group, 4);
    count_ = 0;
  }

 private:
  void encode(char* group) const {
    static constexpr char alphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    const unsigned v = (unsigned(pending_[0]) << 16) | (unsigned(pending_[1]) << 8) | unsigned(pending_[2]);
    group[0] = alphabet[(v >> 18) & 63];
    group[1] = alphabet[(v >> 12) & 63];
    group[2] = alphabet[(v >> 6) & 63];
    group[3] = alphabet[v & 63];
  }
  void flush_group() {
    char group[4];
    encode(group);
    out_.write(group, 4);
    count_ = 0;
  }
  std::ostream& out_;
  unsigned char pending_[3] = {0, 0, 0};
  std::size_t count_ = 0;
};

bool little_endian() {
  const std::uint16_t one = 1;
  unsigned char first;
  std::memcpy(&first, &one, 1);
  return first == 1;
}

std::string xml_escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&apos;"; break;
      default: out += c;
    }
  }
  return out;
}

template <class T>
const char* vtk_type_name();
template <>
const char* vtk_type_name<double>() { return "Float64"; }
template <>
const char* vtk_type_name<std::int64_t>() { return "Int64"; }
template <>
const char* vtk_type_name<std::uint8_t>() { return "UInt8"; }

// <DataArray> inline binary: base64 of the UInt64 byte count followed by the
// data, encoded as one stream (as VTK's own vtkXMLWriter does for uncompressed data).
template <class T>
void write_array(std::ostream& out, const std::string& name, int components, const T* data, std::size_t count) {
  out << "        <DataArray type=\"" << vtk_type_name<T>() << "\"";
  if (!name.empty()) out << " Name=\"" << xml_escaped(name) << "\"";
  out << " NumberOfComponents=\"" << components << "\" format=\"binary\">\n          ";
  Base64Writer b64(out);
  const std::uint64_t bytes = count * sizeof(T);
  b64.put(&bytes, sizeof bytes);
  if (count > 0) b64.put(data, bytes);
  b64.finish();
  out << "\n        </DataArray>\n";
}

void check_field(const PointField& f, std::size_t n, const std::string& where) {
  if (f.name.empty()) throw std::invalid_argument(where + ": a field has an empty name");
  if (f.components < 1) {
    throw std::invalid_argument(where + ": field '" + f.name + "' has " + std::to_string(f.components) +
                                " components (need >= 1)");
  }
  const std::size_t want = n * static_cast<std::size_t>(f.components);
  if (f.values.size() != want) {
    throw std::invalid_argument(where + ": field '" + f.name + "' has " + std::to_string(f.values.size()) +
                                " values, expected " + std::to_string(n) + " x " + std::to_string(f.components) +
                                " = " + std::to_string(want));
  }
}

void check_fields(const std::vector<PointField>& fields, std::size_t n, const std::string& where,
                  const std::vector<std::string>& reserved) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    check_field(fields[i], n, where);
    for (const auto& r : reserved) {
      if (fields[i].name == r) throw std::invalid_argument(where + ": field name '" + r + "' is reserved");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (fields[j].name == fields[i].name) {
        throw std::invalid_argument(where + ": two fields are named '" + fields[i].name + "'");
      }
    }
  }
}

void write_header(std::ostream& out, std::size_t points, std::size_t cells) {
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n"
         "  <UnstructuredGrid>\n"
      << "    <Piece NumberOfPoints=\"" << points << "\" NumberOfCells=\"" << cells << "\">\n";
}

void write_points(std::ostream& out, const std::vector<double>& xyz) {
  out << "      <Points>\n";
  write_array(out, "Points", 3, xyz.data(), xyz.size());
  out << "      </Points>\n";
}

// Cells of `nodes_per_cell` consecutive points each, all of one VTK cell type.
void write_cells(std::ostream& out, std::size_t cells, int nodes_per_cell, std::uint8_t vtk_cell_type) {
  std::vector<std::int64_t> connectivity(cells * static_cast<std::size_t>(nodes_per_cell));
  for (std::size_t i = 0; i < connectivity.size(); ++i) connectivity[i] = static_cast<std::int64_t>(i);
  std::vector<std::int64_t> offsets(cells);
  for (std::size_t i = 0; i < cells; ++i) offsets[i] = static_cast<std::int64_t>((i + 1) * nodes_per_cell);
  const std::vector<std::uint8_t> types(cells, vtk_cell_type);
  out << "      <Cells>\n";
  write_array(out, "connectivity", 1, connectivity.data(), connectivity.size());
  write_array(out, "offsets", 1, offsets.data(), offsets.size());
  write_array(out, "types", 1, types.data(), types.size());
  out << "      </Cells>\n";
}

void write_fields(std::ostream& out, const char* section, const std::vector<PointField>& fields,
                  const PointField* first = nullptr) {
  out << "      <" << section;
  if (first) out << " Scalars=\"" << xml_escaped(first->name) << "\"";
  out << ">\n";
  if (first) write_array(out, first->name, first->components, first->values.data(), first->values.size());
  for (const auto& f : fields) write_array(out, f.name, f.components, f.values.data(), f.values.size());
  out << "      </" << section << ">\n";
}

void write_footer(std::ostream& out) { out << "    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n"; }

void flatten(const std::vector<Vec3>& v, std::vector<double>& xyz) {
  for (const auto& p : v) xyz.insert(xyz.end(), {p.x(), p.y(), p.z()});
}

// VTK_VERTEX = 1, VTK_LINE = 3 (vtkCellType.h).
constexpr std::uint8_t vtk_vertex = 1;
constexpr std::uint8_t vtk_line = 3;

void require_little_endian(const std::string& where) {
  // The files declare LittleEndian; every platform greenbody builds on is.
  if (!little_endian()) throw std::logic_error(where + ": the VTU writer supports little-endian hosts only");
}

}  // namespace

void write_particles_vtu(const std::string& path, const std::vector<Vec3>& positions,
                         const std::vector<double>& radii, const std::vector<PointField>& fields) {
  const std::string where = "VTU '" + path + "'";
  require_little_endian(where);
  const std::size_t n = positions.size();
  if (radii.size() != n) {
    throw std::invalid_argument(where + ": " + std::to_string(radii.size()) + " radii for " + std::to_string(n) +
                                " positions");
  }
  for (std::size_t i = 0; i < n; ++i) {
    if (!(std::isfinite(radii[i]) && radii[i] > 0)) {
      throw std::invalid_argument(where + ": particle " + std::to_string(i) + " has radius " +
                                  std::to_string(radii[i]) + " (need a finite radius > 0)");
    }
  }
  check_fields(fields, n, where, {"radius"});

  std::vector<double> xyz;
  xyz.reserve(3 * n);
  flatten(positions, xyz);
  const PointField radius{"radius", 1, radii};

  io::AtomicFile file(path);
  auto& out = file.stream();
  write_header(out, n, n);
  write_fields(out, "PointData", fields, &radius);
  write_points(out, xyz);
  write_cells(out, n, 1, vtk_vertex);
  write_footer(out);
  file.commit();
}

void write_contacts_vtu(const std::string& path, const std::vector<Vec3>& from, const std::vector<Vec3>& to,
                        const std::vector<PointField>& cell_fields) {
  const std::string where = "VTU '" + path + "'";
  require_little_endian(where);
  const std::size_t n = from.size();
  if (to.size() != n) {
    throw std::invalid_argument(where + ": " + std::to_string(from.size()) + " start points and " +
                                std::to_string(to.size()) + " end points");
  }
  check_fields(cell_fields, n, where, {});

  // Point 2i is from[i], 2i + 1 is to[i]: the line cells are then consecutive pairs.
  std::vector<double> xyz;
  xyz.reserve(6 * n);
  for (std::size_t i = 0; i < n; ++i) {
    xyz.insert(xyz.end(), {from[i].x(), from[i].y(), from[i].z(), to[i].x(), to[i].y(), to[i].z()});
  }

  io::AtomicFile file(path);
  auto& out = file.stream();
  write_header(out, 2 * n, n);
  write_fields(out, "CellData", cell_fields);
  write_points(out, xyz);
  write_cells(out, n, 2, vtk_line);
  write_footer(out);
  file.commit();
}

PvdSeries::PvdSeries(std::string pvd_path) : pvd_path_(std::move(pvd_path)) {}

void PvdSeries::add(double time, const std::string& relative_file) {
  if (!std::isfinite(time)) {
    throw std::invalid_argument("PVD '" + pvd_path_ + "': time " + std::to_string(time) + " is not finite");
  }
  if (relative_file.empty()) throw std::invalid_argument("PVD '" + pvd_path_ + "': empty file name");
  entries_.push_back({time, relative_file});
}

void PvdSeries::write() const {
  std::ostringstream out;
  // Times with round-trip precision: ParaView sorts and matches frames by them.
  out << std::setprecision(std::numeric_limits<double>::max_digits10);
  out << "<?xml version=\"1.0\"?>\n"
         "<VTKFile type=\"Collection\" version=\"1.0\" byte_order=\"LittleEndian\">\n"
         "  <Collection>\n";
  for (const auto& e : entries_) {
    out << "    <DataSet timestep=\"" << e.time << "\" group=\"\" part=\"0\" file=\"" << xml_escaped(e.file)
        << "\"/>\n";
  }
  out << "  </Collection>\n</VTKFile>\n";
  io::write_file_atomically(pvd_path_, out.str());
}

}  // namespace greenbody::dem::vtk
