// SPDX-License-Identifier: MIT
// curio/engine/rollout.hpp: the paper's Algorithm 1 on one episode of images.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <curio/engine/agent.hpp>
#include <curio/engine/dataset.hpp>
#include <curio/engine/rollout_options.hpp>
#include <curio/plugin.hpp>

namespace curio {

/// One row of a fold's CSV: the state after round `round` of one image (round 0: after f_v).
struct RoundRecord {
  int image = 0;            ///< position in the episode, 0-based
  int dataset_index = 0;    ///< index of the image in its dataset
  int num_objects = 0;      ///< K of the image
  int round = 0;
  bool played = false;      ///< false for round 0 and for rounds after the dialog ended
  QuestionChoice choice{-1, -1, -1};
  ReplyKind kind = ReplyKind::invalid_question;
  std::string question;
  std::string answer;
  double recall = 0.0;      ///< S_t
  double reward = 0.0;      ///< S_t - S_{t-1} (0 when not played)
  int known_bottom_up = 0;  ///< entries one-hot from f_v (right or wrong)
  int known_top_down = 0;   ///< entries one-hot from answers
  int correct_bottom_up = 0;
  int correct_top_down = 0;
};

/// Per image of the episode.
struct ImageRecord {
  int image = 0;
  int dataset_index = 0;
  int num_objects = 0;
  int dialog_length = 0;  ///< rounds played
  double threshold = 0.0; ///< tau_i used by f_v
};

/// Accuracy of the visual system's argmax predictions on held-out images.
struct RecognitionPoint {
  int images_seen = 0;
  double accuracy = 0.0;
};

/// The question bound of one image (curio/engine/question_bound.hpp), from the memory the
/// dialog started with and from a blind (uniform) memory.
struct ImageBound {
  int entries = 0;
  int right_at_start = 0;
  int reachable = 0;
  int blind_reachable = 0;
};

struct EpisodeLog {
  std::vector<RoundRecord> rounds;   ///< (T + 1) rows per image, image-major
  std::vector<ImageRecord> images;
  std::vector<RecognitionPoint> recognition;
  std::vector<ImageBound> bounds;    ///< one per image with RolloutOptions::question_bound
};

/// Runs Algorithm 1 on `images` (indices into `data`): per image, f_v from the visual
/// system, up to T rounds of policy -> composed question -> Oracle -> f_o, then one update
/// of the visual system on every final memory so far. `heldout` (indices into `data`) is
/// where recognition accuracy is measured. Deterministic in `seed`.
EpisodeLog run_episode(const Dataset& data, const std::vector<int>& images, const Agent& agent,
                       const RolloutOptions& options, uint64_t seed,
                       const std::vector<int>& heldout = {});

// ---- the steps of Algorithm 1, for hosts that drive the dialog themselves (curio-ask) ----
// run_episode is built from these, so a host that calls them in the same order gets the
// same memories and the same visual-system updates.

/// Steps 2.1 and 2.2 for image `position` (0-based) of an episode of `num_images`: G^v from
/// the visual system (its shape checked against the image's boxes), then the memory reset
/// to uniform and f_v applied with tau_i. Returns tau_i.
double begin_image_memory(const AttributeSchema& schema, const ImageRef& image, int position,
                          int num_images, double threshold_floor, VisualSystem& vision,
                          const std::string& vision_name, VisualGraph& visual,
                          GraphMemory& memory);

/// f_o: an answer that names a state of the asked concept makes (target, concept) one-hot
/// there; any other reply changes nothing. Returns whether the memory changed.
bool apply_reply(GraphMemory& memory, const QuestionChoice& choice, const Answer& answer);

/// Step 2.4, the visual-system update after each image (docs/semantics.md, Visual-system
/// training): keeps every final memory's one-hot entries as labels and trains the concepts
/// that have enough of them.
class VisionUpdater {
 public:
  VisionUpdater(const AttributeSchema& schema, const VisionTraining& training);
  /// Adds the final `memory` of `image` (which must outlive the updater) as labels, then,
  /// when training is enabled and a concept is active, trains `vision` with the learning
  /// rate of image `position` (0-based). Returns whether it trained (curio-ask says so).
  bool after_image(const ImageRef& image, const GraphMemory& memory, int position,
                   VisualSystem& vision, const std::string& vision_name);
  /// The same, through the agent's guarded call.
  bool after_image(const ImageRef& image, const GraphMemory& memory, int position,
                   const Agent& agent) {
    return after_image(image, memory, position, *agent.vision, agent.vision_name);
  }

 private:
  const AttributeSchema* schema_;
  VisionTraining training_;
  TrainingRequest request_;
  std::vector<int> labels_per_concept_;
};

}  // namespace curio
