// Schema versions 3 to 5: the code identity (with the option files) and training windows of a
// trial, the experiment texts of a store, restarting a finished trial, every window's best-so-far
// trace, and the migration of version-1 to -4 files (made with SQLite directly, old_store.hpp).
#include <gtest/gtest.h>

#include <map>
#include <random>
#include <string>
#include <vector>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/store/store.hpp"
#include "old_store.hpp"
#include "store_records.hpp"

namespace eqbench::store {
namespace {

namespace fs = std::filesystem;
using testing::MakeTrial;
using testing::MakeWindows;
using testing::RunIdOf;

CodeIdentity CodeOf(int build) {
  return {.plugin_version = "1.2.0",
          .plugin_sha256 = std::string(64, static_cast<char>('a' + build)),
          .eqbench_sha256 = std::string(64, static_cast<char>('0' + build)),
          .eqbench_revision = "e1f9c5f-dirty",
          .latent_backend_sha256 = build % 2 == 0 ? "" : std::string(64, 'f'),
          .option_files_sha256 = build % 2 == 0 ? std::map<std::string, std::string>{}
                                                : std::map<std::string, std::string>{{"script", std::string(64, 'c')},
                                                                                     {"table", std::string(64, 'd')}}};
}

// Trial k as computed by `build`, at a fixed time (MakeTrial's is now): equal records compare equal.
TrialRecord TrialWithCode(int k, int build) {
  TrialRecord trial = MakeTrial(k);
  trial.started_at = Timestamp(std::chrono::milliseconds(1'700'000'000'000 + k));
  trial.finished_at = trial.started_at + std::chrono::milliseconds(1500);
  trial.code = CodeOf(build);
  trial.training_windows = 40 + k;
  return trial;
}

class StoreSchemaTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eqbench-store-schema-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path Path(const std::string& name) const { return dir_ / name; }

  Store Written(const std::string& name, std::initializer_list<int> ks, int build, const char* text) {
    Store store = Store::Open(Path(name), OpenMode::kReadWrite);
    store.BeginRun(testing::kExperimentName, text);
    for (int k : ks) store.WriteTrial(TrialWithCode(k, build), MakeWindows(k, 10), {});
    return store;
  }

  fs::path dir_;
};

TEST_F(StoreSchemaTest, CodeIdentityAndTrainingWindowsRoundTrip) {
  Written("results.db", {0, 1}, 1, testing::kExperimentText);
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  const std::vector<TrialRecord> trials = store.Trials();
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0], TrialWithCode(0, 1));
  EXPECT_EQ(trials[1].code, CodeOf(1));
  EXPECT_EQ(trials[1].training_windows, 41);
  EXPECT_EQ(testing::UserVersion(Path("results.db")), kSchemaVersion);

  TrialRecord negative = TrialWithCode(2, 1);
  negative.training_windows = -1;
  std::string error;
  EXPECT_FALSE(negative.IsValid(&error));
  EXPECT_NE(error.find("training_windows"), std::string::npos) << error;
}

TEST_F(StoreSchemaTest, RestartTrialReplacesAFinishedTrialAndItsResults) {
  Store store = Written("results.db", {0, 1}, 1, testing::kExperimentText);
  EXPECT_THROW(store.StartTrial(TrialWithCode(0, 2)), std::logic_error);
  store.RestartTrial(TrialWithCode(0, 2));
  const TrialRecord restarted = store.Trials().at(0);
  EXPECT_EQ(restarted.status, TrialStatus::kIncomplete);
  EXPECT_EQ(restarted.code, CodeOf(2));
  EXPECT_TRUE(store.WindowResults(RunIdOf(0)).empty());
  EXPECT_EQ(store.FinishedRunIds(), (std::set<std::string>{RunIdOf(1)}));
  store.WriteTrial(TrialWithCode(0, 2), MakeWindows(0, 3), {});
  EXPECT_EQ(store.WindowResults(RunIdOf(0)).size(), 3u);
  EXPECT_EQ(store.Trials().at(1), TrialWithCode(1, 1));  // the other trial is untouched
}

