// SPDX-License-Identifier: MIT
// Unit under test: execute_program (CLEVR 1.0 semantics plus curio's positional functions)
// and the CLEVR question reader it is checked with.
#include <curio/clevr/executor.hpp>

#include <gtest/gtest.h>

#include <initializer_list>
#include <memory>
#include <string>
#include <vector>

#include <curio/core/question_io.hpp>
#include <curio/core/scene_io.hpp>
#include <curio/core/schema_io.hpp>
#include <curio/errors.hpp>
#include <curio/spatial.hpp>

namespace curio {
namespace {

// ---- helpers ----------------------------------------------------------------------------

std::shared_ptr<const AttributeSchema> tiny_schema() {
  auto s = std::make_shared<AttributeSchema>();
  s->name = "tiny";
  s->concepts = {{"size", {"small", "large"}},
                 {"color", {"red", "blue", "green"}},
                 {"material", {"rubber", "metal"}},
                 {"shape", {"cube", "sphere", "cylinder"}}};
  s->noun = 3;
  return s;
}

void add(Scene& scene, const std::vector<std::string>& states, Box box = {}, bool has_box = true) {
  SceneObject o;
  o.box = box;
  o.has_box = has_box;
  for (int a = 0; a < scene.schema->num_concepts(); ++a)
    o.states.push_back(scene.schema->concepts[a].index_of(states[a]));
  scene.objects.push_back(o);
}

void relate_by_boxes(Scene& scene) {
  std::vector<Box> boxes;
  for (const auto& o : scene.objects) boxes.push_back(o.box);
  scene.relationships = relationships_from_boxes(boxes);
}

// Four objects; box centres (x, y) and bottoms:
//   0 small red rubber cube       centre (10, 110),  bottom 120   left-most
//   1 large blue metal sphere     centre (60, 70),   bottom 90    farthest
//   2 small red metal cylinder    centre (110, 160), bottom 170   closest
//   3 large green rubber cube     centre (170, 80),  bottom 100   right-most
Scene tiny_scene() {
  Scene s;
  s.schema = tiny_schema();
  s.width = 200;
  s.height = 200;
  add(s, {"small", "red", "rubber", "cube"}, {0, 100, 20, 120});
  add(s, {"large", "blue", "metal", "sphere"}, {40, 50, 80, 90});
  add(s, {"small", "red", "metal", "cylinder"}, {100, 150, 120, 170});
  add(s, {"large", "green", "rubber", "cube"}, {150, 60, 190, 100});
  relate_by_boxes(s);
  return s;
}

/// Builds programs tersely: node("filter_color", {0}, {"red"}).
ProgramNode node(const std::string& f, std::vector<int> in = {}, std::vector<std::string> v = {}) {
  return {f, std::move(in), std::move(v)};
}

std::string run(const Program& p, const Scene& s) { return execute_program(p, s).text(); }

/// The what() of the curio::Error that executing `p` throws ("" when none is thrown).
std::string error_of(const Program& p, const Scene& s) {
  try {
    execute_program(p, s);
  } catch (const Error& e) {
    return e.what();
  }
  return "";
}

::testing::AssertionResult contains(const std::string& text, const std::string& part) {
  if (text.find(part) != std::string::npos) return ::testing::AssertionSuccess();
  return ::testing::AssertionFailure() << "'" << text << "' does not contain '" << part << "'";
}

/// scene -> filter_<c>[v] ... -> unique; the unique is the last node.
Program select_unique(std::initializer_list<std::pair<const char*, const char*>> filters) {
  Program p = {node("scene")};
  for (const auto& [c, v] : filters)
    p.push_back(node(std::string("filter_") + c, {static_cast<int>(p.size()) - 1}, {v}));
  p.push_back(node("unique", {static_cast<int>(p.size()) - 1}));
  return p;
}

int last(const Program& p) { return static_cast<int>(p.size()) - 1; }

// ---- CLEVR functions on a hand-made scene --------------------------------------------------

TEST(ExecutorTest, SceneAndCount) {
  const Scene s = tiny_scene();
  EXPECT_EQ(run({node("scene"), node("count", {0})}, s), "4");
}

TEST(ExecutorTest, FilterEveryConcept) {
  const Scene s = tiny_scene();
  EXPECT_EQ(run({node("scene"), node("filter_color", {0}, {"red"}), node("count", {1})}, s), "2");
  EXPECT_EQ(run({node("scene"), node("filter_size", {0}, {"large"}), node("count", {1})}, s), "2");
  EXPECT_EQ(run({node("scene"), node("filter_material", {0}, {"metal"}), node("count", {1})}, s),
            "2");
  EXPECT_EQ(run({node("scene"), node("filter_shape", {0}, {"cylinder"}), node("count", {1})}, s),
            "1");
  // Chained filters narrow: red and metal is object 2 only.
  EXPECT_EQ(run({node("scene"), node("filter_color", {0}, {"red"}),
                 node("filter_material", {1}, {"metal"}), node("count", {2})},
                s),
            "1");
}

TEST(ExecutorTest, ExistGivesYesOrNo) {
  const Scene s = tiny_scene();
  EXPECT_EQ(run({node("scene"), node("filter_color", {0}, {"green"}), node("exist", {1})}, s),
            "yes");
  Program none = {node("scene"), node("filter_color", {0}, {"green"}),
                  node("filter_shape", {1}, {"sphere"}), node("exist", {2})};
  EXPECT_EQ(run(none, s), "no");
}

TEST(ExecutorTest, QueryEveryConceptSetsConceptAndState) {
  const Scene s = tiny_scene();
  Program p = select_unique({{"shape", "sphere"}});
  p.push_back(node("query_color", {last(p)}));
  const Answer a = execute_program(p, s);
  EXPECT_EQ(a.kind, ReplyKind::answer);
  EXPECT_EQ(a.value, "blue");
  EXPECT_EQ(a.concept_index, 1);
  EXPECT_EQ(a.state, 1);
  for (const auto& [query, want] : std::vector<std::pair<std::string, std::string>>{
           {"query_size", "large"}, {"query_material", "metal"}, {"query_shape", "sphere"}}) {
    Program q = select_unique({{"shape", "sphere"}});
    q.push_back(node(query, {last(q)}));
    EXPECT_EQ(run(q, s), want) << query;
  }
}

TEST(ExecutorTest, NonQueryAnswersHaveNoConcept) {
  const Answer a = execute_program({node("scene"), node("count", {0})}, tiny_scene());
  EXPECT_EQ(a.concept_index, -1);
  EXPECT_EQ(a.state, -1);
}

TEST(ExecutorTest, UniqueOnEmptySetIsInvalid) {
  Program p = select_unique({{"color", "green"}, {"shape", "sphere"}});
  p.push_back(node("query_size", {last(p)}));
  const Answer a = execute_program(p, tiny_scene());
  EXPECT_EQ(a.kind, ReplyKind::invalid_question);
  EXPECT_EQ(a.text(), "invalid_question");
  EXPECT_EQ(a.value, "");
}

TEST(ExecutorTest, UniqueOnSeveralIsAmbiguous) {
  Program p = select_unique({{"color", "red"}});
  p.push_back(node("query_shape", {last(p)}));
  const Answer a = execute_program(p, tiny_scene());
  EXPECT_EQ(a.kind, ReplyKind::ambiguous_question);
  EXPECT_EQ(a.text(), "ambiguous_question");
}

TEST(ExecutorTest, FirstFailingUniqueDecides) {
  const Scene s = tiny_scene();
  // Node 2 sees the two red objects (ambiguous), node 5 the blue cubes (none: invalid).
  Program ambiguous_first = {node("scene"),
                             node("filter_color", {0}, {"red"}),
                             node("unique", {1}),
                             node("filter_color", {0}, {"blue"}),
                             node("filter_shape", {3}, {"cube"}),
                             node("unique", {4}),
                             node("equal_object", {2, 5})};
  EXPECT_EQ(execute_program(ambiguous_first, s).kind, ReplyKind::ambiguous_question);
  // The same two selections in the other order: the invalid one now comes first.
  Program invalid_first = {node("scene"),
                           node("filter_color", {0}, {"blue"}),
                           node("filter_shape", {1}, {"cube"}),
                           node("unique", {2}),
                           node("filter_color", {0}, {"red"}),
                           node("unique", {4}),
                           node("equal_object", {3, 5})};
  EXPECT_EQ(execute_program(invalid_first, s).kind, ReplyKind::invalid_question);
  // List order decides even when the failing unique feeds the second input.
  Program by_list_order = {node("scene"),
                           node("filter_color", {0}, {"red"}),
                           node("unique", {1}),
                           node("filter_color", {0}, {"blue"}),
                           node("filter_shape", {3}, {"cube"}),
                           node("unique", {4}),
                           node("equal_object", {5, 2})};
  EXPECT_EQ(execute_program(by_list_order, s).kind, ReplyKind::ambiguous_question);
}

TEST(ExecutorTest, RelateReadsSceneRelationshipsInClevrOrder) {
  const Scene s = tiny_scene();
  // relationships[left][2] lists the objects that are left OF object 2: centres x < 110.
  Program p = select_unique({{"shape", "cylinder"}});
  p.push_back(node("relate", {last(p)}, {"left"}));
  p.push_back(node("count", {last(p)}));
  EXPECT_EQ(run(p, s), "2");
  // Right of the cylinder is only the green cube; behind it (smaller bottom) all three others.
  for (const auto& [rel, want] : std::vector<std::pair<std::string, std::string>>{
           {"right", "green"}, {"front", "invalid_question"}}) {
    Program q = select_unique({{"shape", "cylinder"}});
    q.push_back(node("relate", {last(q)}, {rel}));
    q.push_back(node("unique", {last(q)}));
    q.push_back(node("query_color", {last(q)}));
    EXPECT_EQ(run(q, s), want) << rel;
  }
  Program behind = select_unique({{"shape", "cylinder"}});
  behind.push_back(node("relate", {last(behind)}, {"behind"}));
  behind.push_back(node("count", {last(behind)}));
  EXPECT_EQ(run(behind, s), "3");

  // The table is used as given, not recomputed from boxes: claim that only object 3 is
  // behind object 0 (the boxes say objects 1 and 3).
  Scene edited = s;
  edited.relationships[static_cast<int>(Relation::behind)][0] = {3};
  Program q = select_unique({{"color", "red"}, {"shape", "cube"}});
  q.push_back(node("relate", {last(q)}, {"behind"}));
  q.push_back(node("unique", {last(q)}));
  q.push_back(node("query_color", {last(q)}));
  EXPECT_EQ(run(q, s), "ambiguous_question");
  EXPECT_EQ(run(q, edited), "green");
}

TEST(ExecutorTest, UnionAndIntersect) {
  const Scene s = tiny_scene();
  // red {0, 2}, cube {0, 3}: union {0, 2, 3}, intersection {0}.
  Program base = {node("scene"), node("filter_color", {0}, {"red"}),
                  node("filter_shape", {0}, {"cube"})};
  Program u = base;
  u.push_back(node("union", {1, 2}));
  u.push_back(node("count", {3}));
  EXPECT_EQ(run(u, s), "3");
  Program i = base;
  i.push_back(node("intersect", {1, 2}));
  i.push_back(node("unique", {3}));
  i.push_back(node("query_size", {4}));
  EXPECT_EQ(run(i, s), "small");
}

TEST(ExecutorTest, SameExcludesTheObjectItself) {
  const Scene s = tiny_scene();
  // Object 0 (small red rubber cube): the other red thing is object 2, the other cube 3.
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"same_color", "cylinder"}, {"same_shape", "cube"}, {"same_material", "cube"}};
  for (const auto& [same, want] : cases) {
    Program p = select_unique({{"color", "red"}, {"shape", "cube"}});
    p.push_back(node(same, {last(p)}));
    p.push_back(node("unique", {last(p)}));
    p.push_back(node("query_shape", {last(p)}));
    EXPECT_EQ(run(p, s), want) << same;
  }
  Program size = select_unique({{"color", "red"}, {"shape", "cube"}});
  size.push_back(node("same_size", {last(size)}));
  size.push_back(node("count", {last(size)}));
  EXPECT_EQ(run(size, s), "1");  // object 2; object 0 itself is not counted
  // A state nobody else has gives the empty set.
  Program alone = select_unique({{"shape", "sphere"}});
  alone.push_back(node("same_color", {last(alone)}));
  alone.push_back(node("exist", {last(alone)}));
  EXPECT_EQ(run(alone, s), "no");
}

