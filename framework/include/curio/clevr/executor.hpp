// SPDX-License-Identifier: MIT
// curio/clevr/executor.hpp: runs functional programs on a ground-truth scene.
#pragma once

#include <string>

#include <curio/program.hpp>
#include <curio/question.hpp>
#include <curio/scene.hpp>

namespace curio {

/// Executes `program` on `scene` with CLEVR 1.0 semantics (docs/semantics.md, Program execution)
/// plus curio's positional functions (leftmost, rightmost, closest, farthest: ObjectSet ->
/// ObjectSet; closest_to: ObjectSet, Object -> ObjectSet). Attribute functions exist for
/// every schema concept: filter_<c>, query_<c>, same_<c>, equal_<c>.
/// The first unique() that fails decides the reply: invalid_question on an empty set,
/// ambiguous_question on more than one object. A malformed program (unknown function,
/// wrong arity, an input that is not an earlier node, a value that is not a state, a
/// type mismatch) throws curio::Error naming the node.
Answer execute_program(const Program& program, const Scene& scene);

}  // namespace curio
