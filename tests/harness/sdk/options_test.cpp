// Options schema and validation: every refusal is one precise line naming the key.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "eqbench/sdk/options.hpp"

namespace {

using namespace eqbench::sdk;

OptionsSchema GridLikeSchema() {
  return {IntOption("levels", 5, 2, 64, "grid values per parameter"),
          DoubleOption("tolerance", 1e-3, 0.0, std::nullopt, "stall threshold"),
          DoubleOption("weight", 0.5, std::nullopt, 1.0, "a weight"),
          BoolOption("verbose", false, "log every step"),
          StringOption("algorithm", "GN_DIRECT_L", {"GN_DIRECT_L", "LN_BOBYQA"}, "NLopt algorithm"),
          StringOption("label", "", {}, "free text")};
}

// The error ValidateOptions gives for `values` (and that it gives one).
std::string RefusalOf(const OptionValues& values, const OptionsSchema& schema = GridLikeSchema()) {
  std::string error;
  EXPECT_FALSE(ValidateOptions(schema, values, &error).has_value());
  EXPECT_EQ(error.find('\n'), std::string::npos) << error;
  return error;
}

std::string SchemaRefusalOf(const OptionSpec& spec) {
  std::string error;
  EXPECT_FALSE(ValidateSchema({spec}, &error));
  return error;
}

TEST(OptionsTest, DefaultsFillWhatIsNotGiven) {
  std::string error;
  const auto options = ValidateOptions(GridLikeSchema(), {{"levels", std::int64_t{7}}}, &error);
  ASSERT_TRUE(options) << error;
  EXPECT_EQ(options->GetInt("levels"), 7);
  EXPECT_EQ(options->GetDouble("tolerance"), 1e-3);
  EXPECT_FALSE(options->GetBool("verbose"));
  EXPECT_EQ(options->GetString("algorithm"), "GN_DIRECT_L");
  EXPECT_EQ(options->values().size(), GridLikeSchema().size());
}

TEST(OptionsTest, AnIntegerIsAcceptedForADouble) {
  std::string error;
  const auto options = ValidateOptions(GridLikeSchema(), {{"tolerance", std::int64_t{2}}}, &error);
  ASSERT_TRUE(options) << error;
  EXPECT_EQ(options->GetDouble("tolerance"), 2.0);
}

TEST(OptionsTest, UnknownKeyIsRefusedWithTheKnownOnes) {
  EXPECT_EQ(RefusalOf({{"lvls", std::int64_t{3}}}),
            "unknown option 'lvls' (options: levels, tolerance, weight, verbose, algorithm, label)");
  EXPECT_EQ(RefusalOf({{"x", true}}, {}), "unknown option 'x' (this plugin has no options)");
}

TEST(OptionsTest, WrongTypeIsRefused) {
  EXPECT_EQ(RefusalOf({{"levels", 2.5}}), "option 'levels': 2.5 is a double, not an int");
  EXPECT_EQ(RefusalOf({{"levels", 5.0}}), "option 'levels': 5 is a double, not an int");
  EXPECT_EQ(RefusalOf({{"verbose", std::string("yes")}}), "option 'verbose': \"yes\" is a string, not a bool");
  EXPECT_EQ(RefusalOf({{"algorithm", std::int64_t{1}}}), "option 'algorithm': 1 is an int, not a string");
  EXPECT_EQ(RefusalOf({{"tolerance", true}}), "option 'tolerance': true is a bool, not a double");
}

TEST(OptionsTest, OutOfRangeIsRefusedWithTheRange) {
  EXPECT_EQ(RefusalOf({{"levels", std::int64_t{1}}}), "option 'levels': 1 is outside [2, 64]");
  EXPECT_EQ(RefusalOf({{"levels", std::int64_t{65}}}), "option 'levels': 65 is outside [2, 64]");
  EXPECT_EQ(RefusalOf({{"tolerance", -0.5}}), "option 'tolerance': -0.5 is below the minimum 0");
  EXPECT_EQ(RefusalOf({{"weight", 1.25}}), "option 'weight': 1.25 is above the maximum 1");
  EXPECT_EQ(RefusalOf({{"tolerance", std::numeric_limits<double>::quiet_NaN()}}),
            "option 'tolerance': nan is not a finite number");
  EXPECT_EQ(RefusalOf({{"weight", -std::numeric_limits<double>::infinity()}}),
            "option 'weight': -inf is not a finite number");
}

TEST(OptionsTest, BoundsAreInclusive) {
  std::string error;
  EXPECT_TRUE(ValidateOptions(GridLikeSchema(), {{"levels", std::int64_t{2}}, {"weight", 1.0}}, &error)) << error;
  EXPECT_TRUE(ValidateOptions(GridLikeSchema(), {{"levels", std::int64_t{64}}, {"tolerance", 0.0}}, &error)) << error;
}

TEST(OptionsTest, UnknownChoiceIsRefusedWithTheChoices) {
  EXPECT_EQ(RefusalOf({{"algorithm", std::string("GN_ISRES")}}),
            "option 'algorithm': \"GN_ISRES\" is not one of \"GN_DIRECT_L\", \"LN_BOBYQA\"");
  std::string error;
  EXPECT_TRUE(ValidateOptions(GridLikeSchema(), {{"label", std::string("anything")}}, &error)) << error;
}

TEST(OptionsTest, ReadingAnotherTypeOrNameThrows) {
  std::string error;
  const auto options = ValidateOptions(GridLikeSchema(), {}, &error);
  ASSERT_TRUE(options) << error;
  EXPECT_THROW(options->GetDouble("levels"), std::invalid_argument);
  EXPECT_THROW(options->GetInt("nope"), std::invalid_argument);
  try {
    options->GetString("levels");
    ADD_FAILURE() << "GetString on an int option did not throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "option 'levels' is not a string");
  }
}

TEST(OptionsTest, ValuesAreWrittenAsInAnExperimentFile) {
  EXPECT_EQ(OptionValueText(std::int64_t{-3}), "-3");
  EXPECT_EQ(OptionValueText(0.1), "0.1");
  EXPECT_EQ(OptionValueText(1e-8), "1e-08");
  EXPECT_EQ(OptionValueText(1e6), "1000000");
  EXPECT_EQ(OptionValueText(true), "true");
  EXPECT_EQ(OptionValueText(std::string("GN_DIRECT_L")), "\"GN_DIRECT_L\"");
}

// A Python optimizer's: a script (a file) and a class, both required, and a string with a default.
OptionsSchema ScriptSchema() {
  return {FileOption("script", "the Python file"), RequiredStringOption("class", "the class in the script"),
          StringOption("args", "{}", {}, "keyword arguments")};
}

TEST(OptionsTest, AFileOptionIsANonEmptyStringReadAsAFile) {
  std::string error;
  const auto options =
      ValidateOptions(ScriptSchema(), {{"script", std::string("opt.py")}, {"class", std::string("Opt")}}, &error);
  ASSERT_TRUE(options) << error;
  EXPECT_EQ(options->GetFile("script"), "opt.py");
  EXPECT_EQ(options->GetString("class"), "Opt");
  EXPECT_EQ(options->GetString("args"), "{}");
  EXPECT_EQ(RefusalOf({{"script", std::string()}, {"class", std::string("Opt")}}, ScriptSchema()),
            "option 'script': \"\" names no file");
  EXPECT_EQ(RefusalOf({{"script", std::int64_t{5}}, {"class", std::string("Opt")}}, ScriptSchema()),
            "option 'script': 5 is an int, not a file");
}

TEST(OptionsTest, ARequiredOptionMustBeGiven) {
  EXPECT_EQ(RefusalOf({{"class", std::string("Opt")}}, ScriptSchema()), "option 'script' is required (a file)");
  EXPECT_EQ(RefusalOf({{"script", std::string("opt.py")}}, ScriptSchema()), "option 'class' is required (a string)");
  EXPECT_EQ(RefusalOf({}, ScriptSchema()), "option 'script' is required (a file)");
}

TEST(SchemaTest, TheExampleSchemaIsValid) {
  std::string error;
  EXPECT_TRUE(ValidateSchema(GridLikeSchema(), &error)) << error;
}

TEST(SchemaTest, MalformedSchemasAreRefusedNamingTheOption) {
  EXPECT_EQ(SchemaRefusalOf(IntOption("Levels", 5, 2, 64, "doc")),
            "option 'Levels': the name must be lower-case letters, digits and '_', starting with a letter");
  EXPECT_EQ(SchemaRefusalOf(IntOption("2d", 5, 2, 64, "doc")),
            "option '2d': the name must be lower-case letters, digits and '_', starting with a letter");
  EXPECT_EQ(SchemaRefusalOf(IntOption("levels", 5, 2, 64, "")), "option 'levels': the doc must be one non-empty line");
  EXPECT_EQ(SchemaRefusalOf(IntOption("levels", 5, 2, 64, "two\nlines")),
            "option 'levels': the doc must be one non-empty line");
  EXPECT_EQ(SchemaRefusalOf(IntOption("levels", 5, 64, 2, "doc")), "option 'levels': min 64 is above max 2");
  EXPECT_EQ(SchemaRefusalOf(IntOption("levels", 1, 2, 64, "doc")), "option 'levels': default 1 is outside [2, 64]");
  EXPECT_EQ(SchemaRefusalOf(StringOption("algorithm", "X", {"A", "B"}, "doc")),
            "option 'algorithm': default \"X\" is not one of \"A\", \"B\"");
  EXPECT_EQ(SchemaRefusalOf({"verbose", OptionType::kBool, false, 0.0, 1.0, {}, "doc"}),
            "option 'verbose': min and max apply to numbers only");
  EXPECT_EQ(SchemaRefusalOf({"levels", OptionType::kInt, std::int64_t{5}, {}, {}, {"a"}, "doc"}),
            "option 'levels': choices apply to strings only");
  EXPECT_EQ(SchemaRefusalOf({"levels", OptionType::kInt, 5.0, {}, {}, {}, "doc"}),
            "option 'levels': default 5 is a double, not an int");
  EXPECT_EQ(SchemaRefusalOf({"script", OptionType::kFile, std::string("opt.py"), {}, {}, {}, "doc"}),
            "option 'script': a file option must be required (a default file would name no experiment's file)");
  EXPECT_EQ(SchemaRefusalOf({"class", OptionType::kString, std::int64_t{1}, {}, {}, {}, "doc", true}),
            "option 'class': default 1 is not a string");
  EXPECT_EQ(SchemaRefusalOf({"script", OptionType::kFile, std::string(), {}, {}, {"a.py"}, "doc", true}),
            "option 'script': choices apply to strings only");
  std::string error;
  EXPECT_TRUE(ValidateSchema(ScriptSchema(), &error)) << error;
  EXPECT_FALSE(ValidateSchema({BoolOption("verbose", false, "a"), BoolOption("verbose", true, "b")}, &error));
  EXPECT_EQ(error, "option 'verbose': declared twice");
}

}  // namespace
