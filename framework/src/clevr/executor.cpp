// SPDX-License-Identifier: MIT
// core/executor.cpp: CLEVR 1.0 program execution on a ground-truth scene (plus curio's
// positional functions).
//
// Every ObjectSet a CLEVR function produces is sorted by object index (scene is 0..n-1,
// filters keep order, relate lists, union/intersect and same_* are sorted), so a set is stored
// as a bitset: one row of ceil(n / 64) words per node in a thread-local pool that only grows.
// After warm-up a call allocates nothing but the answer string.
//
// The whole program is type-checked even after a unique() has failed, so a malformed program
// throws on every scene, not only on those where execution gets that far.
//
// Decisions beyond CLEVR:
// - closest_to(set, object) leaves the object itself out of the candidates (as same_* does),
//   so "the thing closest to X" never answers X; ties (equal centre distance) keep all.
// - equal_object compares two Objects, unless the schema has a concept named "object" (ARID)
//   and the inputs are attribute values: then it is that concept's equal_<c> (likewise a
//   concept named "integer").
// - positional functions and closest_to need a box on every object of the scene; relate needs
//   one relationship list per object. Either missing throws curio::Error.
#include <curio/clevr/executor.hpp>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include <curio/errors.hpp>
#include <curio/spatial.hpp>

