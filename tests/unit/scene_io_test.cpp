// SPDX-License-Identifier: MIT
// Unit under test: scene file parsing (curio/core/scene_io.hpp) and its JSON helpers.
#include <curio/core/scene_io.hpp>

#include <gtest/gtest.h>

#include <filesystem>
#include <memory>
#include <string>

#include <curio/errors.hpp>
#include <curio/spatial.hpp>

#include "core/json_util.hpp"

namespace curio {
namespace {

std::shared_ptr<const AttributeSchema> clevr_schema() {
  // Built in code (as in experiments/schemas/clevr.yaml) so these tests need no data files.
  auto s = std::make_shared<AttributeSchema>();
  s->name = "clevr";
  s->concepts = {{"size", {"small", "large"}},
                 {"color", {"gray", "red", "blue", "green", "brown", "purple", "cyan", "yellow"}},
                 {"material", {"rubber", "metal"}},
                 {"shape", {"cube", "sphere", "cylinder"}}};
  s->noun = 3;
  return s;
}

/// `text` with the one occurrence of `from` replaced by `to` (the test fails if it is absent).
std::string edit(std::string text, const std::string& from, const std::string& to) {
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "'" << from << "' not in the fixture";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

/// The ConfigError message parsing `text` raises ("" when it parses).
std::string error_of(const std::string& text) {
  try {
    parse_scene_json(text, "s.json", clevr_schema());
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

// Two objects in CLEVR's layout, with explicit relationships (object 1 is right of and in
// front of object 0).
const char* const kTwoObjects = R"({
  "info": {"split": "val", "version": "1.0"},
  "scenes": [{
    "image_index": 7, "image_filename": "CLEVR_val_000007.png", "split": "val",
    "objects": [
      {"size": "small", "color": "cyan", "material": "metal", "shape": "cube",
       "3d_coords": [1.5, -2.0, 0.35], "rotation": 12.5, "pixel_coords": [100, 120, 11.2]},
      {"size": "large", "color": "yellow", "material": "rubber", "shape": "cylinder",
       "3d_coords": [0.0, 1.0, 0.7], "rotation": 0.0, "pixel_coords": [300, 200, 9.0]}
    ],
    "relationships": {"left": [[], [0]], "right": [[1], []], "behind": [[], [0]],
                      "front": [[1], []]},
    "directions": {}
  }]
})";

TEST(SceneIoTest, ParsesClevrLayout) {
  const SceneFile file = parse_scene_json(kTwoObjects, "s.json", clevr_schema());
  EXPECT_EQ(file.path, "s.json");
  ASSERT_EQ(file.scenes.size(), 1u);
  const Scene& s = file.scenes[0];
  EXPECT_EQ(s.image_index, 7);
  EXPECT_EQ(s.image_filename, "CLEVR_val_000007.png");
  EXPECT_EQ(s.width, 0);  // no image_size anywhere: unknown
  ASSERT_EQ(s.num_objects(), 2);
  EXPECT_EQ(s.schema->name, "clevr");
  EXPECT_EQ(s.objects[0].states, (std::vector<int>{0, 6, 1, 0}));  // small cyan metal cube
  EXPECT_EQ(s.objects[1].states, (std::vector<int>{1, 7, 0, 2}));  // large yellow rubber cyl.
  EXPECT_TRUE(s.objects[0].has_position);
  EXPECT_DOUBLE_EQ(s.objects[0].position[0], 1.5);
  EXPECT_DOUBLE_EQ(s.objects[0].position[2], 0.35);
  EXPECT_DOUBLE_EQ(s.objects[0].rotation, 12.5);
  EXPECT_FALSE(s.objects[0].has_box);
  EXPECT_EQ(s.related(0, Relation::right), std::vector<int>{1});
  EXPECT_EQ(s.related(1, Relation::left), std::vector<int>{0});
  EXPECT_EQ(s.related(0, Relation::front), std::vector<int>{1});
  EXPECT_TRUE(s.related(0, Relation::behind).empty());
}

TEST(SceneIoTest, UnsortedRelationshipListsAreSorted) {
  // Lists given as [1, 0] and [2, 1] come back sorted.
  const std::string three = R"({"scenes": [{"image_index": 1, "image_filename": "a.png",
    "objects": [
      {"size": "small", "color": "red", "material": "metal", "shape": "cube"},
      {"size": "small", "color": "red", "material": "metal", "shape": "cube"},
      {"size": "small", "color": "red", "material": "metal", "shape": "cube"}],
    "relationships": {"left": [[], [0], [1, 0]], "right": [[2, 1], [2], []],
                      "behind": [[], [], []], "front": [[], [], []]}}]})";
  const SceneFile file = parse_scene_json(three, "t.json", clevr_schema());
  EXPECT_EQ(file.scenes[0].related(2, Relation::left), (std::vector<int>{0, 1}));
  EXPECT_EQ(file.scenes[0].related(0, Relation::right), (std::vector<int>{1, 2}));
}