TEST(ExecutorTest, EqualAttribute) {
  const Scene s = tiny_scene();
  // Cylinder (red) vs sphere (blue), and cylinder vs red cube (both red).
  auto compare = [&](const char* other_color, const char* other_shape) {
    Program p = select_unique({{"shape", "cylinder"}});
    p.push_back(node("query_color", {last(p)}));
    const int first = last(p);
    const int start = static_cast<int>(p.size());
    p.push_back(node("scene"));
    p.push_back(node("filter_color", {start}, {other_color}));
    p.push_back(node("filter_shape", {start + 1}, {other_shape}));
    p.push_back(node("unique", {start + 2}));
    p.push_back(node("query_color", {start + 3}));
    p.push_back(node("equal_color", {first, start + 4}));
    return run(p, s);
  };
  EXPECT_EQ(compare("blue", "sphere"), "no");
  EXPECT_EQ(compare("red", "cube"), "yes");
}

TEST(ExecutorTest, IntegerComparisons) {
  const Scene s = tiny_scene();
  // count(red) = 2, count(cube) = 2, count(sphere) = 1.
  auto cmp = [&](const char* f, const char* a, const char* b) {
    return run({node("scene"), node("filter_color", {0}, {a}), node("count", {1}),
                node("filter_shape", {0}, {b}), node("count", {3}), node(f, {2, 4})},
               s);
  };
  EXPECT_EQ(cmp("equal_integer", "red", "cube"), "yes");
  EXPECT_EQ(cmp("equal_integer", "red", "sphere"), "no");
  EXPECT_EQ(cmp("greater_than", "red", "sphere"), "yes");
  EXPECT_EQ(cmp("greater_than", "red", "cube"), "no");
  EXPECT_EQ(cmp("less_than", "blue", "cube"), "yes");
  EXPECT_EQ(cmp("less_than", "red", "cube"), "no");
}

