// dem/io/vtk_output: the VTU/PVD files parse back (NumberOfPoints, array names,
// sizes, values bit for bit), an independent reader (Python's xml.etree + base64,
// no VTK code shared) accepts them, and bad input is refused before anything is written.
#include "dem/io/vtk_output.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <map>
#include <regex>
#include <sstream>

#include "common/errors.h"
#include "scratch_dir.h"

namespace greenbody::dem::vtk {
namespace {

using greenbody::testing::ScratchDirTest;

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<unsigned char> base64_decode(const std::string& text) {
  std::vector<unsigned char> out;
  unsigned value = 0;
  int bits = 0;
  for (const char c : text) {
    int d;
    if (c >= 'A' && c <= 'Z') d = c - 'A';
    else if (c >= 'a' && c <= 'z') d = c - 'a' + 26;
    else if (c >= '0' && c <= '9') d = c - '0' + 52;
    else if (c == '+') d = 62;
    else if (c == '/') d = 63;
    else continue;  // '=', whitespace
    value = (value << 6) | unsigned(d);
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<unsigned char>((value >> bits) & 0xFF));
    }
  }
  return out;
}

struct Array {
  std::string type;
  int components = 0;
  std::vector<unsigned char> bytes;  // without the UInt64 header
  template <class T>
  std::vector<T> as() const {
    std::vector<T> v(bytes.size() / sizeof(T));
    std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
    return v;
  }
};

// A deliberately small reader of what the writer promises: one Piece, inline
// base64 arrays with a UInt64 byte count; checks the count against the data.
struct Vtu {
  std::size_t points = 0, cells = 0;
  std::map<std::string, Array> arrays;  // keyed "Section/Name"
};