TEST(SceneIoTest, MalformedJsonIsLocatedByLineAndColumn) {
  // Line 3, column 23 is the second comma.
  const std::string text = "{\n  \"scenes\": [\n    {\"image_index\": 1,,}\n  ]\n}";
  try {
    parse_scene_json(text, "bad.json", clevr_schema());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(e.file(), "bad.json");
    EXPECT_EQ(e.line(), 3);
    EXPECT_EQ(e.column(), 23);
    EXPECT_EQ(std::string(e.what()).rfind("bad.json:3:23: syntax error", 0), 0u) << e.what();
    EXPECT_EQ(std::string(e.what()).find("json.exception"), std::string::npos) << e.what();
  }
  // Truncated input: the error is at the end.
  const std::string msg = error_of("{\"scenes\": [\n");
  EXPECT_EQ(msg.rfind("s.json:2:1: ", 0), 0u) << msg;
  EXPECT_NE(msg.find("unexpected end of input"), std::string::npos) << msg;
}

TEST(SceneIoTest, UnknownStateListsTheKnownStates) {
  const std::string text = edit(kTwoObjects, "\"yellow\"", "\"pink\"");
  EXPECT_EQ(error_of(text),
            "s.json: scenes[0].objects[1].color: unknown color 'pink' for schema 'clevr'; known "
            "states: gray, red, blue, green, brown, purple, cyan, yellow");
}

TEST(SceneIoTest, MissingFieldIsNamedWithItsPath) {
  const std::string text = edit(kTwoObjects, "\"shape\": \"cube\"", "\"form\": \"cube\"");
  EXPECT_EQ(error_of(text), "s.json: scenes[0].objects[0]: missing field 'shape'");
  EXPECT_EQ(error_of(R"({"info": {}})"), "s.json: missing field 'scenes'");
  EXPECT_EQ(error_of(R"({"scenes": [{"image_filename": "a.png", "objects": []}]})"),
            "s.json: scenes[0]: missing field 'image_index'");
}

TEST(SceneIoTest, WrongTypesAreNamed) {
  const std::string text = edit(kTwoObjects, "\"cyan\"", "3");
  EXPECT_EQ(error_of(text), "s.json: scenes[0].objects[0].color: expected a string, got number");
  EXPECT_EQ(error_of(R"({"scenes": {}})"), "s.json: scenes: expected an array, got object");
  EXPECT_EQ(error_of(R"([1, 2])"), "s.json: expected an object, got array");
  const std::string coords = edit(kTwoObjects, "[1.5, -2.0, 0.35]", "[1.5, -2.0]");
  EXPECT_EQ(error_of(coords),
            "s.json: scenes[0].objects[0].3d_coords: expected 3 numbers [x, y, z], got 2");
  const std::string index = edit(kTwoObjects, "\"image_index\": 7", "\"image_index\": 7.5");
  EXPECT_EQ(error_of(index), "s.json: scenes[0].image_index: expected an integer, got number 7.5");
}

TEST(SceneIoTest, BadRelationshipsAreRejected) {
  const std::string out_of_range = edit(kTwoObjects, "\"left\": [[], [0]]", "\"left\": [[5], [0]]");
  EXPECT_EQ(error_of(out_of_range),
            "s.json: scenes[0].relationships.left[0][0]: object index 5 out of range (the scene "
            "has 2 objects)");
  const std::string self = edit(kTwoObjects, "\"left\": [[], [0]]", "\"left\": [[], [1]]");
  EXPECT_EQ(error_of(self),
            "s.json: scenes[0].relationships.left[1][0]: object 1 is related to itself");
  const std::string count = edit(kTwoObjects, "\"right\": [[1], []]", "\"right\": [[1]]");
  EXPECT_EQ(error_of(count),
            "s.json: scenes[0].relationships.right: expected one list per object (2), got 1");
  const std::string twice = edit(kTwoObjects, "\"right\": [[1], []]", "\"right\": [[1, 1], []]");
  EXPECT_EQ(error_of(twice), "s.json: scenes[0].relationships.right[0]: object index listed twice");
  const std::string missing = edit(kTwoObjects, "\"front\": [[1], []]", "\"ahead\": [[1], []]");
  EXPECT_EQ(error_of(missing), "s.json: scenes[0].relationships: missing field 'front'");
}