TEST(ExecutorTest, EqualObject) {
  const Scene s = tiny_scene();
  // The sphere and the only blue thing are the same object; the sphere and the cylinder are not.
  Program same = {node("scene"),       node("filter_shape", {0}, {"sphere"}),
                  node("unique", {1}), node("filter_color", {0}, {"blue"}),
                  node("unique", {3}), node("equal_object", {2, 4})};
  EXPECT_EQ(run(same, s), "yes");
  Program different = same;
  different[3] = node("filter_shape", {0}, {"cylinder"});
  EXPECT_EQ(run(different, s), "no");
}

// ---- positional functions ------------------------------------------------------------------

TEST(ExecutorTest, PositionalFunctionsPickTheExtremes) {
  const Scene s = tiny_scene();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"leftmost", "red"}, {"rightmost", "green"}, {"closest", "red"}, {"farthest", "blue"}};
  for (const auto& [f, color] : cases) {
    Program p = {node("scene"), node(f, {0}), node("unique", {1}), node("query_color", {2})};
    EXPECT_EQ(run(p, s), color) << f;
  }
  // closest is object 2 (the cylinder), leftmost object 0 (the cube).
  EXPECT_EQ(
      run({node("scene"), node("closest", {0}), node("unique", {1}), node("query_shape", {2})}, s),
      "cylinder");
  EXPECT_EQ(
      run({node("scene"), node("leftmost", {0}), node("unique", {1}), node("query_shape", {2})}, s),
      "cube");
}