namespace curio {

namespace {

enum class Type : std::uint8_t { object_set, object, integer, boolean, attribute };

const char* type_name(Type t) {
  switch (t) {
    case Type::object_set: return "an ObjectSet";
    case Type::object: return "an Object";
    case Type::integer: return "an Integer";
    case Type::boolean: return "a Bool";
    case Type::attribute: return "an attribute value";
  }
  return "?";
}

enum class Op : std::uint8_t {
  scene,
  filter,
  unique,
  relate,
  set_union,
  set_intersect,
  count,
  exist,
  query,
  same,
  equal_attribute,
  equal_integer,
  less_than,
  greater_than,
  equal_object,
  leftmost,
  rightmost,
  closest,
  farthest,
  closest_to
};

struct Signature {
  int num_inputs;
  Type inputs[2];
  int num_values;
  Type output;
};

Signature signature(Op op) {
  using T = Type;
  switch (op) {
    case Op::scene: return {0, {}, 0, T::object_set};
    case Op::filter: return {1, {T::object_set}, 1, T::object_set};
    case Op::unique: return {1, {T::object_set}, 0, T::object};
    case Op::relate: return {1, {T::object}, 1, T::object_set};
    case Op::set_union:
    case Op::set_intersect: return {2, {T::object_set, T::object_set}, 0, T::object_set};
    case Op::count: return {1, {T::object_set}, 0, T::integer};
    case Op::exist: return {1, {T::object_set}, 0, T::boolean};
    case Op::query: return {1, {T::object}, 0, T::attribute};
    case Op::same: return {1, {T::object}, 0, T::object_set};
    case Op::equal_attribute: return {2, {T::attribute, T::attribute}, 0, T::boolean};
    case Op::equal_integer:
    case Op::less_than:
    case Op::greater_than: return {2, {T::integer, T::integer}, 0, T::boolean};
    case Op::equal_object: return {2, {T::object, T::object}, 0, T::boolean};
    case Op::leftmost:
    case Op::rightmost:
    case Op::closest:
    case Op::farthest: return {1, {T::object_set}, 0, T::object_set};
    case Op::closest_to: return {2, {T::object_set, T::object}, 0, T::object_set};
  }
  return {0, {}, 0, T::object_set};
}

/// A node's output. Sets live in the word pool at row `node`; everything else is `scalar`
/// (object index, integer, 0/1, or state index of concept `concept_index`).
struct Value {
  Type type = Type::object_set;
  int concept_index = -1;
  int scalar = 0;
};

struct Scratch {
  std::vector<Value> values;
  std::vector<std::uint64_t> words;
};

Scratch& scratch() {
  // One per thread: oracles run in several folds at once, and reuse keeps calls
  // allocation-free.
  thread_local Scratch s;
  return s;
}

[[noreturn]] void fail(int index, const ProgramNode& node, const std::string& message) {
  throw Error("program node " + std::to_string(index) + " (" + node.function + "): " + message);
}

std::string concept_list(const AttributeSchema& schema) {
  std::string out;
  for (int a = 0; a < schema.num_concepts(); ++a) out += (a ? ", " : "") + schema.concepts[a].name;
  return out;
}

struct Resolved {
  Op op;
  int concept_index = -1;
};

/// Maps a function name to its operation; `first_input` (may be null) settles equal_<x> when x
/// is both a built-in (integer, object) and a schema concept. Names are compared as
/// string_views (length first), since this runs for every node of every question.
Resolved resolve(int index, const ProgramNode& node, const AttributeSchema& schema,
                 const Value* first_input) {
  const std::string_view f = node.function;
  struct Family {
    std::string_view prefix;
    Op op;
  };
  static constexpr Family families[] = {{"filter_", Op::filter},
                                        {"query_", Op::query},
                                        {"same_", Op::same},
                                        {"equal_", Op::equal_attribute}};
  for (const Family& fam : families) {
    if (f.size() <= fam.prefix.size() || f.substr(0, fam.prefix.size()) != fam.prefix) continue;
    const std::string_view name = f.substr(fam.prefix.size());
    int a = -1;
    for (int c = 0; c < schema.num_concepts() && a < 0; ++c)
      if (name == std::string_view(schema.concepts[c].name)) a = c;
    if (fam.op == Op::equal_attribute) {
      const bool input_is_attribute = first_input && first_input->type == Type::attribute;
      if (name == "integer" && (a < 0 || !input_is_attribute)) return {Op::equal_integer};
      if (name == "object" && (a < 0 || !input_is_attribute)) return {Op::equal_object};
    }
    if (a < 0)
      fail(index, node,
           "unknown function: schema '" + schema.name + "' has no concept '" + std::string(name) +
               "' (concepts: " + concept_list(schema) + ")");
    return {fam.op, a};
  }

  struct Fixed {
    std::string_view name;
    Op op;
  };
  static constexpr Fixed fixed[] = {
      {"scene", Op::scene},
      {"unique", Op::unique},
      {"relate", Op::relate},
      {"count", Op::count},
      {"exist", Op::exist},
      {"union", Op::set_union},
      {"intersect", Op::set_intersect},
      {"less_than", Op::less_than},
      {"greater_than", Op::greater_than},
      {"leftmost", Op::leftmost},
      {"rightmost", Op::rightmost},
      {"closest", Op::closest},
      {"farthest", Op::farthest},
      {"closest_to", Op::closest_to},
  };
  for (const Fixed& x : fixed)
    if (f == x.name) return {x.op};
  fail(index, node, "unknown function");
}

int parse_value(int index, const ProgramNode& node, const AttributeSchema& schema,
                const Resolved& r) {
  const std::string& v = node.value_inputs[0];
  if (r.op == Op::relate) {
    Relation rel;
    if (!parse_relation(v, rel))
      fail(index, node, "'" + v + "' is not a relation (left, right, behind, front)");
    return static_cast<int>(rel);
  }
  const Concept& c = schema.concepts[r.concept_index];
  const int state = c.index_of(v);
  if (state < 0) {
    std::string states;
    for (int l = 0; l < c.size(); ++l) states += (l ? ", " : "") + c.states[l];
    fail(index, node, "'" + v + "' is not a " + c.name + " (states: " + states + ")");
  }
  return state;
}

std::string plural(int n, const char* word) {
  return std::to_string(n) + " " + word + (n == 1 ? "" : "s");
}

inline int popcount(std::uint64_t x) { return __builtin_popcountll(x); }

// Every object has one state per concept of the scene's schema.
void check_scene_states(const Scene& scene) {
  const AttributeSchema& schema = *scene.schema;
  for (int k = 0; k < scene.num_objects(); ++k)
    if (static_cast<int>(scene.objects[k].states.size()) != schema.num_concepts())
      throw Error("execute_program: object " + std::to_string(k) + " has " +
                  std::to_string(scene.objects[k].states.size()) + " states, schema '" +
                  schema.name + "' has " + std::to_string(schema.num_concepts()) + " concepts");
}

/// One execution: the scene, the value of every node so far and their sets' bit rows.
struct Run {
  const Program& program;
  const Scene& scene;
  const AttributeSchema& schema;
  int n;  ///< objects
  int w;  ///< 64-bit words per set
  Value* values;
  std::uint64_t* pool;
  ReplyKind failure = ReplyKind::answer;  ///< answer: no unique() has failed yet
  bool boxes_checked = false;
  bool relations_checked = false;

