// SPDX-License-Identifier: MIT
// Fixture: a policy that changes what a whole process shares, as a careless plug-in might.
// On its first question it sets the locale named by CURIO_FIXTURE_LOCALE (the C and the C++
// global one: decimal commas and grouped thousands) and moves the working directory to
// CURIO_FIXTURE_CHDIR; then it asks like the random policy. The host must write the same
// bytes as with Random and put the state back.
#include <unistd.h>

#include <clocale>
#include <cstdlib>
#include <locale>

#include <curio/plugin.hpp>

namespace {
class ChangesProcessState final : public curio::Policy {
 public:
  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng& rng) override {
    if (!changed_) {
      changed_ = true;
      if (const char* name = std::getenv("CURIO_FIXTURE_LOCALE")) {
        std::setlocale(LC_ALL, name);
        try {
          std::locale::global(std::locale(name));
        } catch (...) {}
      }
      if (const char* dir = std::getenv("CURIO_FIXTURE_CHDIR")) (void)::chdir(dir);
    }
    const int k = rng.below(s.memory->num_objects());
    return {k, rng.below(s.memory->num_concepts()), -1};
  }

 private:
  bool changed_ = false;
};
}  // namespace
CURIO_REGISTER_POLICY(ChangesProcessState, "fixture_changes_process_state", "0.1.0",
                      "test fixture: sets the locale and the working directory")