TEST(ExecutorTest, PositionalFunctionsWorkOnTheInputSetOnly) {
  const Scene s = tiny_scene();
  // Among the large things (1 and 3) the left-most is the sphere, though object 0 is further left.
  Program p = {node("scene"), node("filter_size", {0}, {"large"}), node("leftmost", {1}),
               node("unique", {2}), node("query_shape", {3})};
  EXPECT_EQ(run(p, s), "sphere");
  // The filter can also come after: leftmost of everything, then "is it large?" -> none.
  Program q = {node("scene"), node("leftmost", {0}), node("filter_size", {1}, {"large"}),
               node("unique", {2}), node("query_shape", {3})};
  EXPECT_EQ(run(q, s), "invalid_question");
  // An empty input stays empty.
  Program e = {node("scene"), node("filter_color", {0}, {"green"}),
               node("filter_shape", {1}, {"sphere"}), node("rightmost", {2}), node("count", {3})};
  EXPECT_EQ(run(e, s), "0");
}

TEST(ExecutorTest, PositionalTiesKeepEveryMember) {
  Scene s;
  s.schema = tiny_schema();
  // Objects 0 and 1 share the left-most centre x (10) and objects 1 and 2 the largest bottom.
  add(s, {"small", "red", "rubber", "cube"}, {0, 0, 20, 50});
  add(s, {"large", "blue", "metal", "sphere"}, {5, 60, 15, 90});
  add(s, {"small", "green", "metal", "cylinder"}, {100, 70, 120, 90});
  relate_by_boxes(s);
  EXPECT_EQ(run({node("scene"), node("leftmost", {0}), node("count", {1})}, s), "2");
  EXPECT_EQ(
      run({node("scene"), node("leftmost", {0}), node("unique", {1}), node("query_color", {2})}, s),
      "ambiguous_question");
  EXPECT_EQ(run({node("scene"), node("closest", {0}), node("count", {1})}, s), "2");
  EXPECT_EQ(
      run({node("scene"), node("farthest", {0}), node("unique", {1}), node("query_color", {2})}, s),
      "red");
  // A filter can break the tie.
  EXPECT_EQ(run({node("scene"), node("leftmost", {0}), node("filter_color", {1}, {"blue"}),
                 node("unique", {2}), node("query_shape", {3})},
                s),
            "sphere");
}

TEST(ExecutorTest, ClosestToPicksTheNearestOtherMember) {
  const Scene s = tiny_scene();
  // From object 0 (centre (10, 110)): object 1 is 64.0 away, object 2 111.8, object 3 162.8.
  Program p = select_unique({{"color", "red"}, {"shape", "cube"}});
  const int ref = last(p);
  p.push_back(node("scene"));
  p.push_back(node("closest_to", {last(p), ref}));
  p.push_back(node("unique", {last(p)}));
  p.push_back(node("query_shape", {last(p)}));
  EXPECT_EQ(run(p, s), "sphere");  // object 0 itself (distance 0) is not a candidate
  // Restricted to the things right of object 2 (only object 3).
  Program q = select_unique({{"shape", "cylinder"}});
  const int cyl = last(q);
  q.push_back(node("relate", {cyl}, {"right"}));
  q.push_back(node("closest_to", {last(q), cyl}));
  q.push_back(node("unique", {last(q)}));
  q.push_back(node("query_color", {last(q)}));
  EXPECT_EQ(run(q, s), "green");
}

TEST(ExecutorTest, ClosestToTiesKeepAll) {
  Scene s;
  s.schema = tiny_schema();
  // Objects 1 and 2 are both 50 px from object 0's centre (100, 100); object 3 is farther.
  add(s, {"small", "red", "rubber", "cube"}, {90, 90, 110, 110});
  add(s, {"large", "blue", "metal", "sphere"}, {140, 90, 160, 110});
  add(s, {"small", "green", "metal", "cylinder"}, {40, 90, 60, 110});
  add(s, {"large", "green", "rubber", "cube"}, {190, 190, 210, 210});
  relate_by_boxes(s);
  Program p = select_unique({{"color", "red"}});
  const int ref = last(p);
  p.push_back(node("scene"));
  p.push_back(node("closest_to", {last(p), ref}));
  p.push_back(node("count", {last(p)}));
  EXPECT_EQ(run(p, s), "2");
  Program u = p;
  u.back() = node("unique", {last(u) - 1});
  u.push_back(node("query_size", {last(u)}));
  EXPECT_EQ(run(u, s), "ambiguous_question");
}

TEST(ExecutorTest, PositionalFunctionsNeedBoxes) {
  Scene s = tiny_scene();
  s.objects[2].has_box = false;
  const std::string msg = error_of({node("scene"), node("leftmost", {0}), node("count", {1})}, s);
  EXPECT_TRUE(contains(msg, "program node 1 (leftmost)")) << msg;
  EXPECT_TRUE(contains(msg, "object 2")) << msg;
  // Non-positional programs still run on the same scene.
  EXPECT_EQ(run({node("scene"), node("count", {0})}, s), "4");
}

TEST(ExecutorTest, ManyObjectsCrossWordBoundaries) {
  // 130 objects exercise sets wider than one 64-bit word.
  Scene s;
  s.schema = tiny_schema();
  for (int k = 0; k < 130; ++k) {
    const double x = 1000.0 - k;  // object 129 is the left-most
    add(s, {k % 2 ? "large" : "small", k % 3 == 0 ? "red" : "blue", "rubber", "cube"},
        {x, 0, x + 1, 1 + 0.5 * k});
  }
  relate_by_boxes(s);
  // Multiples of 3 in 0..129: 44.
  EXPECT_EQ(run({node("scene"), node("filter_color", {0}, {"red"}), node("count", {1})}, s), "44");
  EXPECT_EQ(run({node("scene"), node("count", {0})}, s), "130");
  Program left = {node("scene"), node("leftmost", {0}), node("unique", {1}),
                  node("query_size", {2})};
  EXPECT_EQ(run(left, s), "large");  // 129 is odd
  // Object 129 also has the largest bottom (the closest), and every other object lies right
  // of it.
  Program right_of = {node("scene"), node("closest", {0}), node("unique", {1}),
                      node("relate", {2}, {"right"}), node("count", {3})};
  EXPECT_EQ(run(right_of, s), "129");
  Program same = {node("scene"), node("leftmost", {0}), node("unique", {1}),
                  node("same_color", {2}), node("count", {3})};
  EXPECT_EQ(run(same, s), "43");  // 129 is red (a multiple of 3): the 43 other red objects
}