TEST_F(StoreSchemaTest, AVersion2StoreIsReadWithoutIdentityAndMigratedWhenWritten) {
  Written("results.db", {0, 1}, 1, testing::kExperimentText);
  testing::MakeOldStore(Path("results.db"), 2);
  std::string sha256;
  {
    const Store old = Store::Open(Path("results.db"), OpenMode::kReadOnly);
    const std::vector<TrialRecord> trials = old.Trials();
    ASSERT_EQ(trials.size(), 2u);
    EXPECT_EQ(trials[0].code, CodeIdentity{});
    EXPECT_EQ(trials[0].training_windows, 0);
    EXPECT_EQ(trials[0].evaluations, MakeTrial(0).evaluations);
    sha256 = old.Run()->experiment_sha256;
    ASSERT_EQ(old.Sessions().size(), 1u);
    EXPECT_EQ(old.Sessions()[0].experiment_sha256, sha256);
    EXPECT_EQ(old.ExperimentVersions(), (std::vector<ExperimentVersion>{{sha256, testing::kExperimentText}}));
  }
  EXPECT_EQ(testing::UserVersion(Path("results.db")), 2);  // read-only: not migrated
  {
    Store migrated = Store::Open(Path("results.db"), OpenMode::kReadWrite);
    EXPECT_EQ(testing::UserVersion(Path("results.db")), kSchemaVersion);
    migrated.BeginRun(testing::kExperimentName, testing::kExperimentText);
    migrated.WriteTrial(TrialWithCode(2, 3), MakeWindows(2, 10), {});
  }
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  const std::vector<TrialRecord> trials = store.Trials();
  ASSERT_EQ(trials.size(), 3u);
  EXPECT_EQ(trials[0].code, CodeIdentity{});
  EXPECT_EQ(trials[2], TrialWithCode(2, 3));
  EXPECT_EQ(store.WindowResults(RunIdOf(1)), testing::WithoutTraces(MakeWindows(1, 10)));
  EXPECT_EQ(store.WindowResults(RunIdOf(2)), MakeWindows(2, 10));
  const std::vector<SessionRecord> sessions = store.Sessions();
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[0].experiment_sha256, sha256);  // the migrated session ran the stored text
  EXPECT_EQ(sessions[1].experiment_sha256, sha256);
  EXPECT_EQ(store.ExperimentVersions(), (std::vector<ExperimentVersion>{{sha256, testing::kExperimentText}}));
}

TEST_F(StoreSchemaTest, AVersion3StoreIsReadWithoutOptionFilesAndMigratedWhenWritten) {
  Written("results.db", {0}, 1, testing::kExperimentText);
  testing::MakeOldStore(Path("results.db"), 3);
  CodeIdentity without_files = CodeOf(1);
  without_files.option_files_sha256.clear();
  EXPECT_EQ(Store::Open(Path("results.db"), OpenMode::kReadOnly).Trials().at(0).code, without_files);
  EXPECT_EQ(testing::UserVersion(Path("results.db")), 3);
  {
    Store migrated = Store::Open(Path("results.db"), OpenMode::kReadWrite);
    migrated.BeginRun(testing::kExperimentName, testing::kExperimentText);
    migrated.WriteTrial(TrialWithCode(1, 1), MakeWindows(1, 10), {});
  }
  EXPECT_EQ(testing::UserVersion(Path("results.db")), kSchemaVersion);
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_EQ(store.Trials().at(0).code, without_files);
  EXPECT_EQ(store.Trials().at(1), TrialWithCode(1, 1));
}

TEST_F(StoreSchemaTest, EveryWindowsBestSoFarTraceRoundTripsAndIsChecked) {
  Written("results.db", {0}, 1, testing::kExperimentText);
  const std::vector<WindowRecord> windows =
      Store::Open(Path("results.db"), OpenMode::kReadOnly).WindowResults(RunIdOf(0));
  ASSERT_EQ(windows, MakeWindows(0, 10));
  EXPECT_EQ(windows[0].best_so_far.size(), 3u);
  EXPECT_TRUE(windows[4].best_so_far.empty());

  const auto problem = [](std::vector<TracePoint> trace) {
    WindowRecord w = MakeWindows(0, 1).front();
    w.best_so_far = std::move(trace);
    std::string error;
    return w.IsValid(&error) ? std::string() : error;
  };
  EXPECT_EQ(problem({{1, 90.0}, {50, 125.0}}), "");
  EXPECT_NE(problem({{0, 90.0}}).find("best_so_far[0]: evaluation 0"), std::string::npos);
  EXPECT_NE(problem({{51, 90.0}}).find("evaluation 51 is not in 1..50"), std::string::npos);
  EXPECT_NE(problem({{3, 90.0}, {3, 95.0}}).find("best_so_far[1]"), std::string::npos);
  EXPECT_NE(problem({{3, 90.0}, {4, 90.0}}).find("area 90"), std::string::npos);
  EXPECT_NE(problem({{3, std::nan("")}}).find("not finite"), std::string::npos);
}