  std::uint64_t* row(int node) const { return pool + static_cast<std::size_t>(node) * w; }
};

/// Node i's inputs: earlier nodes, as many as its function takes, of the types it takes.
void type_check(const Run& run, int i, const Resolved& r, const Signature& sig) {
  const ProgramNode& node = run.program[i];
  if (static_cast<int>(node.inputs.size()) != sig.num_inputs)
    fail(
        i, node,
        "takes " + plural(sig.num_inputs, "input") + ", got " + std::to_string(node.inputs.size()));
  if (static_cast<int>(node.value_inputs.size()) != sig.num_values)
    fail(i, node,
         "takes " + plural(sig.num_values, "value input") + ", got " +
             std::to_string(node.value_inputs.size()));
  for (int k = 0; k < sig.num_inputs; ++k) {
    const int in = node.inputs[k];
    const Value& v = run.values[in];
    if (v.type != sig.inputs[k])
      fail(i, node,
           "input " + std::to_string(k) + " (node " + std::to_string(in) + ", " +
               run.program[in].function + ") is " + type_name(v.type) + ", expected " +
               type_name(sig.inputs[k]));
    if (sig.inputs[k] == Type::attribute && v.concept_index != r.concept_index)
      fail(i, node,
           "input " + std::to_string(k) + " (node " + std::to_string(in) + ", " +
               run.program[in].function + ") is a " + run.schema.concepts[v.concept_index].name +
               ", expected a " + run.schema.concepts[r.concept_index].name);
  }
}

bool is_spatial(Op op) {
  return op == Op::leftmost || op == Op::rightmost || op == Op::closest || op == Op::farthest ||
         op == Op::closest_to;
}

/// What node i needs of the scene beyond attributes: boxes (spatial functions) or one
/// relationship list per object (relate); each checked once per run.
void check_scene_needs(Run& run, int i, Op op) {
  const ProgramNode& node = run.program[i];
  const Scene& scene = run.scene;
  if (is_spatial(op) && !run.boxes_checked) {
    for (int k = 0; k < run.n; ++k)
      if (!scene.objects[k].has_box)
        fail(i, node,
             "needs object boxes, and object " + std::to_string(k) + " of the scene has none");
    run.boxes_checked = true;
  }
  if (op == Op::relate && !run.relations_checked) {
    for (int rel = 0; rel < kNumRelations; ++rel)
      if (static_cast<int>(scene.relationships[rel].size()) != run.n)
        fail(i, node,
             std::string("the scene's '") + relation_name(Relation(rel)) + "' relationships have " +
                 std::to_string(scene.relationships[rel].size()) + " lists for " +
                 plural(run.n, "object"));
    run.relations_checked = true;
  }
}

/// The functions that give an ObjectSet from sets or one object: scene, filter_<c>, relate,
/// union, intersect, same_<c>.
void run_set_function(const Run& run, int i, const Resolved& r, int param) {
  const ProgramNode& node = run.program[i];
  const Scene& scene = run.scene;
  const int n = run.n, w = run.w;
  std::uint64_t* dst = run.row(i);
  const std::uint64_t* a = node.inputs.empty() ? nullptr : run.row(node.inputs[0]);
  const std::uint64_t* b = node.inputs.size() > 1 ? run.row(node.inputs[1]) : nullptr;
  const Value* va = node.inputs.empty() ? nullptr : &run.values[node.inputs[0]];
  switch (r.op) {
    case Op::scene:
      for (int k = 0; k < w; ++k) {
        const int bits = n - 64 * k;
        dst[k] = bits >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << bits) - 1;
      }
      break;
    case Op::filter:
      for (int k = 0; k < w; ++k) {
        std::uint64_t keep = 0;
        for (std::uint64_t m = a[k]; m; m &= m - 1) {
          const int bit = __builtin_ctzll(m);
          if (scene.objects[64 * k + bit].states[r.concept_index] == param)
            keep |= std::uint64_t{1} << bit;
        }
        dst[k] = keep;
      }
      break;
    case Op::relate:
      for (int k = 0; k < w; ++k) dst[k] = 0;
      for (int j : scene.related(va->scalar, static_cast<Relation>(param)))
        dst[j >> 6] |= std::uint64_t{1} << (j & 63);
      break;
    case Op::set_union:
      for (int k = 0; k < w; ++k) dst[k] = a[k] | b[k];
      break;
    case Op::set_intersect:
      for (int k = 0; k < w; ++k) dst[k] = a[k] & b[k];
      break;
    case Op::same: {
      const int self = va->scalar;
      const int state = scene.objects[self].states[r.concept_index];
      for (int k = 0; k < w; ++k) dst[k] = 0;
      for (int k = 0; k < n; ++k)
        if (k != self && scene.objects[k].states[r.concept_index] == state)
          dst[k >> 6] |= std::uint64_t{1} << (k & 63);
      break;
    }
    default: break;
  }
}

/// The functions that give one value: unique (or the run's failure), count, exist,
/// query_<c>, the equal_* family and the two comparisons.
void run_value_function(Run& run, int i, const Resolved& r) {
  const ProgramNode& node = run.program[i];
  Value& out = run.values[i];
  const std::uint64_t* a = node.inputs.empty() ? nullptr : run.row(node.inputs[0]);
  const Value* va = node.inputs.empty() ? nullptr : &run.values[node.inputs[0]];
  const Value* vb = node.inputs.size() > 1 ? &run.values[node.inputs[1]] : nullptr;
  switch (r.op) {
    case Op::unique: {
      int count = 0, object = -1;
      for (int k = 0; k < run.w; ++k) {
        count += popcount(a[k]);
        if (a[k] && object < 0) object = 64 * k + __builtin_ctzll(a[k]);
      }
      if (count == 1)
        out.scalar = object;
      else
        run.failure = count == 0 ? ReplyKind::invalid_question : ReplyKind::ambiguous_question;
      break;
    }
    case Op::count:
    case Op::exist: {
      int count = 0;
      for (int k = 0; k < run.w; ++k) count += popcount(a[k]);
      out.scalar = r.op == Op::count ? count : (count > 0);
      break;
    }
    case Op::query: out.scalar = run.scene.objects[va->scalar].states[r.concept_index]; break;
    case Op::equal_attribute:
    case Op::equal_integer:
    case Op::equal_object: out.scalar = va->scalar == vb->scalar; break;
    case Op::less_than: out.scalar = va->scalar < vb->scalar; break;
    case Op::greater_than: out.scalar = va->scalar > vb->scalar; break;
    default: break;
  }
}

/// leftmost, rightmost, closest, farthest and closest_to: the members of the input set with
/// the extreme score. Two passes, the extreme over the members and then every member that
/// reaches it, so exact ties stay in the set and a following unique() reports ambiguous.
void run_spatial_function(const Run& run, int i, const Resolved& r) {
  const ProgramNode& node = run.program[i];
  const Scene& scene = run.scene;
  std::uint64_t* dst = run.row(i);
  const std::uint64_t* a = run.row(node.inputs[0]);
  const Position p = r.op == Op::leftmost    ? Position::leftmost
                     : r.op == Op::rightmost ? Position::rightmost
                     : r.op == Op::closest   ? Position::closest
                                             : Position::farthest;
  const int self = r.op == Op::closest_to ? run.values[node.inputs[1]].scalar : -1;
  auto score = [&](int k) {
    return r.op == Op::closest_to ? -center_distance(scene.objects[k].box, scene.objects[self].box)
                                  : position_score(scene.objects[k].box, p);
  };
  bool any = false;
  double best = 0.0;
  for (int k = 0; k < run.w; ++k)
    for (std::uint64_t m = a[k]; m; m &= m - 1) {
      const int obj = 64 * k + __builtin_ctzll(m);
      if (obj == self) continue;
      const double sc = score(obj);
      if (!any || sc > best) best = sc;
      any = true;
    }
  for (int k = 0; k < run.w; ++k) {
    std::uint64_t keep = 0;
    if (any)
      for (std::uint64_t m = a[k]; m; m &= m - 1) {
        const int bit = __builtin_ctzll(m);
        const int obj = 64 * k + bit;
        if (obj != self && score(obj) == best) keep |= std::uint64_t{1} << bit;
      }
    dst[k] = keep;
  }
}

/// The reply from the last node's value, or the failure of a unique() on the way.
Answer make_answer(const Run& run) {
  const int last = static_cast<int>(run.program.size()) - 1;
  const Value& result = run.values[last];
  if (result.type == Type::object_set || result.type == Type::object)
    fail(last, run.program[last],
         std::string("the last node gives ") + type_name(result.type) +
             "; an answer must be a Bool, an Integer or an attribute value");
  Answer answer;
  if (run.failure != ReplyKind::answer) {
    answer.kind = run.failure;
    return answer;
  }
  answer.kind = ReplyKind::answer;
  switch (result.type) {
    case Type::boolean: answer.value = result.scalar ? "yes" : "no"; break;
    case Type::integer: answer.value = std::to_string(result.scalar); break;
    case Type::attribute:
      answer.concept_index = result.concept_index;
      answer.state = result.scalar;
      answer.value = run.schema.concepts[result.concept_index].states[result.scalar];
      break;
    default: break;
  }
  return answer;
}

}  // namespace