TEST(ExecutorTest, GenericOverTheSchema) {
  // An ARID-like schema: a concept named "object" makes equal_object ambiguous by name; the
  // input types decide.
  auto schema = std::make_shared<AttributeSchema>();
  schema->name = "arid_like";
  schema->concepts = {{"object", {"mug", "apple"}}, {"color", {"white", "green"}}};
  Scene s;
  s.schema = schema;
  add(s, {"mug", "white"}, {0, 0, 10, 10});
  add(s, {"apple", "green"}, {20, 0, 30, 10});
  add(s, {"mug", "green"}, {40, 0, 50, 10});
  relate_by_boxes(s);
  EXPECT_EQ(run({node("scene"), node("filter_object", {0}, {"mug"}), node("count", {1})}, s), "2");
  Program apple = {node("scene"), node("filter_color", {0}, {"green"}), node("leftmost", {1}),
                   node("unique", {2}), node("query_object", {3})};
  EXPECT_EQ(run(apple, s), "apple");
  const Answer a = execute_program(apple, s);
  EXPECT_EQ(a.concept_index, 0);
  EXPECT_EQ(a.state, 1);
  // Two attribute values of concept "object": equal_object compares categories.
  Program categories = {node("scene"),
                        node("leftmost", {0}),
                        node("unique", {1}),
                        node("query_object", {2}),
                        node("rightmost", {0}),
                        node("unique", {4}),
                        node("query_object", {5}),
                        node("equal_object", {3, 6})};
  EXPECT_EQ(run(categories, s), "yes");  // both mugs
  // Two Objects: equal_object compares identities.
  Program identities = {node("scene"),       node("leftmost", {0}),
                        node("unique", {1}), node("rightmost", {0}),
                        node("unique", {3}), node("equal_object", {2, 4})};
  EXPECT_EQ(run(identities, s), "no");
  // CLEVR's concepts do not exist here.
  EXPECT_TRUE(contains(
      error_of({node("scene"), node("filter_shape", {0}, {"cube"}), node("count", {1})}, s),
      "no concept 'shape'"));
}

TEST(ExecutorTest, RepeatedCallsGiveTheSameAnswers) {
  // The executor reuses per-thread buffers; a long program followed by short ones, on scenes of
  // different sizes, must not see stale values.
  const Scene small = tiny_scene();
  Scene big;
  big.schema = tiny_schema();
  for (int k = 0; k < 70; ++k)
    add(big, {"small", "red", "rubber", "cube"}, {1.0 * k, 0, k + 1.0, 1});
  relate_by_boxes(big);
  const Program count_red = {node("scene"), node("filter_color", {0}, {"red"}), node("count", {1})};
  for (int rep = 0; rep < 3; ++rep) {
    EXPECT_EQ(run(count_red, big), "70");
    EXPECT_EQ(run(count_red, small), "2");
  }
}

// ---- malformed programs ---------------------------------------------------------------------

TEST(ExecutorTest, MalformedProgramsThrowNamingTheNode) {
  const Scene s = tiny_scene();
  struct Case {
    Program program;
    std::string want;
  };
  const std::vector<Case> cases = {
      {{node("scene"), node("frobnicate", {0})}, "program node 1 (frobnicate): unknown function"},
      {{node("scene"), node("filter_colour", {0}, {"red"}), node("count", {1})},
       "program node 1 (filter_colour): unknown function: schema 'tiny' has no concept 'colour'"},
      {{node("scene"), node("count", {0, 0})}, "program node 1 (count): takes 1 input, got 2"},
      {{node("scene", {}), node("union", {0})}, "program node 1 (union): takes 2 inputs, got 1"},
      {{node("scene"), node("count", {1})},
       "program node 1 (count): input 1 is not an earlier node"},
      {{node("scene"), node("count", {-1})},
       "program node 1 (count): input -1 is not an earlier node"},
      {{node("scene"), node("filter_color", {0}, {"pink"}), node("count", {1})},
       "program node 1 (filter_color): 'pink' is not a color (states: red, blue, green)"},
      {{node("scene"), node("filter_color", {0}), node("count", {1})},
       "program node 1 (filter_color): takes 1 value input, got 0"},
      {{node("scene", {}, {"x"}), node("count", {0})},
       "program node 0 (scene): takes 0 value inputs, got 1"},
      {{node("scene"), node("unique", {0}), node("relate", {1}, {"above"}), node("count", {2})},
       "program node 2 (relate): 'above' is not a relation"},
      {{node("scene"), node("unique", {0}), node("count", {1})},
       "program node 2 (count): input 0 (node 1, unique) is an Object, expected an ObjectSet"},
      {{node("scene"), node("query_color", {0})},
       "program node 1 (query_color): input 0 (node 0, scene) is an ObjectSet, expected an "
       "Object"},
      {{node("scene"), node("count", {0}), node("exist", {0}), node("less_than", {1, 2})},
       "program node 3 (less_than): input 1 (node 2, exist) is a Bool, expected an Integer"},
      {{node("scene"), node("unique", {0}), node("query_color", {1}), node("query_shape", {1}),
        node("equal_color", {2, 3})},
       "program node 4 (equal_color): input 1 (node 3, query_shape) is a shape, expected a "
       "color"},
      {{node("scene"), node("filter_color", {0}, {"red"})},
       "program node 1 (filter_color): the last node gives an ObjectSet"},
      {{node("scene"), node("closest_to", {0, 0}), node("count", {1})},
       "program node 1 (closest_to): input 1 (node 0, scene) is an ObjectSet, expected an "
       "Object"},
  };
  for (const Case& c : cases) {
    const std::string msg = error_of(c.program, s);
    EXPECT_TRUE(contains(msg, c.want)) << program_to_string(c.program);
  }
  EXPECT_TRUE(contains(error_of({}, s), "empty program"));
}

