// SPDX-License-Identifier: MIT
// Fixture: a shared object with code but no curio registration.
extern "C" __attribute__((visibility("default"))) int some_other_function() { return 42; }