Answer execute_program(const Program& program, const Scene& scene) {
  if (!scene.schema) throw Error("execute_program: the scene has no schema");
  if (program.empty()) throw Error("execute_program: empty program");
  check_scene_states(scene);
  const int size = static_cast<int>(program.size());
  const int n = scene.num_objects();
  const int w = n > 0 ? (n + 63) / 64 : 1;
  Scratch& s = scratch();
  if (static_cast<int>(s.values.size()) < size) s.values.resize(size);
  if (s.words.size() < static_cast<std::size_t>(size) * w) s.words.resize(size * w);
  Run run{program, scene, *scene.schema, n, w, s.values.data(), s.words.data()};

  for (int i = 0; i < size; ++i) {
    const ProgramNode& node = program[i];
    for (int in : node.inputs)
      if (in < 0 || in >= i)
        fail(i, node, "input " + std::to_string(in) + " is not an earlier node");
    const Resolved r =
        resolve(i, node, run.schema, node.inputs.empty() ? nullptr : &run.values[node.inputs[0]]);
    const Signature sig = signature(r.op);
    type_check(run, i, r, sig);
    const int param = sig.num_values > 0 ? parse_value(i, node, run.schema, r) : 0;
    check_scene_needs(run, i, r.op);

    Value& out = run.values[i];
    out.type = sig.output;
    out.concept_index = r.concept_index;
    out.scalar = 0;
    if (run.failure != ReplyKind::answer) continue;  // type-check the rest, execute nothing
    if (is_spatial(r.op))
      run_spatial_function(run, i, r);
    else if (sig.output == Type::object_set)
      run_set_function(run, i, r, param);
    else
      run_value_function(run, i, r);
  }
  return make_answer(run);
}

}  // namespace curio
