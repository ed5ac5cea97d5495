// SPDX-License-Identifier: MIT
// The learned policy's networks: the shared interface (policy_net.hpp, policy_io.hpp) and
// loss (a2c_loss.hpp), curio's per-slot network (curio_net.hpp, `architecture: curio`) and
// the paper's appendix network (paper_net.hpp, `architecture: paper`).
#pragma once

#include <memory>

#include "curio_net.hpp"
#include "paper_net.hpp"
#include "policy_net.hpp"

namespace curio::learned {

/// The network `config.architecture` names, with uninitialised weights.
inline std::unique_ptr<PolicyNetwork> make_network(const NetConfig& config) {
  if (config.architecture == Architecture::kPaper) return std::make_unique<PaperNet>(config);
  return std::make_unique<CurioNet>(config);
}

}  // namespace curio::learned
