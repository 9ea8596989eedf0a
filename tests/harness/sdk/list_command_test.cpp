// `eqbench list [--json]`: the documented JSON, the plugins of EQBENCH_PLUGIN_PATH, one-line errors.
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

namespace {

namespace fs = std::filesystem;

const fs::path kTestPluginDir = EQBENCH_TEST_PLUGIN_DIR;

struct ListRun {
  int status = -1;
  std::string out;
  std::string err;
};

// `eqbench list ARGS` with EQBENCH_PLUGIN_PATH set to `plugin_path` (unset when empty).
ListRun List(const std::string& args, const std::string& plugin_path = "") {
  const fs::path err_file = fs::temp_directory_path() / ("eqbench-list-test-" + std::to_string(getpid()) + ".err");
  const std::string env =
      plugin_path.empty() ? "env -u EQBENCH_PLUGIN_PATH " : "EQBENCH_PLUGIN_PATH=" + plugin_path + " ";
  const std::string command = env + EQBENCH_CLI + std::string(" list ") + args + " 2>" + err_file.string();
  ListRun run;
  FILE* pipe = popen(command.c_str(), "r");
  if (pipe == nullptr) return run;
  std::array<char, 4096> buffer{};
  for (std::size_t n; (n = fread(buffer.data(), 1, buffer.size(), pipe)) > 0;) run.out.append(buffer.data(), n);
  const int raw = pclose(pipe);
  run.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  std::ifstream err(err_file);
  run.err.assign(std::istreambuf_iterator<char>(err), {});
  fs::remove(err_file);
  return run;
}

const nlohmann::json* Named(const nlohmann::json& array, const std::string& name) {
  for (const auto& item : array)
    if (item["name"] == name) return &item;
  return nullptr;
}

TEST(ListCommandTest, JsonShowsGridAndRandomWithTheirOptions) {
  const ListRun run = List("--json");
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  const nlohmann::json* grid = Named(j["plugins"], "grid");
  const nlohmann::json* random = Named(j["plugins"], "random");
  ASSERT_TRUE(grid && random) << run.out;
  EXPECT_FALSE((*grid)["version"].get<std::string>().empty());
  EXPECT_FALSE((*grid)["summary"].get<std::string>().empty());
  const nlohmann::json* levels = Named((*grid)["options"], "levels");
  ASSERT_TRUE(levels);
  EXPECT_EQ((*levels)["type"], "int");
  EXPECT_EQ((*levels)["default"], 5);
  EXPECT_EQ((*levels)["min"], 2);
  EXPECT_EQ((*levels)["max"], 1001);
  EXPECT_TRUE((*levels)["choices"].empty());
  EXPECT_FALSE((*levels)["doc"].get<std::string>().empty());
  EXPECT_EQ((*levels)["origin"], "ours");
  EXPECT_TRUE(Named((*grid)["options"], "batch"));
  EXPECT_TRUE(Named((*random)["options"], "batch"));
  const nlohmann::json* max_evaluations = Named((*random)["options"], "max_evaluations");
  ASSERT_TRUE(max_evaluations);
  EXPECT_TRUE((*max_evaluations)["max"].is_null());
  EXPECT_TRUE(Named(j["evaluators"], "eye"));
}

TEST(ListCommandTest, JsonShowsThePluginsOfEqbenchPluginPath) {
  const ListRun run = List("--json", (kTestPluginDir / "faulty").string());
  ASSERT_EQ(run.status, 0) << run.err;
  const auto j = nlohmann::json::parse(run.out);
  const nlohmann::json* faulty = Named(j["plugins"], "faulty");
  ASSERT_TRUE(faulty) << run.out;
  const nlohmann::json* fault = Named((*faulty)["options"], "fault");
  ASSERT_TRUE(fault);
  EXPECT_EQ((*fault)["type"], "string");
  EXPECT_EQ((*fault)["default"], "none");
  EXPECT_EQ((*fault)["choices"][1], "throw_in_constructor");
  EXPECT_TRUE(Named(j["plugins"], "grid"));
}

TEST(ListCommandTest, TextShowsEveryOptionOnALine) {
  const ListRun run = List("");
  ASSERT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.out.find("  grid "), std::string::npos) << run.out;
  std::istringstream lines(run.out);
  bool levels_line = false;
  for (std::string line; std::getline(lines, line);) {
    if (line.find("levels") == std::string::npos || line.find("[2, 1001]") == std::string::npos) continue;
    levels_line = true;
    EXPECT_NE(line.find(" int "), std::string::npos) << line;
    // The origin in its own column before the doc, not the FieldTable's mark at the doc's end.
    EXPECT_NE(line.find(" ours   grid values per parameter"), std::string::npos) << line;
    EXPECT_EQ(line.find("[ours]"), std::string::npos) << line;
  }
  EXPECT_TRUE(levels_line) << run.out;
  EXPECT_NE(run.out.find("evaluators:\n  eye: "), std::string::npos) << run.out;
}

