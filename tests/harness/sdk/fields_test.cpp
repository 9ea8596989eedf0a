// FieldTable: the schema and the configuration both come from one table bound to a struct's members.
#include <gtest/gtest.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "eqbench/sdk/fields.hpp"

namespace {

using namespace eqbench::sdk;

enum class Mode { kFast, kCareful };

struct Shared {
  int epochs = 300;
  Mode mode = Mode::kCareful;
};

struct Config {
  Shared shared;
  std::size_t batch = 64;
  double rate = 1e-3;
  bool verbose = false;
  std::string algorithm = "de";
  std::string script;
};

FieldTable<Shared> SharedFields() {
  return FieldTable<Shared>()
      .Int(&Shared::epochs, "epochs", 1, 1000, OptionOrigin::kPaper, "epochs at most")
      .Choice(&Shared::mode, "mode", {{Mode::kFast, "fast"}, {Mode::kCareful, "careful"}}, OptionOrigin::kOurs,
              "how to go");
}

FieldTable<Config> Fields() {
  return FieldTable<Config>()
      .Include(&Config::shared, SharedFields())
      .Int(&Config::batch, "batch", 1, 4096, OptionOrigin::kOurs, "points per call")
      .Double(&Config::rate, "rate", 0.0, 1.0, OptionOrigin::kPaper, "a rate")
      .Bool(&Config::verbose, "verbose", OptionOrigin::kOurs, "log every step")
      .String(&Config::algorithm, "algorithm", {"de", "cmaes"}, OptionOrigin::kOurs, "which one")
      .File(&Config::script, "script", "a script");
}

Options Validated(const OptionValues& values, const OptionsSchema& schema = Fields().Schema()) {
  std::string error;
  std::optional<Options> options = ValidateOptions(schema, values, &error);
  if (!options) throw std::runtime_error(error);
  return *options;
}

TEST(FieldTableTest, SchemaTakesTheStructsDefaultsInTableOrder) {
  const OptionsSchema schema = Fields().Schema();
  std::string error;
  ASSERT_TRUE(ValidateSchema(schema, &error)) << error;
  ASSERT_EQ(schema.size(), 7u);
  const char* names[] = {"epochs", "mode", "batch", "rate", "verbose", "algorithm", "script"};
  for (std::size_t i = 0; i < schema.size(); ++i) EXPECT_EQ(schema[i].name, names[i]);
  EXPECT_EQ(schema[0].default_value, OptionValue(std::int64_t{300}));
  EXPECT_EQ(schema[0].type, OptionType::kInt);
  EXPECT_EQ(schema[0].min, 1.0);
  EXPECT_EQ(schema[0].max, 1000.0);
  EXPECT_EQ(schema[1].default_value, OptionValue(std::string("careful")));
  EXPECT_EQ(schema[1].choices, (std::vector<std::string>{"fast", "careful"}));
  EXPECT_EQ(schema[2].default_value, OptionValue(std::int64_t{64}));
  EXPECT_EQ(schema[3].default_value, OptionValue(1e-3));
  EXPECT_EQ(schema[4].default_value, OptionValue(false));
  EXPECT_EQ(schema[5].default_value, OptionValue(std::string("de")));
  EXPECT_EQ(schema[6].type, OptionType::kFile);
  EXPECT_TRUE(schema[6].required);
  EXPECT_EQ(schema[0].doc, "epochs at most [paper]");
  EXPECT_EQ(schema[1].doc, "how to go [ours]");
  EXPECT_EQ(schema[6].doc, "a script");  // required: no default, no origin
}

TEST(FieldTableTest, SplitOriginReadsTheMarkBack) {
  EXPECT_EQ(SplitOrigin("epochs at most [paper]").doc, "epochs at most");
  EXPECT_EQ(SplitOrigin("epochs at most [paper]").origin, OptionOrigin::kPaper);
  EXPECT_EQ(SplitOrigin(WithOrigin("a rate", OptionOrigin::kOurs)).origin, OptionOrigin::kOurs);
  EXPECT_EQ(SplitOrigin("a doc of an SDK schema").origin, OptionOrigin::kUnstated);
  EXPECT_EQ(SplitOrigin("a doc of an SDK schema").doc, "a doc of an SDK schema");
  EXPECT_EQ(SplitOrigin("[ours] in front is text").origin, OptionOrigin::kUnstated);
}

TEST(FieldTableTest, OtherDefaultsGiveOtherSchemaDefaults) {
  Config defaults;
  defaults.shared.mode = Mode::kFast;
  defaults.rate = 0.5;
  const OptionsSchema schema = Fields().Schema(defaults);
  EXPECT_EQ(schema[1].default_value, OptionValue(std::string("fast")));
  EXPECT_EQ(schema[3].default_value, OptionValue(0.5));
}

TEST(FieldTableTest, ReadSetsEveryMemberFromTheOptions) {
  const Config config = Fields().Read(Validated({{"epochs", std::int64_t{7}},
                                                 {"mode", std::string("fast")},
                                                 {"batch", std::int64_t{3}},
                                                 {"rate", 0.25},
                                                 {"verbose", true},
                                                 {"algorithm", std::string("cmaes")},
                                                 {"script", std::string("/tmp/a.py")}}));
  EXPECT_EQ(config.shared.epochs, 7);
  EXPECT_EQ(config.shared.mode, Mode::kFast);
  EXPECT_EQ(config.batch, 3u);
  EXPECT_EQ(config.rate, 0.25);
  EXPECT_TRUE(config.verbose);
  EXPECT_EQ(config.algorithm, "cmaes");
  EXPECT_EQ(config.script, "/tmp/a.py");
}

TEST(FieldTableTest, ReadOfTheDefaultsGivesTheDefaults) {
  Config defaults;
  defaults.batch = 9;
  const Config config =
      Fields().Read(Validated({{"script", std::string("x.py")}}, Fields().Schema(defaults)), defaults);
  EXPECT_EQ(config.batch, 9u);
  EXPECT_EQ(config.shared.epochs, 300);
  EXPECT_EQ(config.shared.mode, Mode::kCareful);
  EXPECT_EQ(config.algorithm, "de");
}

TEST(FieldTableTest, SetOriginFindsTheMemberThroughIncludeAndRefusesOneNotInTheTable) {
  FieldTable<Config> fields = Fields();
  fields.SetOrigin(OptionOrigin::kOurs, &Config::shared, &Shared::epochs);
  fields.SetOrigin(OptionOrigin::kPaper, &Config::batch);
  const OptionsSchema schema = fields.Schema();
  EXPECT_EQ(SplitOrigin(schema[0].doc).origin, OptionOrigin::kOurs);
  EXPECT_EQ(SplitOrigin(schema[2].doc).origin, OptionOrigin::kPaper);
  EXPECT_EQ(SplitOrigin(schema[3].doc).origin, OptionOrigin::kPaper);  // the others keep theirs
  FieldTable<Config> without_rate = FieldTable<Config>().Include(&Config::shared, SharedFields());
  EXPECT_THROW(without_rate.SetOrigin(OptionOrigin::kOurs, &Config::rate), std::logic_error);
}

TEST(FieldTableTest, AnEnumDefaultWithoutANameIsAnErrorOfThePlugin) {
  const auto only_fast =
      FieldTable<Shared>().Choice(&Shared::mode, "mode", {{Mode::kFast, "fast"}}, OptionOrigin::kOurs, "how to go");
  EXPECT_THROW(only_fast.Schema(), std::logic_error);  // the default kCareful has no name
}

}  // namespace
