// SPDX-License-Identifier: MIT
// An out-of-tree Oracle built on curio::clevr: it runs each question's program with the
// CLEVR executor, as the shipped `clevr` Oracle does, and counts the questions it hears.
// The install test runs it beside the shipped one: their fold files must be identical.
#include <curio/clevr/executor.hpp>
#include <curio/plugin.hpp>

namespace {

class ReplayingOracle final : public curio::Oracle {
 public:
  curio::Answer answer(const curio::Question& question, const curio::Scene& truth) override {
    ++questions_heard_;
    return curio::execute_program(question.program, truth);
  }

 private:
  long questions_heard_ = 0;
};

}  // namespace

CURIO_REGISTER_ORACLE(ReplayingOracle, "replaying", "1.0.0",
                      "the CLEVR executor through curio::clevr (out-of-tree example)")