// A refused plugin or folder: exit 2, one line on stderr naming it.
void ExpectOneLineError(const ListRun& run, const std::string& what) {
  EXPECT_EQ(run.status, 2) << run.err;
  EXPECT_EQ(run.err.rfind("eqbench: error: ", 0), 0u) << run.err;
  EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
  EXPECT_NE(run.err.find(what), std::string::npos) << "expected '" << what << "' in: " << run.err;
}

// A folder on EQBENCH_PLUGIN_PATH with one bad file: a text file named like a plugin.
class BadPluginFolder {
 public:
  BadPluginFolder() : path_(fs::temp_directory_path() / ("eqbench-list-bad-" + std::to_string(getpid()))) {
    fs::create_directories(path_);
    std::ofstream(path_ / "libeqbench_plugin_bad.so") << "this is a text file, not a shared library\n";
  }
  ~BadPluginFolder() { fs::remove_all(path_); }
  std::string path() const { return path_.string(); }
  std::string file() const { return (fs::canonical(path_) / "libeqbench_plugin_bad.so").string(); }

 private:
  fs::path path_;
};

TEST(ListCommandTest, ABadFileIsOneWarningLineAndTheGoodPluginsAreListed) {
  const BadPluginFolder bad;
  for (const std::string args : {"", "--json"}) {
    SCOPED_TRACE(args);
    const ListRun run = List(args, bad.path());
    EXPECT_EQ(run.status, 0) << run.err;
    EXPECT_EQ(run.err.rfind("eqbench list: warning: " + bad.file() + ": cannot load: ", 0), 0u) << run.err;
    EXPECT_EQ(std::count(run.err.begin(), run.err.end(), '\n'), 1) << run.err;
    if (args.empty()) {
      EXPECT_NE(run.out.find("  grid "), std::string::npos) << run.out;
      EXPECT_NE(run.out.find("1 file(s) refused"), std::string::npos) << run.out;
    } else {
      const auto j = nlohmann::json::parse(run.out);
      EXPECT_TRUE(Named(j["plugins"], "grid"));
      ASSERT_EQ(j["problems"].size(), 1u);
      EXPECT_EQ(j["problems"][0]["file"], bad.file());
    }
  }
}

TEST(ListCommandTest, StrictMakesABadFileAnError) {
  const BadPluginFolder bad;
  const ListRun run = List("--strict", bad.path());
  ExpectOneLineError(run, bad.file() + ": cannot load: ");
  EXPECT_TRUE(run.out.empty()) << run.out;
  // Without a bad file --strict lists as usual.
  EXPECT_EQ(List("--strict").status, 0);
}

TEST(ListCommandTest, APluginOfAnotherAbiIsAWarningOrWithStrictAnError) {
  const std::string folder = (kTestPluginDir / "wrong_abi").string();
  const ListRun run = List("--json", folder);
  EXPECT_EQ(run.status, 0) << run.err;
  EXPECT_NE(run.err.find("wrong_abi.so: built for eqbench plugin ABI"), std::string::npos) << run.err;
  EXPECT_TRUE(Named(nlohmann::json::parse(run.out)["plugins"], "grid"));
  ExpectOneLineError(List("--json --strict", folder), "wrong_abi.so: built for eqbench plugin ABI");
}

TEST(ListCommandTest, AMissingPluginFolderIsAOneLineError) {
  ExpectOneLineError(List("", "/nonexistent/plugins"), "/nonexistent/plugins: no such plugin folder");
}

}  // namespace
