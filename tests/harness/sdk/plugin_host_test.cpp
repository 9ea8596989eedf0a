// The plugin loader against real shared libraries: the in-tree plugins and the test-only ones of
// test_plugins/ (another ABI version, no entry point, a bad schema, faults on request).
#include <dlfcn.h>
#include <stdlib.h>

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "eqbench/plugin_host/plugin_host.hpp"
#include "input_error_of.hpp"
#include "sdk_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using eqbench::InputErrorOf;
using eqbench::plugin_host::PluginHost;
using namespace eqbench::sdk;
using eqbench::sdk::testing::ConstantObjective;

const fs::path kPluginDir = EQBENCH_PLUGIN_DIR;
const fs::path kTestPluginDir = EQBENCH_TEST_PLUGIN_DIR;

fs::path TestPlugin(const std::string& name) { return kTestPluginDir / name / (name + ".so"); }

// A folder that lives as long as the test.
class TempFolder {
 public:
  TempFolder() : path_(fs::temp_directory_path() / ("eqbench-plugin-host-" + std::to_string(std::random_device{}()))) {
    fs::create_directories(path_);
  }
  ~TempFolder() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  fs::path Add(const fs::path& file, const std::string& as) const {
    fs::copy_file(file, path_ / as);
    return path_ / as;
  }

 private:
  fs::path path_;
};

// The faulty test plugin's answer on a 4-parameter objective when told to misbehave as `fault`.
OptimizeResult FaultyAnswer(const std::string& fault) {
  const PluginHost host({kTestPluginDir / "faulty"});
  auto optimizer = host.Create("faulty", {{"fault", fault}});
  ConstantObjective objective(4, 10);
  Rng rng(1);
  Task task{.window_v = {}, .dt_ps = 10.0, .ui_ps = 156.25, .state = {}, .objective = objective, .rng = rng};
  return optimizer.Optimize(task);
}

TEST(PluginHostTest, LoadsTheInTreePluginsWithTheirDeclarations) {
  const PluginHost host({kPluginDir});
  const std::vector<std::string> names = host.names();
  EXPECT_NE(std::find(names.begin(), names.end(), "grid"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "random"), names.end());
  const auto& grid = host.Load("grid");
  EXPECT_EQ(grid.name, "grid");
  EXPECT_FALSE(grid.version.empty());
  EXPECT_FALSE(grid.summary.empty());
  EXPECT_EQ(grid.file, fs::canonical(kPluginDir) / "grid.so");
  ASSERT_EQ(grid.options.size(), 2u);
  EXPECT_EQ(grid.options[0].name, "levels");
  const eqbench::plugin_host::PluginScan scan = host.LoadEach();
  EXPECT_EQ(scan.plugins.size(), names.size());
  EXPECT_TRUE(scan.problems.empty());
}

TEST(PluginHostTest, AnUnknownPluginIsRefusedWithTheKnownOnes) {
  const PluginHost host({kTestPluginDir / "faulty", kTestPluginDir / "bad_schema"});
  EXPECT_EQ(InputErrorOf([&] { host.Create("gird", {}); }), "unknown plugin 'gird' (plugins: bad_schema, faulty)");
  const TempFolder empty;
  EXPECT_EQ(InputErrorOf([&] { PluginHost({empty.path()}).Load("grid"); }), "unknown plugin 'grid' (plugins: none)");
}

TEST(PluginHostTest, AnotherAbiVersionIsRefusedNamingBothVersions) {
  const PluginHost host({kTestPluginDir / "wrong_abi"});
  EXPECT_EQ(InputErrorOf([&] { host.Load("wrong_abi"); }),
            fs::canonical(TestPlugin("wrong_abi")).string() + ": built for eqbench plugin ABI " +
                std::to_string(kAbiVersion + 1) + ", but this eqbench uses ABI " + std::to_string(kAbiVersion) +
                ": rebuild the plugin against this eqbench's SDK");
  // Refused once, refused always (the library is not reloaded).
  const eqbench::plugin_host::PluginScan scan = host.LoadEach();
  EXPECT_TRUE(scan.plugins.empty());
  ASSERT_EQ(scan.problems.size(), 1u);
  EXPECT_NE(scan.problems[0].reason.find("ABI"), std::string::npos);
}