TEST(ExecutorTest, MalformedAfterAFailedUniqueStillThrows) {
  // The unique at node 2 fails (two red things) before the bad node 4 is reached; the program
  // is malformed whatever the scene, so it must throw, not answer ambiguous_question.
  Program p = {node("scene"), node("filter_color", {0}, {"red"}), node("unique", {1}),
               node("query_color", {2}), node("count", {3})};
  const std::string msg = error_of(p, tiny_scene());
  EXPECT_TRUE(contains(msg, "program node 4 (count)")) << msg;
}

TEST(ExecutorTest, SceneWithoutSchemaOrWithBadTablesThrows) {
  Scene s = tiny_scene();
  Scene no_schema = s;
  no_schema.schema = nullptr;
  EXPECT_TRUE(contains(error_of({node("scene"), node("count", {0})}, no_schema), "no schema"));
  Scene no_relations = s;
  for (auto& table : no_relations.relationships) table.clear();
  Program p = select_unique({{"shape", "sphere"}});
  p.push_back(node("relate", {last(p)}, {"left"}));
  p.push_back(node("count", {last(p)}));
  EXPECT_TRUE(contains(error_of(p, no_relations), "program node 3 (relate)"));
  EXPECT_EQ(run(p, s), "1");
}

// ---- CLEVR question files -------------------------------------------------------------------

TEST(QuestionIoTest, ReadsGeneratorLayoutAndNativeAnswers) {
  const std::string text = R"({"questions": [
    {"image_index": 3, "program": [{"type": "scene", "inputs": [], "side_inputs": []},
                                   {"type": "filter_color", "inputs": [0],
                                    "side_inputs": ["red"], "_output": [1, 2]},
                                   {"type": "exist", "inputs": [1]}],
     "answer": true},
    {"question_index": 7, "image_index": 4, "image_filename": "x.png", "question": "How many?",
     "program": [{"function": "scene"}, {"function": "count", "inputs": [0]}], "answer": 3}
  ]})";
  const auto qs = parse_question_json(text, "gen.json");
  ASSERT_EQ(qs.size(), 2u);
  EXPECT_EQ(qs[0].question_index, 0);  // defaults to the position
  EXPECT_EQ(qs[0].image_index, 3);
  EXPECT_EQ(qs[0].answer, "yes");
  ASSERT_EQ(qs[0].program.size(), 3u);
  EXPECT_EQ(qs[0].program[1], (ProgramNode{"filter_color", {0}, {"red"}}));
  EXPECT_EQ(qs[1].question_index, 7);
  EXPECT_EQ(qs[1].image_filename, "x.png");
  EXPECT_EQ(qs[1].question, "How many?");
  EXPECT_EQ(qs[1].answer, "3");
  EXPECT_EQ(program_to_string(qs[1].program), "count(scene())");
}

TEST(QuestionIoTest, LocatedErrors) {
  auto error = [](const std::string& text) {
    try {
      parse_question_json(text, "q.json");
    } catch (const ConfigError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(R"({"questions": [{"image_index": 1, "program": [{"inputs": []}]}]})"),
            "q.json: questions[0].program[0]: missing field 'function' (or 'type')");
  EXPECT_EQ(error(R"({"questions": [{"image_index": 1, "program": [{"function": "scene"},
                {"function": "count", "inputs": [1]}]}]})"),
            "q.json: questions[0].program[1].inputs[0]: input 1 is not an earlier node (this is "
            "node 1)");
  EXPECT_EQ(error(R"({"questions": [{"image_index": "1", "program": []}]})"),
            "q.json: questions[0].image_index: expected an integer, got string");
  EXPECT_EQ(error(R"({"questions": [{"image_index": 1, "program": [{"function": "scene",
                "value_inputs": [3]}]}]})"),
            "q.json: questions[0].program[0].value_inputs[0]: expected a string, got number");
  EXPECT_EQ(error("{\"questions\": [\n  {\"image_index\": 1,]}"),
            "q.json:2:21: syntax error while parsing object key - unexpected ']'; expected "
            "string literal");
}

// ---- real CLEVR data ------------------------------------------------------------------------

const std::string kClevrData = CURIO_TEST_DATA_DIR;

