// SPDX-License-Identifier: MIT
// curio/engine/run/process_group.hpp: the processes that share one run. One process is the
// default; under `mpirun -np N` curio-run passes an MPI group (framework/src/mpi/), and
// the engine needs nothing from MPI but these collective steps.
#pragma once

#include <exception>
#include <string>
#include <vector>

#include <curio/errors.hpp>

namespace curio {

class ProcessGroup {
 public:
  virtual ~ProcessGroup() = default;
  virtual int rank() const = 0;
  virtual int size() const = 0;
  /// Every process waits here for the others.
  virtual void barrier() = 0;
  /// True on every process iff `ok` is true on every process (a collective step: a failure
  /// on one rank stops all of them instead of leaving them waiting).
  virtual bool all_ok(bool ok) = 0;
  /// Every process's `mine`, indexed by rank, on every process (a broadcast when only one
  /// rank sends anything).
  virtual std::vector<std::string> all_gather(const std::string& mine) = 0;
};

/// The group of one process: rank 0 of 1, every step immediate.
class SingleProcess final : public ProcessGroup {
 public:
  int rank() const override { return 0; }
  int size() const override { return 1; }
  void barrier() override {}
  bool all_ok(bool ok) override { return ok; }
  std::vector<std::string> all_gather(const std::string& mine) override { return {mine}; }
};

/// Runs `step` on the processes where `here` is true, then agrees on the outcome: a failure
/// on any rank throws on every rank (the failing one rethrows its own error), so that no
/// rank waits forever on one that gave up.
template <class Step>
void collective(ProcessGroup& group, bool here, const std::string& what, Step step) {
  std::exception_ptr failure;
  if (here) {
    try {
      step();
    } catch (...) {
      failure = std::current_exception();
    }
  }
  if (group.all_ok(!failure)) return;
  if (failure) std::rethrow_exception(failure);
  throw Error("another process of this run failed while " + what + " (see its message)");
}

}  // namespace curio
