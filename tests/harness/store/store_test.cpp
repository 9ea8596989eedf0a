// The result store: round trips, transactions, resume bookkeeping, WAL, schema and file checks,
// merging, and a writer killed with SIGKILL mid-trial.
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "eqbench/store/store.hpp"
#include "input_error_of.hpp"
#include "store_records.hpp"

namespace eqbench::store {
namespace {

namespace fs = std::filesystem;
using testing::MakeTrial;
using testing::MakeWindows;
using testing::RunIdOf;

constexpr int kWindowsPerTrial = 300;

}  // namespace

// Readable failure messages (found by argument-dependent lookup).
void PrintTo(const WindowRecord& w, std::ostream* out) {
  *out << "{unit " << w.unit << ", offset " << w.offset << ", raw " << w.raw_area_mv_ps << ", equalized "
       << w.equalized_area_mv_ps << ", improvement "
       << (w.improvement_percent ? std::to_string(*w.improvement_percent) : "null") << ", params " << w.params.size()
       << ", evaluations " << w.evaluations << ", time_us " << w.time_us << "}";
}

void PrintTo(const TrialRecord& t, std::ostream* out) {
  *out << "{" << t.run_id << ", status " << ToString(t.status) << ", seed " << t.seed << ", options " << t.options_json
       << ", error '" << t.error << "', evaluations " << t.evaluations << "}";
}

namespace {

// Bytes of the SQLite file header (https://www.sqlite.org/fileformat.html#the_database_header).
constexpr std::streamoff kWriteVersionByte = 18;  // 2: WAL
constexpr std::streamoff kUserVersionOffset = 60;
constexpr std::streamoff kApplicationIdOffset = 68;

void WriteBigEndian32(const fs::path& file, std::streamoff offset, std::uint32_t value) {
  std::fstream out(file, std::ios::binary | std::ios::in | std::ios::out);
  out.seekp(offset);
  const char bytes[4] = {static_cast<char>(value >> 24), static_cast<char>(value >> 16), static_cast<char>(value >> 8),
                         static_cast<char>(value)};
  out.write(bytes, 4);
  ASSERT_TRUE(out.good()) << file;
}

class StoreTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("eqbench-store-test-" + std::to_string(std::random_device{}()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  fs::path Path(const std::string& name) const { return dir_ / name; }

  // A store at `name` holding the synthetic experiment, with trials `ks` written.
  Store Shard(const std::string& name, std::initializer_list<int> ks) {
    Store store = Store::Open(Path(name), OpenMode::kReadWrite);
    store.BeginRun(testing::kExperimentName, testing::kExperimentText);
    store.RecordProvenance({{"hostname", name}});
    for (int k : ks) store.WriteTrial(MakeTrial(k), MakeWindows(k, kWindowsPerTrial), {});
    return store;
  }

  // What a merge left of its temporary store (readers may leave -wal and -shm files: harmless).
  std::vector<std::string> PartialMergeFiles() const {
    std::vector<std::string> files;
    for (const auto& entry : fs::directory_iterator(dir_))
      if (entry.path().filename().string().find(".tmp-") != std::string::npos) files.push_back(entry.path().filename());
    return files;
  }

  fs::path dir_;
};

TEST_F(StoreTest, RoundTripKeepsEveryField) {
  const std::vector<WindowRecord> windows = MakeWindows(0, kWindowsPerTrial);
  TrialRecord trial = MakeTrial(0);
  ASSERT_GE(trial.seed, 1ull << 63);
  trial.fit_time_s = 12.25;
  TrialRecord failed = MakeTrial(1);
  failed.status = TrialStatus::kFailed;
  failed.error = "worker crashed (SIGSEGV)";
  const std::vector<CurvePoint> curve = {
      {0, "critic_loss", 2.5}, {1, "critic_loss", std::nan("")}, {0, "episode_return", -1e300}};
  {
    Store store = Store::Open(Path("results.db"), OpenMode::kReadWrite);
    store.BeginRun(testing::kExperimentName, testing::kExperimentText);
    store.RecordProvenance({{"git_revision", "abc123"}, {"threads", "4"}});
    store.RecordProvenance({{"threads", "8"}});
    store.WriteTrial(trial, windows, curve);
    store.WriteTrial(failed, {}, {});
  }
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  const std::vector<TrialRecord> trials = store.Trials();
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0], trial);
  EXPECT_EQ(trials[1], failed);
  EXPECT_EQ(store.WindowResults(trial.run_id), windows);
  EXPECT_FALSE(windows[3].improvement_percent.has_value());  // the NULL case is in the round trip
  EXPECT_TRUE(store.WindowResults("no such trial").empty());