// Three boxed objects, no relationships: derived from the boxes.
const char* const kBoxed = R"({
  "image_size": {"width": 480, "height": 320},
  "scenes": [{
    "image_index": 0, "image_filename": "a.png",
    "objects": [
      {"size": "small", "color": "red", "material": "metal", "shape": "cube",
       "bbox": [10, 100, 50, 140]},
      {"size": "large", "color": "blue", "material": "rubber", "shape": "sphere",
       "bbox": [200, 50, 260, 110]},
      {"size": "small", "color": "gray", "material": "rubber", "shape": "cylinder",
       "bbox": [400, 200, 440, 260]}
    ]
  }, {
    "image_index": 1, "image_filename": "b.png", "image_size": {"width": 64, "height": 48},
    "objects": []
  }]
})";

TEST(SceneIoTest, RelationshipsDerivedFromBoxes) {
  const SceneFile file = parse_scene_json(kBoxed, "b.json", clevr_schema());
  ASSERT_EQ(file.scenes.size(), 2u);
  const Scene& s = file.scenes[0];
  ASSERT_TRUE(s.objects[1].has_box);
  EXPECT_DOUBLE_EQ(s.objects[1].box.x1, 200);
  EXPECT_DOUBLE_EQ(s.objects[1].box.y2, 110);
  // Centres x: 30, 230, 420; bottoms: 140, 110, 260.
  EXPECT_EQ(s.related(1, Relation::left), std::vector<int>{0});
  EXPECT_EQ(s.related(0, Relation::right), (std::vector<int>{1, 2}));
  EXPECT_EQ(s.related(0, Relation::front), std::vector<int>{2});
  EXPECT_EQ(s.related(0, Relation::behind), std::vector<int>{1});
  EXPECT_EQ(s.related(1, Relation::front), (std::vector<int>{0, 2}));
  std::vector<Box> boxes;
  for (const auto& o : s.objects) boxes.push_back(o.box);
  EXPECT_EQ(s.relationships, relationships_from_boxes(boxes));
  // File-level image_size is the default; a scene's own overrides it.
  EXPECT_EQ(s.width, 480);
  EXPECT_EQ(s.height, 320);
  EXPECT_EQ(file.scenes[1].width, 64);
  EXPECT_EQ(file.scenes[1].height, 48);
  EXPECT_EQ(file.scenes[1].num_objects(), 0);
}

TEST(SceneIoTest, NeitherRelationshipsNorBoxesIsAnError) {
  const std::string text = edit(kBoxed, ",\n       \"bbox\": [200, 50, 260, 110]", "");
  EXPECT_EQ(error_of(text),
            "s.json: scenes[0]: no 'relationships' and objects[1] has no 'bbox'; spatial relations "
            "need either relationships or a bbox on every object");
}

TEST(SceneIoTest, BadBoxesAndSizesAreRejected) {
  const std::string flipped = edit(kBoxed, "[10, 100, 50, 140]", "[50, 100, 10, 140]");
  EXPECT_EQ(error_of(flipped), "s.json: scenes[0].objects[0].bbox: expected x1 <= x2 and y1 <= y2");
  const std::string short_box = edit(kBoxed, "[10, 100, 50, 140]", "[10, 100, 50]");
  EXPECT_EQ(error_of(short_box),
            "s.json: scenes[0].objects[0].bbox: expected 4 numbers [x1, y1, x2, y2], got 3");
  const std::string empty = edit(kBoxed, "[10, 100, 50, 140]", "[10, 100, 10, 140]");
  EXPECT_EQ(error_of(empty),
            "s.json: scenes[0].objects[0].bbox: expected a box of positive area "
            "(x1 < x2 and y1 < y2)");
  const std::string outside = edit(kBoxed, "[10, 100, 50, 140]", "[500, 100, 540, 140]");
  EXPECT_EQ(error_of(outside),
            "s.json: scenes[0].objects[0].bbox: expected a box inside the "
            "480x320 image, got [500, 100, 540, 140]");
  const std::string huge = edit(kBoxed, "[10, 100, 50, 140]", "[-1e300, 100, 1e300, 140]");
  EXPECT_EQ(error_of(huge),
            "s.json: scenes[0].objects[0].bbox: expected a box inside the "
            "480x320 image, got [-1e+300, 100, 1e+300, 140]");
  const std::string size = edit(kBoxed, "\"height\": 48", "\"height\": -1");
  EXPECT_EQ(error_of(size), "s.json: scenes[1].image_size.height: expected 0..16384 pixels");
}

