// Outputs are complete or absent: a failed or abandoned write never leaves a
// half-written target (or a stray temporary), and every failure is an
// OutputError naming the path and the OS reason. The tests run as root, so
// permission bits would not make a write fail; the failures are forced with
// paths the kernel refuses to anyone: below a regular file, in /proc, onto a
// directory.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <regex>
#include <sstream>
#include <string>

#include "common/atomic_file.h"
#include "common/case_file.h"
#include "common/errors.h"
#include "common/version.h"

namespace greenbody::io {
namespace {

namespace fs = std::filesystem;

#define EXPECT_HAS(text, part) EXPECT_NE(std::string(text).find(part), std::string::npos) << "missing: " << (part) << "\nin: " << (text)

std::string read(const fs::path& file) {
  std::ifstream in(file);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

std::size_t entries(const fs::path& dir) {
  return static_cast<std::size_t>(std::distance(fs::directory_iterator(dir), fs::directory_iterator()));
}

template <class F>
std::string output_error_of(F&& f) {
  try {
    f();
  } catch (const OutputError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no OutputError";
  return "";
}

class AtomicFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("greenbody-test-atomic-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(AtomicFileTest, WritesAndReplaces) {
  const fs::path file = dir_ / "summary.json";
  write_file_atomically(file, "first");
  EXPECT_EQ(read(file), "first");
  write_file_atomically(file, std::string(200000, 'x'));  // larger than the write buffer
  EXPECT_EQ(read(file), std::string(200000, 'x'));
  EXPECT_EQ(entries(dir_), 1u) << "temporary file left";
}

TEST_F(AtomicFileTest, TargetAppearsOnlyOnCommit) {
  const fs::path file = dir_ / "curve.csv";
  write_file_atomically(file, "old\n");
  {
    AtomicFile f(file);
    f.stream() << "new, half written";
    EXPECT_EQ(read(file), "old\n");
    EXPECT_EQ(entries(dir_), 2u);  // the target and the temporary beside it
  }  // destroyed without commit(), as when an exception unwinds
  EXPECT_EQ(read(file), "old\n");
  EXPECT_EQ(entries(dir_), 1u);

  AtomicFile f(file);
  f.stream() << "new\n";
  f.commit();
  EXPECT_EQ(read(file), "new\n");
  EXPECT_THROW(f.commit(), std::logic_error);
  EXPECT_THROW(f.stream(), std::logic_error);
}

TEST_F(AtomicFileTest, FailuresNameThePathAndTheReason) {
  write_file_atomically(dir_ / "plain_file", "x");
  const fs::path under_file = dir_ / "plain_file" / "curve.csv";
  EXPECT_HAS(output_error_of([&] { write_file_atomically(under_file, "data"); }),
             "cannot write '" + under_file.string() + "': cannot create a file beside it: Not a directory.");

  const fs::path missing_dir = dir_ / "no_such_dir" / "curve.csv";
  EXPECT_HAS(output_error_of([&] { write_file_atomically(missing_dir, "data"); }),
             "cannot write '" + missing_dir.string() + "': cannot create a file beside it: No such file or directory. "
             "Check that the directory exists, is writable and has free space (or choose another --out).");

  EXPECT_HAS(output_error_of([&] { write_file_atomically("/proc/greenbody_curve.csv", "data"); }),
             "cannot write '/proc/greenbody_curve.csv'");
}

TEST_F(AtomicFileTest, FailedRenameLeavesNoTemporary) {
  // The write succeeds, the rename onto a non-empty directory cannot.
  const fs::path target = dir_ / "curve.csv";
  fs::create_directories(target / "inside");
  EXPECT_HAS(output_error_of([&] { write_file_atomically(target, "data"); }),
             "cannot write '" + target.string() + "': cannot rename the finished file onto it: Is a directory.");
  EXPECT_EQ(entries(dir_), 1u);
  EXPECT_TRUE(fs::is_directory(target));
}

TEST_F(AtomicFileTest, OutputDirIsCreatedAndChecked) {
  const OutputDir out(dir_ / "runs" / "a");
  EXPECT_TRUE(fs::is_directory(dir_ / "runs" / "a"));
  EXPECT_TRUE(fs::is_empty(out.dir())) << "probe file left";
  out.write("summary.json", "{}");
  EXPECT_EQ(read(out.path_of("summary.json")), "{}");
  OutputDir again(dir_ / "runs" / "a");  // an existing directory is fine
}

TEST_F(AtomicFileTest, UnwritableOutputDirIsAnOutputError) {
  write_file_atomically(dir_ / "plain_file", "x");
  const std::string below_file = (dir_ / "plain_file" / "out").string();
  EXPECT_HAS(output_error_of([&] { OutputDir{below_file}; }),
             "output directory '" + below_file + "': cannot create it: Not a directory. Choose another --out directory.");
  EXPECT_HAS(output_error_of([&] { OutputDir{dir_ / "plain_file"}; }),
             "output directory '" + (dir_ / "plain_file").string() + "': ");
  EXPECT_HAS(output_error_of([&] { OutputDir{"/proc/greenbody-out"}; }), "output directory '/proc/greenbody-out': cannot create it:");
  EXPECT_HAS(output_error_of([&] { OutputDir{"/proc"}; }), "output directory '/proc': cannot write in it: ");
}

TEST_F(AtomicFileTest, EffectiveCaseHasProvenanceAndLoadsBack) {
  config::Schema schema("greenbody-test");
  schema.table("loading", "Load program").real("h_max_over_R", 0.3, "", "h_max/R", config::Range::between(0, 0.5));
  const config::Case effective = config::from_string(schema, "[loading]\nh_max_over_R = 0.25\n", "case.toml");
  const OutputDir out(dir_);
  out.write_effective_case(effective, "greenbody-test case.toml --out 'my dir'");

  const std::string text = read(out.path_of(effective_case_file));
  EXPECT_HAS(text, std::string("# tool:        greenbody-test ") + greenbody::version + " (git " + greenbody::git_revision + ")\n");
  EXPECT_HAS(text, "# command:     greenbody-test case.toml --out 'my dir'\n");
  EXPECT_HAS(text, "# case_file:   case.toml\n");
  EXPECT_HAS(text, "# case_sha256: " + effective.sha256());
  EXPECT_TRUE(std::regex_search(text, std::regex("# created_utc: \\d{4}-\\d\\d-\\d\\dT\\d\\d:\\d\\d:\\d\\dZ\n")));

  const config::Case back = config::load(schema, out.path_of(effective_case_file));
  EXPECT_EQ(back.real("loading.h_max_over_R"), 0.25);
  EXPECT_EQ(back.sha256(), effective.sha256());
}

TEST(UtcTimestamp, IsIso8601) {
  EXPECT_TRUE(std::regex_match(utc_timestamp(), std::regex("\\d{4}-\\d\\d-\\d\\dT\\d\\d:\\d\\d:\\d\\dZ")));
}

}  // namespace
}  // namespace greenbody::io