  const std::vector<CurvePoint> stored_curve = store.TrainingCurve(trial.run_id);
  ASSERT_EQ(stored_curve.size(), 3u);
  for (std::size_t i = 0; i < curve.size(); ++i) {
    EXPECT_EQ(stored_curve[i].step, curve[i].step);
    EXPECT_EQ(stored_curve[i].metric, curve[i].metric);
    if (std::isnan(curve[i].value))
      EXPECT_TRUE(std::isnan(stored_curve[i].value));
    else
      EXPECT_EQ(stored_curve[i].value, curve[i].value);
  }

  const std::optional<RunRecord> run = store.Run();
  ASSERT_TRUE(run.has_value());
  EXPECT_EQ(run->experiment_name, testing::kExperimentName);
  EXPECT_EQ(run->experiment_text, testing::kExperimentText);
  EXPECT_EQ(run->experiment_sha256.size(), 64u);
  const std::vector<SessionRecord> sessions = store.Sessions();
  ASSERT_EQ(sessions.size(), 1u);
  EXPECT_EQ(sessions[0].provenance, (std::map<std::string, std::string>{{"git_revision", "abc123"}, {"threads", "8"}}));
}

TEST_F(StoreTest, OptionsAreStoredCanonical) {
  Store store = Shard("results.db", {});
  TrialRecord trial = MakeTrial(0);
  trial.options_json = R"({ "variant": "paper",  "particles": 20 })";
  store.WriteTrial(trial, {}, {});
  EXPECT_EQ(store.Trials().at(0).options_json, MakeTrial(0).options_json);
}

TEST_F(StoreTest, MachineProvenanceNamesTheMachineAndBuild) {
  const std::map<std::string, std::string> provenance = MachineProvenance();
  for (const char* key : {"hostname", "os", "cpu_model", "hardware_threads", "compiler", "compiler_flags", "build_type",
                          "sqlite_version"})
    EXPECT_TRUE(provenance.contains(key)) << key;
  EXPECT_NE(provenance.at("compiler").find(__VERSION__), std::string::npos);
  EXPECT_NE(provenance.at("cpu_model"), "");
}

TEST_F(StoreTest, AFailedWriteLeavesNothingOfTheTrial) {
  Store store = Shard("results.db", {});
  const TrialRecord trial = MakeTrial(0);
  store.StartTrial(trial);

  std::vector<WindowRecord> windows = MakeWindows(0, kWindowsPerTrial);
  windows[150].params[2] = std::nan("");  // refused after 150 windows were inserted
  EXPECT_THROW(store.WriteTrial(trial, windows, {}), std::invalid_argument);
  windows[150] = MakeWindows(0, kWindowsPerTrial)[150];
  windows[200].offset = windows[100].offset;  // a duplicate key: SQLite refuses the 201st insert
  windows[200].unit = windows[100].unit;
  EXPECT_NE(InputErrorOf([&] { store.WriteTrial(trial, windows, {}); }).find("results.db"), std::string::npos);
  const std::vector<CurvePoint> bad_curve = {{0, "loss", 1.0}, {0, "", 2.0}};
  EXPECT_THROW(store.WriteTrial(trial, MakeWindows(0, kWindowsPerTrial), bad_curve), std::invalid_argument);

  // The started record is untouched and no window of the failed writes remains.
  ASSERT_EQ(store.Trials().size(), 1u);
  EXPECT_EQ(store.Trials()[0].status, TrialStatus::kIncomplete);
  EXPECT_TRUE(store.WindowResults(trial.run_id).empty());
  EXPECT_TRUE(store.TrainingCurve(trial.run_id).empty());

  store.WriteTrial(trial, MakeWindows(0, kWindowsPerTrial), {});
  EXPECT_EQ(store.WindowResults(trial.run_id).size(), static_cast<std::size_t>(kWindowsPerTrial));
}

TEST_F(StoreTest, InvalidRecordsAreRefusedWithTheField) {
  Store store = Shard("results.db", {});
  std::string error;
  TrialRecord trial = MakeTrial(0);
  trial.options_json = "[1, 2]";
  EXPECT_FALSE(trial.IsValid(&error));
  EXPECT_NE(error.find("options_json"), std::string::npos) << error;
  trial = MakeTrial(0);
  trial.status = TrialStatus::kFailed;
  EXPECT_FALSE(trial.IsValid(&error));
  EXPECT_NE(error.find("error"), std::string::npos) << error;
  trial = MakeTrial(0);
  trial.finished_at.reset();
  EXPECT_FALSE(trial.IsValid(&error));
  EXPECT_NE(error.find("finished_at"), std::string::npos) << error;
  EXPECT_THROW(store.WriteTrial(trial, {}, {}), std::invalid_argument);
  WindowRecord window = MakeWindows(0, 1)[0];
  window.unit = 0;
  EXPECT_FALSE(window.IsValid(&error));
  EXPECT_NE(error.find("unit"), std::string::npos) << error;
  EXPECT_TRUE(store.Trials().empty());
}

TEST_F(StoreTest, FinishedRunIdsSkipIncompleteTrials) {
  Store store = Shard("results.db", {0});
  TrialRecord failed = MakeTrial(1);
  failed.status = TrialStatus::kFailed;
  failed.error = "timed out after 60 s";
  store.WriteTrial(failed, {}, {});
  store.StartTrial(MakeTrial(2));
  store.StartTrial(MakeTrial(3));
  store.MarkIncomplete(RunIdOf(3), "stopped by SIGINT");
  EXPECT_EQ(store.FinishedRunIds(), (std::set<std::string>{RunIdOf(0), RunIdOf(1)}));

  const TrialRecord stopped = store.Trials().at(3);
  EXPECT_EQ(stopped.status, TrialStatus::kIncomplete);
  EXPECT_EQ(stopped.error, "stopped by SIGINT");
  EXPECT_TRUE(stopped.finished_at.has_value());

  // A resume reruns the incomplete cell; a finished one is neither rewritten nor marked.
  store.WriteTrial(MakeTrial(3), MakeWindows(3, 10), {});
  EXPECT_TRUE(store.FinishedRunIds().contains(RunIdOf(3)));
  EXPECT_THROW(store.WriteTrial(MakeTrial(0), {}, {}), std::logic_error);
  EXPECT_THROW(store.StartTrial(MakeTrial(0)), std::logic_error);
  store.MarkIncomplete(RunIdOf(0));
  EXPECT_EQ(store.Trials().at(0).status, TrialStatus::kOk);
  EXPECT_THROW(store.MarkIncomplete("never started"), std::invalid_argument);
}

TEST_F(StoreTest, WritesNeedARunAndAWritableStore) {
  {
    Store store = Store::Open(Path("results.db"), OpenMode::kReadWrite);
    EXPECT_THROW(store.WriteTrial(MakeTrial(0), {}, {}), std::logic_error);
    EXPECT_THROW(store.RecordProvenance({{"a", "b"}}), std::logic_error);
    EXPECT_FALSE(store.Run().has_value());
  }
  Store reader = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_THROW(reader.BeginRun("x", "y"), std::logic_error);
}

TEST_F(StoreTest, UsesWriteAheadLogging) {
  {
    Store store = Shard("results.db", {0});
    EXPECT_TRUE(fs::exists(Path("results.db-wal")));
  }
  std::ifstream in(Path("results.db"), std::ios::binary);
  in.seekg(kWriteVersionByte);
  char versions[2] = {};
  in.read(versions, 2);
  EXPECT_EQ(versions[0], 2) << "file format write version: 2 is WAL";
  EXPECT_EQ(versions[1], 2) << "file format read version: 2 is WAL";
}

TEST_F(StoreTest, ReadersSeeCommittedTrialsWhileTheWriterRuns) {
  Store writer = Shard("results.db", {0});
  const Store reader = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_EQ(reader.Trials().size(), 1u);
  writer.WriteTrial(MakeTrial(1), MakeWindows(1, kWindowsPerTrial), {});
  EXPECT_EQ(reader.FinishedRunIds().size(), 2u);
  EXPECT_EQ(reader.WindowResults(RunIdOf(1)), MakeWindows(1, kWindowsPerTrial));
}

TEST_F(StoreTest, RefusesAnotherSchemaVersionNamingBoth) {
  Shard("results.db", {0});
  WriteBigEndian32(Path("results.db"), kUserVersionOffset, kSchemaVersion + 1);
  for (OpenMode mode : {OpenMode::kReadOnly, OpenMode::kReadWrite}) {
    const std::string error = InputErrorOf([&] { Store::Open(Path("results.db"), mode); });
    EXPECT_NE(error.find(Path("results.db").string()), std::string::npos) << error;
    EXPECT_NE(error.find("version " + std::to_string(kSchemaVersion + 1)), std::string::npos) << error;
    EXPECT_NE(error.find("reads version " + std::to_string(kSchemaVersion)), std::string::npos) << error;
    EXPECT_NE(error.find("newer"), std::string::npos) << error;
  }
  WriteBigEndian32(Path("results.db"), kUserVersionOffset, 0);
  const std::string older = InputErrorOf([&] { Store::Open(Path("results.db"), OpenMode::kReadWrite); });
  EXPECT_NE(older.find("version 0"), std::string::npos) << older;
  EXPECT_NE(older.find("older"), std::string::npos) << older;
}

TEST_F(StoreTest, RefusesFilesThatAreNotStores) {
  std::ofstream(Path("notes.txt")) << "not a database\n";
  EXPECT_NE(InputErrorOf([&] {
              Store::Open(Path("notes.txt"), OpenMode::kReadWrite);
            }).find(Path("notes.txt").string() + ": is not an eqbench result store"),
            std::string::npos);
  std::ifstream check(Path("notes.txt"));
  EXPECT_EQ(std::string(std::istreambuf_iterator<char>(check), {}), "not a database\n");

  Shard("other.db", {});
  WriteBigEndian32(Path("other.db"), kApplicationIdOffset, 0x12345678);  // another program's SQLite file
  EXPECT_NE(
      InputErrorOf([&] { Store::Open(Path("other.db"), OpenMode::kReadOnly); }).find("not an eqbench result store"),
      std::string::npos);
}

TEST_F(StoreTest, RefusesPathsItCannotUse) {
  const auto error_of = [&](const fs::path& path, OpenMode mode) {
    return InputErrorOf([&] { Store::Open(path, mode); });
  };
  EXPECT_NE(error_of(Path("missing/results.db"), OpenMode::kReadWrite).find("folder"), std::string::npos);
  std::ofstream(Path("file")) << "x";
  EXPECT_NE(error_of(Path("file/results.db"), OpenMode::kReadWrite).find(Path("file/results.db").string()),
            std::string::npos);
  EXPECT_NE(error_of(Path("absent.db"), OpenMode::kReadOnly).find("does not exist"), std::string::npos);
  EXPECT_NE(error_of(dir_, OpenMode::kReadWrite).find("is a folder"), std::string::npos);
  if (geteuid() != 0) {  // root writes anywhere
    fs::create_directories(Path("locked"));
    fs::permissions(Path("locked"), fs::perms::owner_read | fs::perms::owner_exec);
    EXPECT_NE(error_of(Path("locked/results.db"), OpenMode::kReadWrite).find("not writable"), std::string::npos);
    fs::permissions(Path("locked"), fs::perms::owner_all);
  }
}

TEST_F(StoreTest, RefusesAFolderHoldingAnotherExperiment) {
  Shard("results.db", {0});
  Store store = Store::Open(Path("results.db"), OpenMode::kReadWrite);
  const std::string error = InputErrorOf([&] { store.BeginRun("table1_dfe", "name = \"table1_dfe\"\n"); });
  EXPECT_NE(error.find(Path("results.db").string()), std::string::npos) << error;
  EXPECT_NE(error.find("store-test"), std::string::npos) << error;
  EXPECT_NE(error.find("table1_dfe"), std::string::npos) << error;

  // The same experiment resumes in a new session.
  store.BeginRun(testing::kExperimentName, testing::kExperimentText);
  EXPECT_EQ(store.Sessions().size(), 2u);
  EXPECT_EQ(store.FinishedRunIds().size(), 1u);
}

TEST_F(StoreTest, AnEditedExperimentBecomesTheCurrentTextAndKeepsItsHistory) {
  const std::string grown = std::string(testing::kExperimentText) + "budget = 10\n";
  {
    Store store = Shard("results.db", {0});
    const RunRecord run = store.BeginRun(testing::kExperimentName, grown);
    EXPECT_EQ(run.experiment_text, grown);
    store.WriteTrial(MakeTrial(1), MakeWindows(1, 3), {});
    store.BeginRun(testing::kExperimentName, testing::kExperimentText);  // back to the first text
  }
  const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
  EXPECT_EQ(store.Run()->experiment_text, testing::kExperimentText);
  EXPECT_EQ(store.FinishedRunIds(), (std::set<std::string>{RunIdOf(0), RunIdOf(1)}));  // keyed by run_id
  const std::vector<ExperimentVersion> versions = store.ExperimentVersions();
  ASSERT_EQ(versions.size(), 2u);  // once each, in the order they were first run
  EXPECT_EQ(versions[0].experiment_text, testing::kExperimentText);
  EXPECT_EQ(versions[1].experiment_text, grown);
  const std::vector<SessionRecord> sessions = store.Sessions();
  ASSERT_EQ(sessions.size(), 3u);
  EXPECT_EQ(sessions[0].experiment_sha256, versions[0].experiment_sha256);
  EXPECT_EQ(sessions[1].experiment_sha256, versions[1].experiment_sha256);
  EXPECT_EQ(sessions[2].experiment_sha256, versions[0].experiment_sha256);
}

TEST_F(StoreTest, MergeCombinesShards) {
  {
    Store first = Shard("a.db", {0, 2});
    Store second = Shard("b.db", {1});
    TrialRecord learning = MakeTrial(3);
    second.WriteTrial(learning, MakeWindows(3, 5), std::vector<CurvePoint>{{0, "loss", 1.0}, {1, "loss", 0.5}});
  }
  const std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  const MergeSummary summary = Store::Merge(shards, Path("merged.db"));
  EXPECT_EQ(summary.trials, 4u);
  EXPECT_EQ(summary.duplicates, 0u);

  const Store merged = Store::Open(Path("merged.db"), OpenMode::kReadOnly);
  EXPECT_EQ(merged.FinishedRunIds(), (std::set<std::string>{RunIdOf(0), RunIdOf(1), RunIdOf(2), RunIdOf(3)}));
  for (const TrialRecord& trial : merged.Trials()) {
    const int k = std::stoi(trial.run_id.substr(5));
    EXPECT_EQ(trial.seed, MakeTrial(k).seed);
    EXPECT_EQ(merged.WindowResults(trial.run_id), MakeWindows(k, k == 3 ? 5 : kWindowsPerTrial));
  }
  EXPECT_EQ(merged.TrainingCurve(RunIdOf(3)).size(), 2u);
  EXPECT_EQ(merged.Run()->experiment_text, testing::kExperimentText);
  const std::vector<SessionRecord> sessions = merged.Sessions();
  ASSERT_EQ(sessions.size(), 2u);
  EXPECT_EQ(sessions[0].provenance.at("hostname"), "a.db");
  EXPECT_EQ(sessions[1].provenance.at("hostname"), "b.db");
  EXPECT_EQ(PartialMergeFiles(), std::vector<std::string>{});
}

TEST_F(StoreTest, MergeStoresIdenticalResultsOnce) {
  Shard("a.db", {0, 1});
  {
    // The same cell run again elsewhere: same result, other timings.
    Store second = Store::Open(Path("b.db"), OpenMode::kReadWrite);
    second.BeginRun(testing::kExperimentName, testing::kExperimentText);
    TrialRecord rerun = MakeTrial(1);
    rerun.total_time_s *= 2;
    rerun.started_at += std::chrono::hours(1);
    rerun.finished_at = rerun.started_at + std::chrono::seconds(3);
    std::vector<WindowRecord> windows = MakeWindows(1, kWindowsPerTrial);
    for (WindowRecord& w : windows) w.time_us *= 3;
    second.WriteTrial(rerun, windows, {});
  }
  const std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  const MergeSummary summary = Store::Merge(shards, Path("merged.db"));
  EXPECT_EQ(summary.trials, 2u);
  EXPECT_EQ(summary.duplicates, 1u);
  const Store merged = Store::Open(Path("merged.db"), OpenMode::kReadOnly);
  EXPECT_EQ(merged.Trials(), Store::Open(Path("a.db"), OpenMode::kReadOnly).Trials());  // the first shard's are kept
  EXPECT_EQ(merged.Sessions().size(), 1u);  // b.db's session wrote nothing the merge kept
}

TEST_F(StoreTest, MergeRefusesTwoResultsForOneRunId) {
  Shard("a.db", {0, 1});
  {
    Store second = Shard("b.db", {});
    std::vector<WindowRecord> windows = MakeWindows(1, kWindowsPerTrial);
    windows[42].equalized_area_mv_ps += 1e-9;
    second.WriteTrial(MakeTrial(1), windows, {});
  }
  const std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  const std::string error = InputErrorOf([&] { Store::Merge(shards, Path("merged.db")); });
  EXPECT_NE(error.find(RunIdOf(1)), std::string::npos) << error;
  EXPECT_NE(error.find(Path("a.db").string()), std::string::npos) << error;
  EXPECT_NE(error.find(Path("b.db").string()), std::string::npos) << error;
  EXPECT_NE(error.find("offset " + std::to_string(MakeWindows(1, kWindowsPerTrial)[42].offset)), std::string::npos)
      << error;
  EXPECT_EQ(std::count(error.begin(), error.end(), '\n'), 0) << error;
  EXPECT_FALSE(fs::exists(Path("merged.db")));
  EXPECT_EQ(PartialMergeFiles(), std::vector<std::string>{});  // nothing half-merged remains
}

TEST_F(StoreTest, MergeRefusesADifferentStatusForOneRunId) {
  Shard("a.db", {0});
  {
    Store second = Shard("b.db", {});
    TrialRecord failed = MakeTrial(0);
    failed.status = TrialStatus::kFailed;
    failed.error = "returned NaN";
    second.WriteTrial(failed, {}, {});
  }
  const std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  const std::string error = InputErrorOf([&] { Store::Merge(shards, Path("merged.db")); });
  EXPECT_NE(error.find("status ok vs failed"), std::string::npos) << error;
}

TEST_F(StoreTest, MergeRefusesShardsOfDifferentExperiments) {
  Shard("a.db", {0});
  {
    Store other = Store::Open(Path("b.db"), OpenMode::kReadWrite);
    other.BeginRun(testing::kExperimentName, "name = \"store-test\"\nseeds = [3]\n");
  }
  {
    Store other = Store::Open(Path("c.db"), OpenMode::kReadWrite);
    other.BeginRun("table1-dfe", "name = \"table1-dfe\"\n");
  }
  const std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  const std::string error = InputErrorOf([&] { Store::Merge(shards, Path("merged.db")); });
  EXPECT_NE(error.find("different versions of experiment 'store-test'"), std::string::npos) << error;
  EXPECT_NE(error.find(Path("b.db").string()), std::string::npos) << error;
  const std::vector<fs::path> others = {Path("a.db"), Path("c.db")};
  const std::string other_error = InputErrorOf([&] { Store::Merge(others, Path("merged.db")); });
  EXPECT_NE(other_error.find("different experiments ('store-test', 'table1-dfe')"), std::string::npos) << other_error;
  EXPECT_FALSE(fs::exists(Path("merged.db")));
}

TEST_F(StoreTest, MergePrefersAFinishedTrialToAnIncompleteOne) {
  {
    Store first = Shard("a.db", {});
    first.StartTrial(MakeTrial(0));
    first.MarkIncomplete(RunIdOf(0));
    first.StartTrial(MakeTrial(1));
  }
  Shard("b.db", {0});
  const std::vector<fs::path> shards = {Path("a.db"), Path("b.db")};
  const MergeSummary summary = Store::Merge(shards, Path("merged.db"));
  EXPECT_EQ(summary.trials, 2u);
  const Store merged = Store::Open(Path("merged.db"), OpenMode::kReadOnly);
  EXPECT_EQ(merged.FinishedRunIds(), std::set<std::string>{RunIdOf(0)});
  EXPECT_EQ(merged.WindowResults(RunIdOf(0)).size(), static_cast<std::size_t>(kWindowsPerTrial));
  EXPECT_EQ(merged.Trials().at(1).status, TrialStatus::kIncomplete);
}

TEST_F(StoreTest, MergeRefusesAnExistingOutputAndEmptyShards) {
  Shard("a.db", {0});
  const std::vector<fs::path> shards = {Path("a.db")};
  EXPECT_NE(InputErrorOf([&] { Store::Merge(shards, Path("a.db")); }).find("already exists"), std::string::npos);
  { Store empty = Store::Open(Path("empty.db"), OpenMode::kReadWrite); }
  const std::vector<fs::path> with_empty = {Path("a.db"), Path("empty.db")};
  EXPECT_NE(InputErrorOf([&] { Store::Merge(with_empty, Path("merged.db")); }).find("holds no experiment"),
            std::string::npos);
}

// A writer killed with SIGKILL in the middle of a trial leaves a readable store holding every
// trial it committed, each complete; writing resumes on it.
TEST_F(StoreTest, SurvivesAWriterKilledMidTrial) {
  constexpr int kWindows = 3000;  // about 10 ms per trial: the kill lands inside a transaction
  constexpr int kCommittedBeforeKill = 5;
  int output[2];
  ASSERT_EQ(pipe(output), 0);
  const std::string store_path = Path("results.db").string();
  const std::string windows = std::to_string(kWindows);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    dup2(output[1], STDOUT_FILENO);
    close(output[0]);
    close(output[1]);
    execl(STORE_CRASH_WRITER, STORE_CRASH_WRITER, store_path.c_str(), windows.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  close(output[1]);
  FILE* lines = fdopen(output[0], "r");
  int committed = -1;
  std::vector<std::chrono::steady_clock::time_point> commit_times;
  while (static_cast<int>(commit_times.size()) < kCommittedBeforeKill && std::fscanf(lines, "%d", &committed) == 1)
    commit_times.push_back(std::chrono::steady_clock::now());
  // Half a trial after a commit: the writer is inserting the next trial's windows, not building them.
  if (commit_times.size() > 1)
    std::this_thread::sleep_for((commit_times.back() - commit_times.front()) / (2 * (commit_times.size() - 1)));
  kill(child, SIGKILL);
  int status = 0;
  waitpid(child, &status, 0);
  std::fclose(lines);
  ASSERT_EQ(committed, kCommittedBeforeKill - 1) << "the writer stopped early";
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL);

  {
    const Store store = Store::Open(Path("results.db"), OpenMode::kReadOnly);
    const std::vector<TrialRecord> trials = store.Trials();
    ASSERT_GE(trials.size(), static_cast<std::size_t>(kCommittedBeforeKill));
    for (const TrialRecord& trial : trials) {
      const int k = std::stoi(trial.run_id.substr(5));
      EXPECT_EQ(trial.status, TrialStatus::kOk);
      EXPECT_EQ(trial.seed, MakeTrial(k).seed);
      EXPECT_EQ(store.WindowResults(trial.run_id), MakeWindows(k, kWindows)) << trial.run_id;
    }
  }
  Store resumed = Store::Open(Path("results.db"), OpenMode::kReadWrite);
  resumed.BeginRun(testing::kExperimentName, testing::kExperimentText);
  resumed.WriteTrial(MakeTrial(1000), MakeWindows(1000, 10), {});
  EXPECT_TRUE(resumed.FinishedRunIds().contains(RunIdOf(1000)));
}

}  // namespace
}  // namespace eqbench::store