TEST_F(StoreSchemaTest, AVersion4StoreReadsWithoutTracesAndIsMigratedWhenWritten) {
  Written("results.db", {0}, 1, testing::kExperimentText);
  testing::MakeOldStore(Path("results.db"), 4);
  EXPECT_EQ(Store::Open(Path("results.db"), OpenMode::kReadOnly).WindowResults(RunIdOf(0)),
            testing::WithoutTraces(MakeWindows(0, 10)));
  EXPECT_EQ(testing::UserVersion(Path("results.db")), 4);
  {
    Store migrated = Store::Open(Path("results.db"), OpenMode::kReadWrite);
    migrated.BeginRun(testing::kExperimentName, testing::kExperimentText);
    migrated.WriteTrial(TrialWithCode(1, 1), MakeWindows(1, 10), {});
  }
  EXPECT_EQ(testing::UserVersion(Path("results.db")), kSchemaVersion);
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_EQ(store.WindowResults(RunIdOf(0)), testing::WithoutTraces(MakeWindows(0, 10)));
  EXPECT_EQ(store.WindowResults(RunIdOf(1)), MakeWindows(1, 10));
  EXPECT_EQ(store.Trials().at(0), TrialWithCode(0, 1));
}

TEST_F(StoreSchemaTest, AnUnreadableOptionFilesColumnIsRefusedNamingIt) {
  Written("results.db", {0}, 1, testing::kExperimentText);
  testing::ExecSql(Path("results.db"), "UPDATE trial SET option_files_sha256 = '[1]'");
  try {
    Store::Open(Path("results.db"), OpenMode::kReadOnly).Trials();
    ADD_FAILURE() << "no InputError";
  } catch (const InputError& error) {
    EXPECT_NE(std::string(error.what()).find("option_files_sha256"), std::string::npos) << error.what();
  }
}

TEST_F(StoreSchemaTest, AVersion1StoreIsMigratedToTheCurrentVersion) {
  Written("results.db", {0}, 1, testing::kExperimentText);
  testing::MakeOldStore(Path("results.db"), 1);
  {
    Store migrated = Store::Open(Path("results.db"), OpenMode::kReadWrite);
    migrated.BeginRun(testing::kExperimentName, testing::kExperimentText);
    migrated.WriteTrial(TrialWithCode(1, 2), MakeWindows(1, 10), {});
  }
  EXPECT_EQ(testing::UserVersion(Path("results.db")), kSchemaVersion);
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_EQ(store.Trials().at(1), TrialWithCode(1, 2));
  EXPECT_EQ(store.Trials().at(0).code, CodeIdentity{});
}

TEST_F(StoreSchemaTest, MergeKeepsTheFirstCopysCodeAndEveryExperimentText) {
  // Shards built on two machines: the same results, computed by different builds.
  Written("a.db", {0, 1}, 1, testing::kExperimentText);
  Written("b.db", {1, 2}, 2, testing::kExperimentText);
  const std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  EXPECT_EQ(Store::Merge(shards, Path("merged.db")).duplicates, 1u);
  const Store merged = Store::Open(Path("merged.db"), OpenMode::kReadOnly);
  const std::vector<TrialRecord> trials = merged.Trials();
  ASSERT_EQ(trials.size(), 3u);
  EXPECT_EQ(trials[1].code, CodeOf(1));
  EXPECT_EQ(trials[2].code, CodeOf(2));
  EXPECT_EQ(merged.ExperimentVersions().size(), 1u);
  for (const SessionRecord& session : merged.Sessions())
    EXPECT_EQ(session.experiment_sha256, merged.Run()->experiment_sha256);

  // The training windows are a result: two counts for one run_id refuse the merge.
  {
    Store other = Store::Open(Path("c.db"), OpenMode::kReadWrite);
    other.BeginRun(testing::kExperimentName, testing::kExperimentText);
    TrialRecord trial = TrialWithCode(1, 1);
    trial.training_windows += 1;
    other.WriteTrial(trial, MakeWindows(1, 10), {});
  }
  const std::vector<fs::path> conflicting = {Path("a.db"), Path("c.db")};
  EXPECT_THROW(Store::Merge(conflicting, Path("merged2.db")), InputError);
}

}  // namespace
}  // namespace eqbench::store
