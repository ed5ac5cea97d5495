// SPDX-License-Identifier: MIT
// Fixture: a policy that ends the whole process on its first question, the way named by
// CURIO_FIXTURE_END: "exit" calls exit(0), "abort" calls abort(), "segv" writes through a
// null pointer, "_exit" calls _exit(0) (no hook runs), "sigkill" sends itself SIGKILL (as the
// out-of-memory killer would). Unset, it asks like the random policy (so that --resume can
// finish).
#include <signal.h>
#include <unistd.h>

#include <cstdlib>
#include <cstring>

#include <curio/plugin.hpp>

namespace {
class EndsProcess final : public curio::Policy {
 public:
  curio::QuestionChoice choose(const curio::RoundState& s, curio::Rng& rng) override {
    if (const char* how = std::getenv("CURIO_FIXTURE_END")) {
      if (std::strcmp(how, "exit") == 0) std::exit(0);
      if (std::strcmp(how, "abort") == 0) std::abort();
      if (std::strcmp(how, "_exit") == 0) ::_exit(0);
      if (std::strcmp(how, "sigkill") == 0) ::kill(::getpid(), SIGKILL);
      if (std::strcmp(how, "segv") == 0) {
        volatile int* nowhere = nullptr;
        *nowhere = 1;
      }
    }
    return {rng.below(s.memory->num_objects()), rng.below(s.memory->num_concepts()), -1};
  }
};
}  // namespace
CURIO_REGISTER_POLICY(EndsProcess, "fixture_ends_process", "0.1.0",
                      "test fixture: ends the process as CURIO_FIXTURE_END says")