TEST(SceneIoTest, DeclaredSchemaMustMatch) {
  const std::string text = edit(kBoxed, "{", "{\"schema\": \"standard\", ");
  EXPECT_EQ(error_of(text),
            "s.json: schema: the file declares schema 'standard' but is read with schema 'clevr'");
  const std::string same = edit(kBoxed, "{", "{\"schema\": \"clevr\", ");
  EXPECT_EQ(error_of(same), "");
}

TEST(SceneIoTest, MissingFileNamesThePath) {
  const std::string path = "/nonexistent/dir/scenes.json";
  try {
    read_scene_file(path, clevr_schema());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_EQ(std::string(e.what()).rfind(path + ": cannot read file: ", 0), 0u) << e.what();
  }
  try {
    read_scene_file(std::filesystem::temp_directory_path().string(), clevr_schema());
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("is a directory"), std::string::npos) << e.what();
  }
}

TEST(SceneIoTest, ReadsTheRealValScenes) {
  const SceneFile file = read_scene_file(
      std::string(CURIO_TEST_DATA_DIR) + "/clevr-questions/val_scenes.json", clevr_schema());
  ASSERT_EQ(file.scenes.size(), 54u);
  int objects = 0;
  for (const Scene& s : file.scenes) objects += s.num_objects();
  EXPECT_EQ(objects, 358);
  // CLEVR_val_000001: object 0 is a small blue metal cylinder; right[0] = [1, 2, 3, 6, 7].
  const Scene& first = file.scenes[0];
  EXPECT_EQ(first.image_index, 1);
  EXPECT_EQ(first.objects[0].states, (std::vector<int>{0, 2, 1, 2}));
  EXPECT_EQ(first.related(0, Relation::right), (std::vector<int>{1, 2, 3, 6, 7}));
}

// ---- json_util ------------------------------------------------------------------------------

TEST(JsonUtilTest, LineColumnCountsFromOne) {
  const std::string text = "ab\ncd\n\nef";
  EXPECT_EQ(json_util::line_column(text, 0), std::make_pair(1, 1));
  EXPECT_EQ(json_util::line_column(text, 2), std::make_pair(1, 3));  // the first '\n'
  EXPECT_EQ(json_util::line_column(text, 3), std::make_pair(2, 1));
  EXPECT_EQ(json_util::line_column(text, 7), std::make_pair(4, 1));
  EXPECT_EQ(json_util::line_column(text, 99), std::make_pair(4, 3));  // clamped to the end
}

TEST(JsonUtilTest, TypedAccessNamesThePath) {
  const auto doc = json_util::parse(R"({"a": [1, 2.0, 2.5, "x", true], "odd key": 1})", "d.json");
  const json_util::Field root(doc, "d.json");
  const json_util::Field a = root.at("a");
  EXPECT_EQ(a.size(), 5u);
  EXPECT_EQ(a[0].get_int(), 1);
  EXPECT_EQ(a[1].get_int(), 2);  // integral floats are accepted
  EXPECT_DOUBLE_EQ(a[2].get_double(), 2.5);
  EXPECT_TRUE(a[4].get_bool());
  EXPECT_EQ(a[3].get_string(), "x");
  auto message = [](auto&& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message([&] { a[3].get_int(); }), "d.json: a[3]: expected an integer, got string");
  EXPECT_EQ(message([&] { a[4].get_string(); }), "d.json: a[4]: expected a string, got boolean");
  EXPECT_EQ(message([&] { a[9]; }), "d.json: a: index 9 out of range (size 5)");
  EXPECT_EQ(message([&] { root.at("odd key").get_string(); }),
            "d.json: [\"odd key\"]: expected a string, got number");
  EXPECT_EQ(message([&] { root.reject_unknown_keys({"a"}); }),
            "d.json: unknown key 'odd key'; known keys: a");
  EXPECT_FALSE(root.find("b").has_value());
  const auto big = json_util::parse("[3000000000]", "n.json");
  EXPECT_EQ(message([&] { json_util::Field(big, "n.json")[0].get_int(); }),
            "n.json: [0]: integer 3000000000 out of range");
}

}  // namespace
}  // namespace curio