TEST(PluginHostTest, ALibraryWithoutTheEntryPointIsRefused) {
  const PluginHost host({kTestPluginDir / "not_a_plugin"});
  EXPECT_EQ(InputErrorOf([&] { host.Load("not_a_plugin"); }),
            fs::canonical(TestPlugin("not_a_plugin")).string() +
                ": not an eqbench plugin (it exports no eqbench_plugin entry point)");
}

TEST(PluginHostTest, AFileThatIsNoLibraryIsRefusedWithTheLoadersReason) {
  const TempFolder folder;
  std::ofstream(folder.path() / "junk.so") << std::string(4096, 'x');  // long enough to read a header from
  const std::string error = InputErrorOf([&] { PluginHost({folder.path()}).Load("junk"); });
  EXPECT_EQ(error.rfind((fs::canonical(folder.path()) / "junk.so").string() + ": cannot load: ", 0), 0u) << error;
  EXPECT_NE(error.find("invalid ELF header"), std::string::npos) << error;
}

TEST(PluginHostTest, ANameOtherThanTheFileNameIsRefused) {
  const TempFolder folder;
  folder.Add(TestPlugin("faulty"), "renamed.so");
  EXPECT_EQ(InputErrorOf([&] { PluginHost({folder.path()}).Load("renamed"); }),
            (fs::canonical(folder.path()) / "renamed.so").string() +
                ": declares the name 'faulty', but the file is named renamed.so: a plugin lives in <name>.so");
}

TEST(PluginHostTest, AnInvalidSchemaIsRefusedNamingTheOption) {
  const PluginHost host({kTestPluginDir / "bad_schema"});
  EXPECT_EQ(InputErrorOf([&] { host.Load("bad_schema"); }),
            fs::canonical(TestPlugin("bad_schema")).string() + ": option 'levels': default 1 is outside [2, 64]");
}

TEST(PluginHostTest, ANameInTwoFoldersIsRefused) {
  const TempFolder a;
  const TempFolder b;
  a.Add(TestPlugin("faulty"), "faulty.so");
  b.Add(TestPlugin("faulty"), "faulty.so");
  const std::string expected = (fs::canonical(b.path()) / "faulty.so").string() + ": plugin 'faulty' is also in " +
                               (fs::canonical(a.path()) / "faulty.so").string() + ": remove one of them";
  const PluginHost host({a.path(), b.path()});
  EXPECT_EQ(InputErrorOf([&] { host.Load("faulty"); }), expected);
  EXPECT_EQ(InputErrorOf([&] { host.Create("faulty", {}); }), expected);
  const eqbench::plugin_host::PluginScan scan = host.LoadEach();
  EXPECT_TRUE(scan.plugins.empty());
  ASSERT_EQ(scan.problems.size(), 1u);
  EXPECT_EQ(scan.problems[0].file.string() + ": " + scan.problems[0].reason, expected);
}

TEST(PluginHostTest, LoadEachKeepsTheGoodPluginsBesideABadFile) {
  const TempFolder folder;
  folder.Add(TestPlugin("faulty"), "faulty.so");
  std::ofstream(folder.path() / "libeqbench_plugin_bad.so") << "not a shared library\n";
  folder.Add(TestPlugin("wrong_abi"), "wrong_abi.so");
  const eqbench::plugin_host::PluginScan scan = PluginHost({folder.path()}).LoadEach();
  ASSERT_EQ(scan.plugins.size(), 1u);
  EXPECT_EQ(scan.plugins[0]->name, "faulty");
  ASSERT_EQ(scan.problems.size(), 2u);
  EXPECT_EQ(scan.problems[0].file.filename(), "libeqbench_plugin_bad.so");
  EXPECT_EQ(scan.problems[0].reason.rfind("cannot load: ", 0), 0u) << scan.problems[0].reason;
  EXPECT_EQ(scan.problems[1].file.filename(), "wrong_abi.so");
  EXPECT_NE(scan.problems[1].reason.find("ABI"), std::string::npos);
}

TEST(PluginHostTest, OneFolderNamedTwiceIsOneFolder) {
  const PluginHost host({kPluginDir, kPluginDir / ".." / "plugins"});
  EXPECT_EQ(host.folders(), std::vector<fs::path>{fs::canonical(kPluginDir)});
}

TEST(PluginHostTest, AMissingFolderIsRefused) {
  EXPECT_EQ(InputErrorOf([] { PluginHost({"/nonexistent/plugins"}); }), "/nonexistent/plugins: no such plugin folder");
}

