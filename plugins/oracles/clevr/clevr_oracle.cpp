// SPDX-License-Identifier: MIT
// The program-executing Oracle: runs a question's functional program on the true scene
// graph with CLEVR 1.0 semantics (curio/clevr/executor.hpp).
#include <curio/clevr/executor.hpp>
#include <curio/plugin.hpp>

namespace {

class ClevrOracle final : public curio::Oracle {
 public:
  curio::Answer answer(const curio::Question& question, const curio::Scene& truth) override {
    return curio::execute_program(question.program, truth);
  }
};

}  // namespace

CURIO_REGISTER_ORACLE(ClevrOracle, "clevr", "1.0.0",
                      "executes the question's CLEVR program on the ground-truth scene graph")