TEST(ExecutorClevrTest, AnswersAllZeroHopValQuestionsExactly) {
  const auto schema = load_schema("clevr");
  const SceneFile scenes = read_scene_file(kClevrData + "/clevr-questions/val_scenes.json", schema);
  ASSERT_EQ(scenes.scenes.size(), 54u);
  const auto questions =
      read_question_file(kClevrData + "/clevr-questions/val_zero_hop_questions.json");
  ASSERT_EQ(questions.size(), 75u);
  int checked = 0;
  for (const ClevrQuestion& q : questions) {
    const Scene* scene = nullptr;
    for (const Scene& s : scenes.scenes)
      if (s.image_index == q.image_index) scene = &s;
    ASSERT_NE(scene, nullptr) << "question " << q.question_index;
    ASSERT_FALSE(q.answer.empty());
    const Answer a = execute_program(q.program, *scene);
    EXPECT_EQ(a.kind, ReplyKind::answer) << q.question;
    EXPECT_EQ(a.value, q.answer) << "question " << q.question_index << ": " << q.question << " "
                                 << program_to_string(q.program);
    ++checked;
  }
  EXPECT_EQ(checked, 75);
}

TEST(ExecutorClevrTest, LoadsRealTrainScenes) {
  const auto schema = load_schema("clevr");
  const SceneFile file = read_scene_file(kClevrData + "/clevr-real/scenes.json", schema);
  ASSERT_EQ(file.scenes.size(), 30u);
  int objects = 0;
  for (const Scene& s : file.scenes) {
    objects += s.num_objects();
    EXPECT_EQ(run({node("scene"), node("count", {0})}, s), std::to_string(s.num_objects()));
    // CLEVR's margin (0.4) exceeds its relation epsilon (0.2): every ordered pair stands in
    // exactly one of left/right and one of front/behind.
    for (int i = 0; i < s.num_objects(); ++i) {
      EXPECT_EQ(s.related(i, Relation::left).size() + s.related(i, Relation::right).size(),
                static_cast<std::size_t>(s.num_objects() - 1));
      EXPECT_EQ(s.related(i, Relation::front).size() + s.related(i, Relation::behind).size(),
                static_cast<std::size_t>(s.num_objects() - 1));
    }
    for (const SceneObject& o : s.objects) {
      EXPECT_TRUE(o.has_position);
      EXPECT_FALSE(o.has_box);  // CLEVR files carry no boxes
    }
  }
  EXPECT_EQ(objects, 175);
  EXPECT_EQ(file.scenes[0].image_index, 5);
  EXPECT_EQ(file.scenes[0].image_filename, "CLEVR_train_000005.png");
}

// Hand-written programs of the other CLEVR families on CLEVR_val_000031 (image_index 31).
// The scene JSON lists (index: size color material shape):
//   0 small yellow rubber sphere   1 small blue rubber cube    2 large blue metal cylinder
//   3 small red rubber cylinder    4 large gray metal cube     5 small green rubber cube
//   6 small green rubber sphere    7 small cyan rubber cylinder
// and, from its "relationships" (relationships[R][i] = the objects that are R of i):
//   left[3] = [1, 2, 5, 7], left[4] = [0, 1, 2, 3, 5, 6, 7], right[6] = [0, 4],
//   behind[3] = [1], front[1] = [0, 2, 3, 4, 5, 6, 7].
// Each expected answer below is worked out from these lists in its comment.
class ExecutorValScene31Test : public ::testing::Test {
 protected:
  void SetUp() override {
    const SceneFile file =
        read_scene_file(kClevrData + "/clevr-questions/val_scenes.json", load_schema("clevr"));
    for (const Scene& s : file.scenes)
      if (s.image_index == 31) scene_ = s;
    ASSERT_EQ(scene_.num_objects(), 8);
  }
  std::string ask(const Program& p) { return run(p, scene_); }
  Scene scene_;
};

TEST_F(ExecutorValScene31Test, OneHop) {
  // "How many things are left of the gray cube?" gray cube = 4 (the only gray thing);
  // left[4] has 7 entries.
  EXPECT_EQ(
      ask({node("scene"), node("filter_color", {0}, {"gray"}), node("filter_shape", {1}, {"cube"}),
           node("unique", {2}), node("relate", {3}, {"left"}), node("count", {4})}),
      "7");
  // "What shape is the large metal thing left of the small red cylinder?" red cylinder = 3;
  // left[3] = [1, 2, 5, 7]; of those only 2 is large and metal: a cylinder.
  EXPECT_EQ(
      ask({node("scene"), node("filter_size", {0}, {"small"}), node("filter_color", {1}, {"red"}),
           node("filter_shape", {2}, {"cylinder"}), node("unique", {3}),
           node("relate", {4}, {"left"}), node("filter_size", {5}, {"large"}),
           node("filter_material", {6}, {"metal"}), node("unique", {7}), node("query_shape", {8})}),
      "cylinder");
  // "What color is the sphere right of the green sphere?" green sphere = 6; right[6] = [0, 4];
  // the sphere among them is 0: yellow.
  EXPECT_EQ(ask({node("scene"), node("filter_color", {0}, {"green"}),
                 node("filter_shape", {1}, {"sphere"}), node("unique", {2}),
                 node("relate", {3}, {"right"}), node("filter_shape", {4}, {"sphere"}),
                 node("unique", {5}), node("query_color", {6})}),
            "yellow");
  // "What material is the sphere in front of the blue cube?" blue cube = 1; front[1] holds
  // both spheres 0 and 6: ambiguous.
  EXPECT_EQ(ask({node("scene"), node("filter_color", {0}, {"blue"}),
                 node("filter_shape", {1}, {"cube"}), node("unique", {2}),
                 node("relate", {3}, {"front"}), node("filter_shape", {4}, {"sphere"}),
                 node("unique", {5}), node("query_material", {6})}),
            "ambiguous_question");
  // "What size is the large thing behind the red cylinder?" behind[3] = [1], which is small.
  EXPECT_EQ(ask({node("scene"), node("filter_color", {0}, {"red"}), node("unique", {1}),
                 node("relate", {2}, {"behind"}), node("filter_size", {3}, {"large"}),
                 node("unique", {4}), node("query_size", {5})}),
            "invalid_question");
}

