// The HDF5 RAII layer: handles close, data round-trip, failures name file and object.
#include "common/hdf5.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "common/errors.h"
#include "scratch_dir.h"

namespace fs = std::filesystem;
using namespace greenbody;

namespace {

class Hdf5Test : public greenbody::testing::ScratchDirTest {};

// Runs f, which must throw E; returns the message.
template <class E, class F>
std::string message_of(F&& f) {
  try {
    f();
  } catch (const E& e) {
    return e.what();
  }
  ADD_FAILURE() << "no exception of the expected type";
  return {};
}

bool contains(const std::string& text, const std::string& word) {
  return text.find(word) != std::string::npos;
}

TEST_F(Hdf5Test, HandleClosesOnDestructionAndTransfersOnMove) {
  const hid_t id = H5Screate(H5S_SCALAR);
  {
    h5::Handle a(id, H5Sclose);
    h5::Handle b = std::move(a);
    EXPECT_FALSE(a.valid());
    EXPECT_EQ(b.get(), id);
    EXPECT_GT(H5Iis_valid(id), 0);
    h5::Handle c;
    c = std::move(b);
    EXPECT_GT(H5Iis_valid(id), 0);
  }
  EXPECT_LE(H5Iis_valid(id), 0);
}

TEST_F(Hdf5Test, DatasetsAndAttributesRoundTrip) {
  const fs::path file = dir_ / "a.h5";
  const std::vector<double> matrix = {1.5, -2.0, 3.25, 1e-300, 0.1, 6.0};
  const std::vector<std::string> words = {"load", "", "réchauffé"};
  {
    h5::File f = h5::File::create(file);
    f.set_attribute("version", 3);
    const h5::Group g = f.create_group("g");
    g.set_attribute("scale", 2.5);
    g.set_attribute("name", std::string("granule"));
    g.create_dataset("matrix", matrix, {2, 3}).set_attribute("units", std::string("m"));
    g.create_dataset("ints", std::vector<int>{0, 1, 2, 3});
    g.create_dataset("words", words);
    g.create_dataset("empty", std::vector<double>{});
    g.create_group("sub");
  }
  const h5::File f = h5::File::open_read(file);
  EXPECT_EQ(f.attribute<int>("version"), 3);
  EXPECT_EQ(f.attribute<double>("version"), 3.0);  // integers read as doubles
  EXPECT_EQ(f.children(), (std::vector<std::string>{"g"}));
  const h5::Group g = f.open_group("g");
  EXPECT_EQ(g.path(), "/g");
  EXPECT_EQ(g.children(), (std::vector<std::string>{"empty", "ints", "matrix", "sub", "words"}));
  EXPECT_TRUE(g.exists("sub"));
  EXPECT_FALSE(g.exists("nope"));
  EXPECT_EQ(g.attribute<double>("scale"), 2.5);
  EXPECT_EQ(g.attribute<std::string>("name"), "granule");

  const h5::Dataset m = g.open_dataset("matrix");
  EXPECT_EQ(m.path(), "/g/matrix");
  EXPECT_EQ(m.shape(), (std::vector<hsize_t>{2, 3}));
  EXPECT_EQ(m.read<double>(), matrix);
  EXPECT_EQ(m.attribute<std::string>("units"), "m");
  EXPECT_EQ(g.open_dataset("ints").read<int>(), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_EQ(g.open_dataset("words").read<std::string>(), words);
  EXPECT_EQ(g.open_dataset("empty").shape(), (std::vector<hsize_t>{0}));
  EXPECT_TRUE(g.open_dataset("empty").read<double>().empty());
}

TEST_F(Hdf5Test, SetAttributeReplacesAndRemoveUnlinks) {
  const fs::path file = dir_ / "a.h5";
  {
    h5::File f = h5::File::create(file);
    f.set_attribute("x", 1);
    f.set_attribute("x", std::string("now a string"));
    f.create_dataset("d", std::vector<double>{1.0});
  }
  {
    h5::File f = h5::File::open_read_write(file);
    EXPECT_EQ(f.attribute<std::string>("x"), "now a string");
    f.remove("d");
    EXPECT_FALSE(f.exists("d"));
  }
}

// h5py and MATLAB write fixed-length strings; the readers must take them too.
TEST_F(Hdf5Test, ReadsFixedLengthStrings) {
  const fs::path file = dir_ / "fixed.h5";
  {
    const h5::File f = h5::File::create(file);
    const h5::Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(type.get(), 6);
    H5Tset_strpad(type.get(), H5T_STR_SPACEPAD);
    const hsize_t n = 2;
    const h5::Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    const h5::Handle dataset(H5Dcreate2(f.id(), "names", type.get(), space.get(), H5P_DEFAULT,
                                        H5P_DEFAULT, H5P_DEFAULT),
                             H5Dclose);
    ASSERT_GE(H5Dwrite(dataset.get(), type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, "E     nu    "), 0);
    H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
    const h5::Handle scalar(H5Screate(H5S_SCALAR), H5Sclose);
    const h5::Handle attribute(H5Acreate2(f.id(), "family", type.get(), scalar.get(), H5P_DEFAULT, H5P_DEFAULT),
                               H5Aclose);
    ASSERT_GE(H5Awrite(attribute.get(), type.get(), "hertz\0"), 0);
  }
  const h5::File f = h5::File::open_read(file);
  EXPECT_EQ(f.open_dataset("names").read<std::string>(), (std::vector<std::string>{"E", "nu"}));
  EXPECT_EQ(f.attribute<std::string>("family"), "hertz");
}

TEST_F(Hdf5Test, ReadFailuresAreInputErrorsNamingFileAndObject) {
  const fs::path file = dir_ / "a.h5";
  {
    h5::File f = h5::File::create(file);
    const h5::Group g = f.create_group("g");
    g.create_dataset("words", std::vector<std::string>{"a"});
    g.create_dataset("reals", std::vector<double>{1.5});
    g.set_attribute("pair", 1.0);
  }
  const h5::File f = h5::File::open_read(file);
  const h5::Group g = f.open_group("g");
  const std::string where = file.string() + ": /g/";

  EXPECT_EQ(message_of<io::InputError>([&] { g.open_dataset("x"); }), where + "x: missing dataset");
  EXPECT_EQ(message_of<io::InputError>([&] { g.open_group("x"); }), where + "x: missing group");
  EXPECT_EQ(message_of<io::InputError>([&] { g.open_group("words"); }),
            where + "words: is a dataset or named type, expected a group");
  EXPECT_EQ(message_of<io::InputError>([&] { f.open_dataset("g"); }),
            file.string() + ": /g: is a group, expected a dataset");
  EXPECT_EQ(message_of<io::InputError>([&] { g.open_dataset("words").read<double>(); }),
            where + "words: holds strings, expected numbers");
  EXPECT_EQ(message_of<io::InputError>([&] { g.open_dataset("reals").read<int>(); }),
            where + "reals: holds floating-point numbers, expected integers");
  EXPECT_EQ(message_of<io::InputError>([&] { g.attribute<double>("units"); }),
            file.string() + ": /g: attribute units: missing");
  EXPECT_EQ(message_of<io::InputError>([&] { g.attribute<std::string>("pair"); }),
            file.string() + ": /g: attribute pair: holds floating-point numbers, expected strings");
  EXPECT_TRUE(contains(message_of<io::InputError>([&] { g.set_attribute("y", 1); }), "attribute y: cannot create"));
}

TEST_F(Hdf5Test, OpenFailuresSayWhatIsWrongWithTheFile) {
  std::ofstream(dir_ / "text.h5") << "not hdf5\n";
  EXPECT_EQ(message_of<io::InputError>([&] { h5::File::open_read(dir_ / "text.h5"); }),
            (dir_ / "text.h5").string() + ": not an HDF5 file");
  EXPECT_EQ(message_of<io::InputError>([&] { h5::File::open_read(dir_ / "none.h5"); }),
            (dir_ / "none.h5").string() + ": no such file");
  EXPECT_EQ(message_of<io::InputError>([&] { h5::File::open_read(dir_, "label.h5"); }),
            "label.h5: is a directory, not an HDF5 file");
}

TEST_F(Hdf5Test, WriteFailuresAreOutputErrors) {
  const std::string create = message_of<io::OutputError>(
      [&] { h5::File::create(dir_ / "missing" / "a.h5", "out.h5"); });
  EXPECT_TRUE(contains(create, "out.h5: cannot create the file (HDF5: ")) << create;

  const h5::File f = h5::File::create(dir_ / "a.h5");
  f.create_dataset("d", std::vector<int>{1});
  const std::string twice = message_of<io::OutputError>([&] { f.create_dataset("d", std::vector<int>{1}); });
  EXPECT_TRUE(contains(twice, "a.h5: /d: cannot create dataset (HDF5: ")) << twice;
  EXPECT_TRUE(contains(message_of<io::OutputError>([&] { f.create_group("a/b"); }), "invalid name 'a/b'"));
  EXPECT_THROW(f.create_dataset("m", std::vector<double>(5), {2, 3}), std::invalid_argument);
}

TEST_F(Hdf5Test, HdfErrorStackIsNotPrintedToStderr) {
  const h5::File f = h5::File::create(dir_ / "a.h5");
  ::testing::internal::CaptureStderr();
  EXPECT_THROW(f.open_group("nope"), io::OutputError);
  EXPECT_THROW(f.create_dataset("d", std::vector<int>{1}).set_attribute("", 1), io::OutputError);
  EXPECT_THROW(h5::File::open_read(dir_ / "none.h5"), io::InputError);
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
}

TEST_F(Hdf5Test, CloseReportsObjectsLeftOpen) {
  h5::File f = h5::File::create(dir_ / "a.h5");
  {
    const h5::Group g = f.create_group("g");
    EXPECT_THROW(f.close(), std::logic_error);
  }
  f.close();
  EXPECT_FALSE(f.id() >= 0);
  EXPECT_GT(H5Fis_hdf5((dir_ / "a.h5").c_str()), 0);
}

}  // namespace
