// SPDX-License-Identifier: MIT
// A plug-in's parameters declared once (curio/param_table.hpp): the specs the host checks and
// the members configure() sets come from one table, the defaults from the members.
#include <string>

#include <gtest/gtest.h>

#include <curio/param_table.hpp>

namespace {

struct Owner {
  bool flag = true;
  int count = 3;
  double rate = 0.25;
  std::string name = "x";
  std::string file;
  curio::ParamTable params;
  Owner() {
    params.boolean("flag", &flag, "a switch")
        .integer("count", &count, "how many", 1, 9)
        .number("rate", &rate, "a probability", 0, 1)
        .text("name", &name, "a word")
        .path("file", &file, "a file", /*required=*/true);
  }
};

curio::ParamValue value(curio::ParamType type, const std::string& text, double number = 0,
                        bool boolean = false) {
  curio::ParamValue v;
  v.type = type;
  v.text = text;
  v.number = number;
  v.integer = static_cast<int64_t>(number);
  v.boolean = boolean;
  v.where = "f.yaml:3:7";
  return v;
}

curio::PluginConfig config(double rate, int count) {
  curio::PluginConfig c;
  c.plugin_name = "owner";
  c.values["flag"] = value(curio::ParamType::boolean, "false", 0, false);
  c.values["count"] = value(curio::ParamType::integer, std::to_string(count), count);
  c.values["rate"] = value(curio::ParamType::number, "r", rate);
  c.values["name"] = value(curio::ParamType::string, "word");
  c.values["file"] = value(curio::ParamType::path, "/abs/file");
  return c;
}

TEST(ParamTable, TheSpecsComeInOrderWithTheMembersInitialValuesAsDefaults) {
  const Owner o;
  const std::vector<curio::ParamSpec> specs = o.params.specs();
  ASSERT_EQ(specs.size(), 5u);
  EXPECT_EQ(specs[0].name, "flag");
  EXPECT_EQ(specs[0].type, curio::ParamType::boolean);
  EXPECT_EQ(specs[0].default_value, "true");
  EXPECT_EQ(specs[1].default_value, "3");
  EXPECT_EQ(specs[1].type, curio::ParamType::integer);
  EXPECT_EQ(specs[2].default_value, "0.25");
  EXPECT_EQ(specs[3].default_value, "x");
  EXPECT_TRUE(specs[4].required);
  EXPECT_EQ(specs[4].type, curio::ParamType::path);
  EXPECT_EQ(specs[2].doc, "a probability");
}

TEST(ParamTable, ConfigureSetsEveryMember) {
  Owner o;
  o.params.configure(config(0.75, 7));
  EXPECT_FALSE(o.flag);
  EXPECT_EQ(o.count, 7);
  EXPECT_EQ(o.rate, 0.75);
  EXPECT_EQ(o.name, "word");
  EXPECT_EQ(o.file, "/abs/file");
}

TEST(ParamTable, AValueOutsideItsRangeIsRefusedAtItsPlace) {
  auto message = [](double rate, int count) {
    Owner o;
    try {
      o.params.configure(config(rate, count));
    } catch (const curio::ConfigError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_EQ(message(1.5, 3), "f.yaml:3:7: params.rate: must lie in [0, 1]");
  EXPECT_EQ(message(0.5, 10), "f.yaml:3:7: params.count: must lie in [1, 9]");
  EXPECT_EQ(message(0.5, 9), "accepted");
}

TEST(ParamTable, AParamReadWithTheWrongGetterIsStillAnError) {
  Owner o;
  curio::PluginConfig c = config(0.5, 3);
  c.values["rate"] = value(curio::ParamType::boolean, "true", 0, true);  // declared number
  EXPECT_THROW(o.params.configure(c), curio::ConfigError);
}

enum class Shape { round, square, star };

struct Chooser {
  Shape shape = Shape::square;
  std::string unit = "cm";
  curio::ParamTable params;
  Chooser() {
    params.choice("shape", &shape, "a form",
                  {{"round", Shape::round}, {"square", Shape::square}, {"star", Shape::star}});
    params.choice("unit", &unit, "a length", {"cm", "in"});
  }
};

// A choice names its words; its default is the word of the member's initial value.
TEST(ParamTable, AChoiceTakesItsWordsOnly) {
  Chooser o;
  const std::vector<curio::ParamSpec> specs = o.params.specs();
  EXPECT_EQ(specs[0].type, curio::ParamType::string);
  EXPECT_EQ(specs[0].default_value, "square");
  EXPECT_EQ(specs[1].default_value, "cm");
  curio::PluginConfig c;
  c.plugin_name = "chooser";
  c.values["shape"] = value(curio::ParamType::string, "star");
  c.values["unit"] = value(curio::ParamType::string, "in");
  o.params.configure(c);
  EXPECT_EQ(o.shape, Shape::star);
  EXPECT_EQ(o.unit, "in");
  c.values["shape"] = value(curio::ParamType::string, "oval");
  try {
    o.params.configure(c);
    ADD_FAILURE() << "shape: oval was accepted";
  } catch (const curio::ConfigError& e) {
    EXPECT_EQ(std::string(e.what()),
              "f.yaml:3:7: params.shape: expected round, square or star, got 'oval'");
  }
  c.values["shape"] = value(curio::ParamType::string, "round");
  c.values["unit"] = value(curio::ParamType::string, "mm");
  EXPECT_THROW(o.params.configure(c), curio::ConfigError);
}

}  // namespace