Vtu parse_vtu(const std::filesystem::path& p) {
  const std::string xml = read_text(p);
  Vtu v;
  std::smatch m;
  EXPECT_TRUE(std::regex_search(xml, m, std::regex(R"re(NumberOfPoints="(\d+)" NumberOfCells="(\d+)")re")));
  v.points = std::stoul(m[1]);
  v.cells = std::stoul(m[2]);
  const std::regex section_re(R"(<(PointData|CellData|Points|Cells)[ >])");
  const std::regex array_re(
      R"re(<DataArray type="(\w+)" Name="([^"]*)" NumberOfComponents="(\d+)" format="binary">\s*([A-Za-z0-9+/=]*)\s*</DataArray>)re");
  std::string section;
  for (auto it = xml.cbegin(); std::regex_search(it, xml.cend(), m, array_re); it = m.suffix().first) {
    // The section is the last opening tag before this array.
    const std::string before(xml.cbegin(), m[0].first);
    for (std::sregex_iterator s(before.begin(), before.end(), section_re), e; s != e; ++s) section = (*s)[1];
    Array a;
    a.type = m[1];
    a.components = std::stoi(m[3]);
    auto raw = base64_decode(m[4]);
    EXPECT_GE(raw.size(), 8u);
    std::uint64_t count;
    std::memcpy(&count, raw.data(), 8);
    EXPECT_EQ(count, raw.size() - 8) << m[2];
    a.bytes.assign(raw.begin() + 8, raw.end());
    v.arrays[section + "/" + std::string(m[2])] = a;
  }
  return v;
}

class VtkOutput : public ScratchDirTest {};

TEST_F(VtkOutput, ParticlesRoundTrip) {
  // Values with every mantissa bit used, negative, tiny: base64 must carry them exactly.
  const std::vector<Vec3> x = {{0.1, -0.2, 1.0 / 3.0}, {1e-300, 2.5e-5, -7.0}, {M_PI, M_E, 0.0}};
  const std::vector<double> r = {5e-5, 4.9e-5, 1.0 / 7.0};
  const PointField velocity{"velocity_m_per_s", 3, {1, 2, 3, 4, 5, 6, 7, 8, 9.125}};
  const PointField fractured{"fractured", 1, {0, 1, 0}};
  write_particles_vtu((dir_ / "p.vtu").string(), x, r, {velocity, fractured});

  const auto v = parse_vtu(dir_ / "p.vtu");
  EXPECT_EQ(v.points, 3u);
  EXPECT_EQ(v.cells, 3u);
  ASSERT_EQ(v.arrays.count("PointData/radius"), 1u);
  ASSERT_EQ(v.arrays.count("PointData/velocity_m_per_s"), 1u);
  ASSERT_EQ(v.arrays.count("PointData/fractured"), 1u);
  ASSERT_EQ(v.arrays.count("Points/Points"), 1u);
  EXPECT_EQ(v.arrays.at("PointData/radius").as<double>(), r);
  EXPECT_EQ(v.arrays.at("PointData/velocity_m_per_s").components, 3);
  EXPECT_EQ(v.arrays.at("PointData/velocity_m_per_s").as<double>(), velocity.values);
  EXPECT_EQ(v.arrays.at("PointData/fractured").as<double>(), fractured.values);
  const auto pts = v.arrays.at("Points/Points").as<double>();
  ASSERT_EQ(pts.size(), 9u);
  for (std::size_t i = 0; i < 3; ++i)
    for (int k = 0; k < 3; ++k) EXPECT_EQ(pts[3 * i + k], x[i][k]);
  EXPECT_EQ(v.arrays.at("Cells/types").as<std::uint8_t>(), std::vector<std::uint8_t>(3, 1));  // VTK_VERTEX
  EXPECT_EQ(v.arrays.at("Cells/offsets").as<std::int64_t>(), (std::vector<std::int64_t>{1, 2, 3}));
  EXPECT_EQ(v.arrays.at("Cells/connectivity").as<std::int64_t>(), (std::vector<std::int64_t>{0, 1, 2}));
}

TEST_F(VtkOutput, ContactsAreLinesWithCellData) {
  const std::vector<Vec3> a = {{0, 0, 0}, {1, 0, 0}}, b = {{0, 0, 1}, {1, 1, 0}};
  const PointField force{"normal_force_N", 1, {2.5, -0.5}};
  write_contacts_vtu((dir_ / "c.vtu").string(), a, b, {force});
  const auto v = parse_vtu(dir_ / "c.vtu");
  EXPECT_EQ(v.points, 4u);
  EXPECT_EQ(v.cells, 2u);
  EXPECT_EQ(v.arrays.at("CellData/normal_force_N").as<double>(), force.values);
  EXPECT_EQ(v.arrays.at("Cells/types").as<std::uint8_t>(), std::vector<std::uint8_t>(2, 3));  // VTK_LINE
  EXPECT_EQ(v.arrays.at("Cells/connectivity").as<std::int64_t>(), (std::vector<std::int64_t>{0, 1, 2, 3}));
  EXPECT_EQ(v.arrays.at("Cells/offsets").as<std::int64_t>(), (std::vector<std::int64_t>{2, 4}));
  const auto pts = v.arrays.at("Points/Points").as<double>();
  EXPECT_EQ(pts, (std::vector<double>{0, 0, 0, 0, 0, 1, 1, 0, 0, 1, 1, 0}));
}

TEST_F(VtkOutput, EmptySetsAreValidFiles) {
  write_particles_vtu((dir_ / "p.vtu").string(), {}, {}, {{"v", 3, {}}});
  write_contacts_vtu((dir_ / "c.vtu").string(), {}, {}, {});
  EXPECT_EQ(parse_vtu(dir_ / "p.vtu").points, 0u);
  EXPECT_EQ(parse_vtu(dir_ / "c.vtu").cells, 0u);
}

TEST_F(VtkOutput, BadSizesAreRefusedAndNothingIsWritten) {
  const auto p = (dir_ / "p.vtu").string();
  const std::vector<Vec3> x = {{0, 0, 0}, {1, 0, 0}};
  EXPECT_THROW(write_particles_vtu(p, x, {1.0}, {}), std::invalid_argument);
  EXPECT_THROW(write_particles_vtu(p, x, {1.0, 0.0}, {}), std::invalid_argument);
  EXPECT_THROW(write_particles_vtu(p, x, {1.0, 1.0}, {{"v", 3, {1, 2, 3}}}), std::invalid_argument);
  EXPECT_THROW(write_particles_vtu(p, x, {1.0, 1.0}, {{"v", 0, {}}}), std::invalid_argument);
  EXPECT_THROW(write_particles_vtu(p, x, {1.0, 1.0}, {{"radius", 1, {1, 2}}}), std::invalid_argument);
  EXPECT_THROW(write_particles_vtu(p, x, {1.0, 1.0}, {{"s", 1, {1, 2}}, {"s", 1, {1, 2}}}), std::invalid_argument);
  EXPECT_THROW(write_contacts_vtu(p, x, {{0, 0, 0}}, {}), std::invalid_argument);
  EXPECT_THROW(write_contacts_vtu(p, x, x, {{"f", 1, {1}}}), std::invalid_argument);
  try {
    write_particles_vtu(p, x, {1.0, 1.0}, {{"velocity", 3, {1, 2, 3}}});
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("'velocity' has 3 values, expected 2 x 3"), std::string::npos) << e.what();
  }
  EXPECT_FALSE(std::filesystem::exists(p));
}

TEST_F(VtkOutput, UnwritableFolderIsAnOutputError) {
  const auto p = (dir_ / "missing" / "p.vtu").string();
  EXPECT_THROW(write_particles_vtu(p, {{0, 0, 0}}, {1.0}, {}), io::OutputError);
  EXPECT_THROW(PvdSeries((dir_ / "missing" / "s.pvd").string()).write(), io::OutputError);
}

TEST_F(VtkOutput, PvdListsTheSeriesInOrder) {
  PvdSeries s((dir_ / "particles.pvd").string());
  s.add(0.0, "particles_000000.vtu");
  s.add(1.0 / 3.0, "vtu/particles_000001.vtu");
  s.write();
  const std::string xml = read_text(dir_ / "particles.pvd");
  EXPECT_NE(xml.find("type=\"Collection\""), std::string::npos);
  const auto first = xml.find("timestep=\"0\" group=\"\" part=\"0\" file=\"particles_000000.vtu\"");
  const auto second = xml.find("file=\"vtu/particles_000001.vtu\"");
  EXPECT_NE(first, std::string::npos);
  ASSERT_NE(second, std::string::npos);
  EXPECT_LT(first, second);
  EXPECT_NE(xml.find("timestep=\"0.33333333333333331\""), std::string::npos) << xml;  // round-trip precision
  EXPECT_THROW(s.add(std::nan(""), "x.vtu"), std::invalid_argument);
}

// An independent reader: Python's XML parser and base64/struct, checking the
// VTK XML rules a reader relies on (header byte counts, array lengths against
// NumberOfPoints/Cells, offsets and types consistent, the .pvd's files exist).
const char* python_reader = R"PY(
import base64, struct, sys, os, xml.etree.ElementTree as ET
def arrays(elem):
    out = {}
    for a in elem.iter('DataArray'):
        raw = base64.b64decode(''.join(a.text.split()))
        n, = struct.unpack('<Q', raw[:8]); assert n == len(raw) - 8, a.get('Name')
        fmt = {'Float64': 'd', 'Int64': 'q', 'UInt8': 'B'}[a.get('type')]
        out[a.get('Name')] = (int(a.get('NumberOfComponents')), struct.unpack('<%d%s' % (n // struct.calcsize(fmt), fmt), raw[8:]))
    return out
def check_vtu(path, want_points, want_cells, cell_type, names):
    root = ET.parse(path).getroot()
    assert root.get('type') == 'UnstructuredGrid' and root.get('header_type') == 'UInt64'
    piece = root.find('UnstructuredGrid/Piece')
    npts, ncells = int(piece.get('NumberOfPoints')), int(piece.get('NumberOfCells'))
    assert (npts, ncells) == (want_points, want_cells), (npts, ncells)
    pts = arrays(piece.find('Points'))['Points']; assert pts[0] == 3 and len(pts[1]) == 3 * npts
    cells = arrays(piece.find('Cells'))
    assert set(cells['types'][1]) == {cell_type}
    off = cells['offsets'][1]; assert len(off) == ncells and off[-1] == len(cells['connectivity'][1])
    assert max(cells['connectivity'][1]) == npts - 1
    for section, count in (('PointData', npts), ('CellData', ncells)):
        s = piece.find(section)
        if s is None: continue
        for name, (k, v) in arrays(s).items():
            assert len(v) == k * count, name
            names.discard(name)
    assert not names, names
d = sys.argv[1]
check_vtu(os.path.join(d, 'particles_0.vtu'), 4, 4, 1, {'radius', 'velocity'})
check_vtu(os.path.join(d, 'contacts_0.vtu'), 6, 3, 3, {'normal_force_N'})
root = ET.parse(os.path.join(d, 'series.pvd')).getroot()
files = [ds.get('file') for ds in root.iter('DataSet')]
assert files == ['particles_0.vtu', 'contacts_0.vtu'], files
for f in files: assert os.path.exists(os.path.join(d, f))
print('python reader: ok')
)PY";

TEST_F(VtkOutput, IndependentPythonReaderAcceptsTheFiles) {
  const char* python = "/usr/bin/python3";
  // A dependency (scripts/install-deps.sh installs it): missing fails, never skips.
  ASSERT_TRUE(std::filesystem::exists(python)) << "no " << python << ": run scripts/install-deps.sh";
  const std::vector<Vec3> x = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
  std::vector<double> vel(12);
  for (std::size_t i = 0; i < vel.size(); ++i) vel[i] = 0.5 * double(i);
  write_particles_vtu((dir_ / "particles_0.vtu").string(), x, {1, 2, 3, 4}, {{"velocity", 3, vel}});
  write_contacts_vtu((dir_ / "contacts_0.vtu").string(), {x[0], x[1], x[2]}, {x[1], x[2], x[3]},
                     {{"normal_force_N", 1, {1, 2, 3}}});
  PvdSeries s((dir_ / "series.pvd").string());
  s.add(0, "particles_0.vtu");
  s.add(1, "contacts_0.vtu");
  s.write();
  { std::ofstream((dir_ / "reader.py").string()) << python_reader; }
  const std::string cmd = std::string(python) + " " + (dir_ / "reader.py").string() + " " + dir_.string() + " > " +
                          (dir_ / "reader.log").string() + " 2>&1";
  EXPECT_EQ(std::system(cmd.c_str()), 0) << read_text(dir_ / "reader.log");
}

}  // namespace
}  // namespace greenbody::dem::vtk
