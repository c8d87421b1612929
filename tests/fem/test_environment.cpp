// MPI/PETSc initialisation for the fem test executable (PETSc matrices need
// PetscInitialize). Registered before main() runs; torn down after all tests.
#include <deal.II/base/mpi.h>
#include <gtest/gtest.h>

#include <memory>

namespace {
class MpiEnvironment : public ::testing::Environment {
 public:
  void SetUp() override {
    static int argc = 1;
    static char name[] = "tests_fem";
    static char* argv_storage[] = {name, nullptr};
    static char** argv = argv_storage;
    mpi_ = std::make_unique<dealii::Utilities::MPI::MPI_InitFinalize>(argc, argv, 1);
  }
  void TearDown() override { mpi_.reset(); }

 private:
  std::unique_ptr<dealii::Utilities::MPI::MPI_InitFinalize> mpi_;
};
[[maybe_unused]] ::testing::Environment* const env =
    ::testing::AddGlobalTestEnvironment(new MpiEnvironment);
}  // namespace
