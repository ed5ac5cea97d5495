// SPDX-License-Identifier: MIT
// Fixture: a shared object named like a plug-in whose static constructor ends the process.
// A run must not load it unless it names it, and a listing must say which file it was.
#include <cstdlib>

namespace {
__attribute__((constructor)) void end_the_process() { std::exit(3); }
}  // namespace