TEST_F(ExecutorValScene31Test, SameRelate) {
  // "How many other things are the same size as the gray cube?" 4 is large; the other large
  // thing is 2 only.
  EXPECT_EQ(
      ask({node("scene"), node("filter_color", {0}, {"gray"}), node("filter_shape", {1}, {"cube"}),
           node("unique", {2}), node("same_size", {3}), node("count", {4})}),
      "1");
  // "What color is the other thing with the same shape as the yellow sphere?" spheres are 0
  // and 6; without 0 itself that is 6: green.
  EXPECT_EQ(ask({node("scene"), node("filter_color", {0}, {"yellow"}),
                 node("filter_shape", {1}, {"sphere"}), node("unique", {2}),
                 node("same_shape", {3}), node("unique", {4}), node("query_color", {5})}),
            "green");
  // "Is there another cylinder of the same material as the large cylinder?" large cylinder = 2
  // (metal); the other metal thing is 4, a cube: no.
  EXPECT_EQ(
      ask({node("scene"), node("filter_size", {0}, {"large"}),
           node("filter_shape", {1}, {"cylinder"}), node("unique", {2}), node("same_material", {3}),
           node("filter_shape", {4}, {"cylinder"}), node("exist", {5})}),
      "no");
  // "How many other things have the same color as the small rubber cube behind the red
  // cylinder?" behind[3] = [1] (blue); the other blue thing is 2.
  EXPECT_EQ(ask({node("scene"), node("filter_color", {0}, {"red"}),
                 node("filter_shape", {1}, {"cylinder"}), node("unique", {2}),
                 node("relate", {3}, {"behind"}), node("filter_shape", {4}, {"cube"}),
                 node("unique", {5}), node("same_color", {6}), node("count", {7})}),
            "1");
}

TEST_F(ExecutorValScene31Test, CompareInteger) {
  // Cubes: 1, 4, 5 (3); spheres: 0, 6 (2). "Are there more cubes than spheres?" yes.
  EXPECT_EQ(ask({node("scene"), node("filter_shape", {0}, {"cube"}), node("count", {1}),
                 node("scene"), node("filter_shape", {3}, {"sphere"}), node("count", {4}),
                 node("greater_than", {2, 5})}),
            "yes");
  // Rubber: 0, 1, 3, 5, 6, 7 (6); metal: 2, 4 (2). "Fewer rubber things than metal?" no.
  EXPECT_EQ(ask({node("scene"), node("filter_material", {0}, {"rubber"}), node("count", {1}),
                 node("scene"), node("filter_material", {3}, {"metal"}), node("count", {4}),
                 node("less_than", {2, 5})}),
            "no");
  // Small cylinders: 3, 7 (2); green things: 5, 6 (2). "Equal number?" yes.
  EXPECT_EQ(ask({node("scene"), node("filter_size", {0}, {"small"}),
                 node("filter_shape", {1}, {"cylinder"}), node("count", {2}), node("scene"),
                 node("filter_color", {4}, {"green"}), node("count", {5}),
                 node("equal_integer", {3, 6})}),
            "yes");
}

TEST_F(ExecutorValScene31Test, SingleOrAndSingleAnd) {
  // "How many things are cyan or large?" cyan {7} or large {2, 4}: 3.
  EXPECT_EQ(ask({node("scene"), node("filter_color", {0}, {"cyan"}), node("scene"),
                 node("filter_size", {2}, {"large"}), node("union", {1, 3}), node("count", {4})}),
            "3");
  // "How many things are cubes or rubber?" {1, 4, 5} or {0, 1, 3, 5, 6, 7}: 7 (1 and 5 once).
  EXPECT_EQ(
      ask({node("scene"), node("filter_shape", {0}, {"cube"}), node("scene"),
           node("filter_material", {2}, {"rubber"}), node("union", {1, 3}), node("count", {4})}),
      "7");
  // "How many small things are also cylinders?" small {0, 1, 3, 5, 6, 7} and cylinders
  // {2, 3, 7}: {3, 7}.
  EXPECT_EQ(
      ask({node("scene"), node("filter_size", {0}, {"small"}), node("scene"),
           node("filter_shape", {2}, {"cylinder"}), node("intersect", {1, 3}), node("count", {4})}),
      "2");
  // "Is the cube behind the red cylinder the same color as the large cylinder?" behind[3] = [1]
  // (blue cube); the large cylinder 2 is blue: yes.
  EXPECT_EQ(ask({node("scene"), node("filter_color", {0}, {"red"}), node("unique", {1}),
                 node("relate", {2}, {"behind"}), node("filter_shape", {3}, {"cube"}),
                 node("unique", {4}), node("query_color", {5}), node("scene"),
                 node("filter_size", {7}, {"large"}), node("filter_shape", {8}, {"cylinder"}),
                 node("unique", {9}), node("query_color", {10}), node("equal_color", {6, 11})}),
            "yes");
}

}  // namespace
}  // namespace curio
