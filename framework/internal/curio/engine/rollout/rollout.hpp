// SPDX-License-Identifier: MIT
// curio/engine/rollout/rollout.hpp: the paper's Algorithm 1 on one episode of images.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <curio/core/composer.hpp>
#include <curio/engine/config/rollout_options.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/rollout/agent.hpp>
#include <curio/plugin.hpp>

namespace curio {

/// One row of a fold's CSV: the state after round `round` of one image (round 0: after f_v).
struct RoundRecord {
  int image = 0;          ///< position in the episode, 0-based
  int dataset_index = 0;  ///< index of the image in its dataset
  int num_objects = 0;    ///< K of the image
  int round = 0;
  bool played = false;  ///< false for round 0 and for rounds after the dialog ended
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
  int dialog_length = 0;   ///< rounds played
  double threshold = 0.0;  ///< tau_i used by f_v
};

/// Accuracy of the visual system's argmax predictions on held-out images.
struct RecognitionPoint {
  int images_seen = 0;
  double accuracy = 0.0;
};

/// The question bound of one image (curio/engine/rollout/question_bound.hpp), from the memory the
/// dialog started with and from a blind (uniform) memory.
struct ImageBound {
  int entries = 0;
  int right_at_start = 0;
  int reachable = 0;
  int blind_reachable = 0;
};

struct EpisodeLog {
  int budget = 0;                   ///< T, the episode's question budget per image
  std::vector<RoundRecord> rounds;  ///< (T + 1) rows per image, image-major
  std::vector<ImageRecord> images;
  std::vector<RecognitionPoint> recognition;
  std::vector<ImageBound> bounds;  ///< one per image with RolloutOptions::question_bound
};

/// Runs Algorithm 1 on `images` (indices into `env.data`): per image, f_v from the visual
/// system, up to T rounds of policy -> composed question -> the environment's Oracle -> f_o,
/// then one update of the visual system on every final memory so far. `heldout` (indices
/// into `env.data`) is where recognition accuracy is measured. Deterministic in `seed`. It is
/// EpisodeDialog stepped by its policy to the end.
EpisodeLog run_episode(const Environment& env, const std::vector<int>& images, const Agent& agent,
                       const RolloutOptions& options, uint64_t seed,
                       const std::vector<int>& heldout = {});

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
  /// Labels kept so far per concept, and how many a concept needs before it trains
  /// (min_labels_per_state x its states): what curio-ask shows before the first training.
  const std::vector<int>& labels_per_concept() const { return labels_per_concept_; }
  int labels_needed(int concept_index) const;

 private:
  const AttributeSchema* schema_;
  VisionTraining training_;
  TrainingRequest request_;
  std::vector<int> labels_per_concept_;
};

/// Algorithm 1 on one episode, driven one step at a time: every host's dialog (run_episode,
/// curio-ask with a person as the Oracle, curio-bench's round benchmarks) is this class, so
/// the round state, the end of a dialog (`protocol.dialog_end`) and the visual system's
/// training are written once. The order of a host's calls:
///
///     EpisodeDialog d(schema, agent, options, n, seed);     // 1: V reset, pi's episode
///     for each image:
///       d.begin_image(image, &truth, index);                // 2.1, 2.2: G^v, f_v
///       while (!d.done()) d.step(env);                      // 2.3: the dialog, or:
///         d.ask(); ... d.answer(reply);                     //   the Oracle's reply from outside
///       d.end_image();                                      // 2.4: V trains
///     d.end_episode();
///
/// `ask` may also take a choice made outside the agent (curio.Env, a benchmark timing the
/// policy itself); the agent's policy, if any, still begins images and observes outcomes.
/// The schema, agent and options must outlive the dialog, and each image and truth its turn.
class EpisodeDialog {
 public:
  /// Step 1: the visual system reset from `seed`'s stream (then options.initial_vision_state)
  /// and the policy's episode begun; the streams are derived as run_episode always has.
  EpisodeDialog(const AttributeSchema& schema, const Agent& agent, const RolloutOptions& options,
                int num_images, uint64_t seed);
  EpisodeDialog(const EpisodeDialog&) = delete;
  EpisodeDialog& operator=(const EpisodeDialog&) = delete;