TEST(PluginHostTest, DefaultFoldersAreBesideTheExecutableThenEqbenchPluginPath) {
  ASSERT_EQ(setenv("EQBENCH_PLUGIN_PATH", "/a::/b:", 1), 0);
  const std::vector<fs::path> folders = PluginHost::DefaultFolders();
  unsetenv("EQBENCH_PLUGIN_PATH");
  ASSERT_EQ(folders.size(), 3u);
  EXPECT_TRUE(fs::equivalent(folders[0], kPluginDir)) << folders[0];  // build/bin/../plugins
  EXPECT_EQ(folders[1], "/a");
  EXPECT_EQ(folders[2], "/b");
  EXPECT_EQ(PluginHost::DefaultFolders().size(), 1u);
}

TEST(PluginHostTest, OptionsAreValidatedAgainstTheSchema) {
  const PluginHost host({kPluginDir});
  EXPECT_EQ(InputErrorOf([&] {
              host.Create("grid", {{"levels", std::int64_t{1}}});
            }),
            "plugin 'grid': option 'levels': 1 is outside [2, 1001]");
  EXPECT_EQ(InputErrorOf([&] {
              host.Create("grid", {{"level", std::int64_t{3}}});
            }),
            "plugin 'grid': unknown option 'level' (options: levels, batch)");
}

TEST(PluginHostTest, AConstructorErrorComesBackAsAMessage) {
  const PluginHost host({kTestPluginDir / "faulty"});
  EXPECT_EQ(InputErrorOf([&] {
              host.Create("faulty", {{"fault", std::string("throw_in_constructor")}});
            }),
            "plugin 'faulty': faulty: refused in the constructor second line");
}

TEST(PluginHostTest, AThrowingOptimizerIsAFailureNotACrash) {
  OptimizeResult r = FaultyAnswer("throw_in_optimize");
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_EQ(r.message, "exception: faulty: refused to optimize");
  EXPECT_EQ(r.evaluations, 1u);
  r = FaultyAnswer("throw_non_standard");
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_EQ(r.message, "exception: an exception not derived from std::exception");
  r = FaultyAnswer("point_outside_box");
  EXPECT_EQ(r.status, Status::kFailed);
  EXPECT_EQ(r.message, "exception: Objective::Evaluate: point 0, parameter 0 = 1.5 is outside [0, 1]");
}

TEST(PluginHostTest, AMalformedAnswerIsAFailureSayingWhatIsWrong) {
  EXPECT_EQ(FaultyAnswer("none").status, Status::kConverged);
  const OptimizeResult nan = FaultyAnswer("nan");
  EXPECT_EQ(nan.status, Status::kFailed);
  EXPECT_EQ(nan.message, "plugin 'faulty' returned parameter 0 = nan outside [0, 1]");
  EXPECT_EQ(FaultyAnswer("wrong_length").message, "plugin 'faulty' returned 3 parameters for a 4-parameter objective");
  EXPECT_EQ(FaultyAnswer("out_of_range").message, "plugin 'faulty' returned parameter 3 = -0.25 outside [0, 1]");
}

TEST(PluginHostTest, AFailingFitIsAMessage) {
  const PluginHost host({kTestPluginDir / "faulty"});
  auto optimizer = host.Create("faulty", {{"fault", std::string("throw_in_fit")}});
  eqbench::sdk::testing::NoTrainingSet training;
  eqbench::sdk::testing::SilentProgress progress;
  std::string error;
  EXPECT_FALSE(optimizer.Fit(training, progress, &error));
  EXPECT_EQ(error, "faulty: refused to fit");
}

TEST(PluginHostTest, ALibraryIsLoadedOnceAndNeverUnloaded) {
  const fs::path file = fs::canonical(TestPlugin("faulty"));
  const eqbench::plugin_host::PluginInfo* first = nullptr;
  {
    const PluginHost host({kTestPluginDir / "faulty"});
    auto optimizer = host.Create("faulty", {});
    first = &host.Load("faulty");
  }
  const PluginHost again({kTestPluginDir / "faulty"});
  EXPECT_EQ(&again.Load("faulty"), first);
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_NOLOAD);  // non-null only if still loaded
  EXPECT_NE(handle, nullptr);
  if (handle) dlclose(handle);
}

}  // namespace
