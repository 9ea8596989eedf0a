// The deployment table: round trip, checks, merge rules, and the migration of a version-1 store
// (a file written before the table existed, made with SQLite directly: old_store.hpp).
#include <gtest/gtest.h>

#include <random>
#include <string>
#include <vector>

#include "eqbench/store/store.hpp"
#include "input_error_of.hpp"
#include "old_store.hpp"
#include "store_records.hpp"

namespace eqbench::store {
namespace {

namespace fs = std::filesystem;
using testing::MakeTrial;
using testing::MakeWindows;

std::vector<DeploymentRecord> MakeDeployment(int count) {
  std::vector<DeploymentRecord> rows;
  for (int i = 0; i < count; ++i) {
    DeploymentRecord d{.unit = 1 + i / 100, .offset = 1000LL * (i % 100), .sigma_unc = 0.01 + 1e-4 * i, .draws = 32};
    if (i % 5 != 2) d.expected_improvement_percent = 10.0 - i / 3.0;  // every fifth: D_raw = 0
    if (i % 7 != 3) {                                                 // every seventh: no draw above the raw-area floor
      d.scored_draws = 32 - i % 4;
      d.cvar05_percent = 30.0 + i;
      d.cvar10_percent = 31.0 + i;
      d.worst_percent = 29.5 + i;
      d.mean_percent = 40.0 + i;
    }
    rows.push_back(d);
  }
  return rows;
}

class StoreDeploymentTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eqbench-store-deployment-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Path(const std::string& name) const { return dir_ / name; }

  void Write(const std::string& name, const std::vector<DeploymentRecord>& rows) {
    Store store = Store::Open(Path(name), OpenMode::kReadWrite);
    store.BeginRun(testing::kExperimentName, testing::kExperimentText);
    store.WriteTrial(MakeTrial(0), MakeWindows(0, 20), {}, rows);
    store.WriteTrial(MakeTrial(1), MakeWindows(1, 20), {});
  }

  fs::path dir_;
};

TEST_F(StoreDeploymentTest, RoundTripKeepsEveryFieldAndEmptyValues) {
  const std::vector<DeploymentRecord> rows = MakeDeployment(20);
  Write("results.db", rows);
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_EQ(store.Deployment(testing::RunIdOf(0)), rows);
  EXPECT_TRUE(store.Deployment(testing::RunIdOf(1)).empty());
  EXPECT_TRUE(store.Deployment("unknown").empty());
}

TEST_F(StoreDeploymentTest, RefusesInconsistentRowsNamingTheField) {
  Store store = Store::Open(Path("results.db"), OpenMode::kReadWrite);
  store.BeginRun(testing::kExperimentName, testing::kExperimentText);
  std::vector<DeploymentRecord> rows = MakeDeployment(2);
  rows[1].scored_draws = 33;
  try {
    store.WriteTrial(MakeTrial(0), MakeWindows(0, 2), {}, rows);
    FAIL() << "accepted scored_draws > draws";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("scored_draws 33 of draws 32"), std::string::npos) << e.what();
  }
  rows = MakeDeployment(2);
  rows[0].cvar10_percent.reset();  // the draw statistics are all set or all empty
  EXPECT_THROW(store.WriteTrial(MakeTrial(0), MakeWindows(0, 2), {}, rows), std::invalid_argument);
  EXPECT_TRUE(store.Trials().empty());  // all or nothing
}

TEST_F(StoreDeploymentTest, MergeCopiesRowsAndRefusesDifferentOnes) {
  const std::vector<DeploymentRecord> rows = MakeDeployment(20);
  Write("a.db", rows);
  Write("b.db", rows);
  std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  EXPECT_EQ(Store::Merge(shards, Path("merged.db")).duplicates, 2u);
  EXPECT_EQ(Store::Open(Path("merged.db"), OpenMode::kReadOnly).Deployment(testing::RunIdOf(0)), rows);

  std::vector<DeploymentRecord> other = rows;
  other[4].cvar05_percent = *other[4].cvar05_percent + 1e-9;
  Write("c.db", other);
  shards = {Path("a.db"), Path("c.db")};
  const std::string error = InputErrorOf([&] { Store::Merge(shards, Path("merged2.db")); });
  EXPECT_NE(error.find("deployment (unit 1, offset 4000) differs"), std::string::npos) << error;
  EXPECT_FALSE(fs::exists(Path("merged2.db")));
}

TEST_F(StoreDeploymentTest, AVersion1StoreIsReadAsItIsAndMigratedWhenWritten) {
  Write("results.db", {});
  testing::MakeOldStore(Path("results.db"), 1);
  {
    const Store old = Store::Open(Path("results.db"), OpenMode::kReadOnly);
    EXPECT_EQ(old.Trials().size(), 2u);
    EXPECT_TRUE(old.Deployment(testing::RunIdOf(0)).empty());
  }
  {
    Store migrated = Store::Open(Path("results.db"), OpenMode::kReadWrite);
    migrated.BeginRun(testing::kExperimentName, testing::kExperimentText);
    migrated.WriteTrial(MakeTrial(2), MakeWindows(2, 20), {}, MakeDeployment(20));
  }
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_EQ(store.Deployment(testing::RunIdOf(2)), MakeDeployment(20));
  EXPECT_EQ(store.Trials().size(), 3u);
}

}  // namespace
}  // namespace eqbench::store