  /// Steps 2.1 and 2.2 for the next image of the episode (position(), then one more): G^v
  /// from the visual system, the memory reset to uniform and f_v applied with tau_i, the
  /// composer bound, the policy told. `truth` may be null where no one knows it (a person's
  /// photos): recall and reward are then 0. Returns the image's record (dialog_length 0).
  ImageRecord begin_image(const ImageRef& image, const Scene* truth, int dataset_index);
  /// The dialog on this image is over: its budget T is spent, or `options.dialog.dialog_end` says
  /// so.
  bool done() const;
  /// The RoundState the policy chooses round round() + 1 from.
  RoundState state();
  /// Round round() + 1, up to the Oracle: the policy chooses and the composer words it. It
  /// does not look at done() (the host does), and a question left pending is dropped.
  const Question& ask();
  /// The same with a choice made outside, checked as a policy's is.
  const Question& ask(const QuestionChoice& choice);
  /// The question asked and not answered yet; null when none waits.
  const Question* pending() const { return pending_ ? &question_ : nullptr; }
  /// The reply to the pending question: f_o, then the policy observes the outcome. Returns
  /// the round's CSV row.
  RoundRecord answer(const Answer& reply);
  /// A label given outside the dialog (curio-ask: a person corrects what the agent sees):
  /// entry (object, concept) becomes one-hot at `state`, as a valid answer's f_o makes it.
  /// It uses no round, leaves a pending question pending, and is not shown to the policy as
  /// an outcome: the policy sees the entry in the memory at its next choice.
  void label(int object, int concept_index, int state);
  /// One whole round with the environment's Oracle answering on the truth (ask, answer);
  /// the image must have been begun with its truth.
  RoundRecord step(const Environment& env);
  /// The CSV row of row `row` as the memory stands (row 0: right after f_v), not played.
  RoundRecord record(int row) const;
  /// The question bound of this image from the memory as it stands (call it before the
  /// first round) and from a blind one; it asks the environment's Oracle, no policy sees it.
  ImageBound bound(const Environment& env) const;
  /// Step 2.4: the visual system trains on every final memory so far. Returns whether it did.
  bool end_image();
  /// The policy told the episode is over.
  void end_episode() const { agent_.end_episode(); }

  int num_images() const { return num_images_; }
  int position() const { return position_; }  ///< the image begun last (0-based); -1 before
  int round() const { return round_; }        ///< rounds answered on this image
  const ImageRef& image() const { return *image_; }
  const GraphMemory& memory() const { return memory_; }
  const VisualGraph& visual() const { return visual_; }
  const Question* last_question() const { return last_question_; }
  const Answer* last_answer() const { return last_answer_; }
  const Agent& agent() const { return agent_; }
  const VisionUpdater& vision_updater() const { return updater_; }

 private:
  const Question& compose(const QuestionChoice& choice);
  /// K of the image: the true scene's where there is one (the dataset checks it matches the
  /// boxes), else the boxes'.
  int num_objects() const {
    return truth_ ? truth_->num_objects() : static_cast<int>(image_->boxes.size());
  }

  const AttributeSchema& schema_;
  const Agent& agent_;
  const RolloutOptions& options_;
  int num_images_;
  Rng policy_rng_;
  VisionUpdater updater_;
  int position_ = -1, dataset_index_ = 0, round_ = 0;
  const Scene* truth_ = nullptr;
  const ImageRef* image_ = nullptr;
  GraphMemory memory_;
  VisualGraph visual_;
  BeliefComposer composer_;
  Question question_, answered_;
  Answer answer_;
  bool pending_ = false;
  const Question* last_question_ = nullptr;
  const Answer* last_answer_ = nullptr;
};

}  // namespace curio
