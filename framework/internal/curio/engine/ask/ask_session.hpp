// SPDX-License-Identifier: MIT
// curio/engine/ask/ask_session.hpp: Algorithm 1 with a person as the Oracle (curio-ask,
// docs/ask.md).
//
// The engine half of curio-ask, free of any HTTP or terminal code: one AskSession walks the
// images of a dataset in order, asks the policy's questions one at a time, and waits for a
// reply from outside. It is run_episode's EpisodeDialog (curio/engine/rollout/rollout.hpp) with the
// Oracle's reply given from outside, so a person who answers as the `clevr` Oracle would
// gets the same memories as curio-run (tests/e2e/curio_ask_test.cpp checks this), and the
// dialog on an image ends by the same rule (`dialog_end`).
#pragma once

#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include <curio/engine/config/experiment.hpp>
#include <curio/engine/data/dataset.hpp>
#include <curio/engine/rollout/agent.hpp>
#include <curio/engine/rollout/rollout.hpp>
#include <curio/errors.hpp>

namespace curio {

/// A request the session refuses, changing nothing: a reply that is not a choice
/// (bad_reply), or one that comes when no question waits or every image is done
/// (wrong_time). curio-ask answers them with 400 and 409.
class AskRequestError : public Error {
 public:
  enum Kind { bad_reply, wrong_time };
  AskRequestError(Kind kind, const std::string& message) : Error(message), kind_(kind) {}
  Kind kind() const { return kind_; }

 private:
  Kind kind_;
};

/// What a dialog is configured with; the session file keeps it and a resume must match it.
struct AskConfig {
  std::string policy = "entropy";  ///< a policy type, or a path to its .so
  /// The policy's params as their YAML scalar texts (paths absolute), as the session file
  /// keeps them: what was given (experiment slot, --param), not the defaults.
  std::map<std::string, std::string> params;
  std::string vision;                                ///< a visual-system type or path
  std::map<std::string, std::string> vision_params;  ///< as `params`, for the visual system
  uint64_t seed = 0;                                 ///< the episode seed (as run_episode's)
  /// The budget (curio-ask's default: 20 questions per image), the dialog's end, the
  /// threshold floor, the wording and the visual system's training: an experiment's
  /// (Experiment::dialog_settings) with --experiment.
  DialogSettings dialog = [] {
    DialogSettings d;
    d.rounds = 20;
    return d;
  }();
  // Shown on the page only, never written to the session file (its bytes stay as they were).
  std::string label;        ///< the experiment's label of the policy slot; "" without one
  std::string rounds_from;  ///< where `rounds` came from: "--rounds", an experiment, ...
};

/// One reply the person gave: an answer to the policy's question, or a label they gave on
/// their own by clicking an object (AskSession::label).
struct AskAnswer {
  int image = 0;          ///< dataset position of the image
  int round = 0;          ///< 1-based within the image; for a label, the answers before it there
  QuestionChoice choice;  ///< what the policy had chosen; for a label, {object, concept, -1}
  std::string question;   ///< the text the person read; empty for a label
  std::string reply;      ///< a state of the asked concept, ambiguous_question or invalid_question
  int question_id = 0;    ///< AskSession::question_id() of the question answered; a label's id
  bool label = false;     ///< a label, not an answer
};

/// The reply an undo names: the answer to question `id`, or label `id` (labels are numbered
/// from 0 in the order given, so a replayed session numbers them as the first run did).
struct ReplyId {
  bool label = false;
  int id = -1;
};

/// What the visual system trained on after an image, and how that changed its guesses
/// there (shown after "Next image").
struct AskTraining {
  int image = -1;        ///< the image left; -1: none yet
  int labels = 0;        ///< one-hot entries of its final memory, each a label
  int objects = 0;       ///< objects with at least one
  bool trained = false;  ///< false: training is off, or no concept has enough labels yet
  int guesses = 0;       ///< entries of the image (objects x concepts)
  int changed = 0;       ///< of them, the visual system's most likely state changed
};

/// The reply names a person can give besides a state.
inline constexpr const char* kAmbiguousReply = "ambiguous_question";
inline constexpr const char* kInvalidReply = "invalid_question";

/// What a message may show of text a client sent: at most `max` bytes of it (cut between
/// UTF-8 characters, control characters as '?'), quoted, with its length when cut. An error
/// never echoes a whole request body back.
std::string quoted_excerpt(const std::string& text, size_t max = 40);

class AskSession {
 public:
  /// Called with the complete session file (JSON) *before* a change is applied; when it
  /// throws, the change is not applied. Empty: nothing is saved.
  using Saver = std::function<void(const nlohmann::ordered_json& session)>;

  /// Resets the visual system from the seed, begins the policy's episode and starts image 0
  /// (f_v, the first question). `data`, the plug-ins and `vision.prepare(data.view)` are the
  /// caller's, and must outlive the session.
  AskSession(const Dataset& data, Policy& policy, std::string policy_name, VisualSystem& vision,
             std::string vision_name, AskConfig config);

  void set_saver(Saver saver) { saver_ = std::move(saver); }

  int num_images() const { return data_->size(); }
  int position() const { return position_; }  ///< the current image; num_images() when done
  int round() const { return done() ? 0 : dialog_->round(); }  ///< replies on the current image
  bool done() const { return position_ >= num_images(); }
  /// The question waiting for a reply; null when the dialog on this image is over (budget
  /// spent or every entry known) or every image is done.
  const Question* question() const { return done() ? nullptr : dialog_->pending(); }
  /// The pending question's id: how many questions the policy asked before it in this
  /// session (answered, or left behind by next_image); -1 when none waits. Counted, not
  /// stored, so a resumed session numbers its questions as the first run did.
  int question_id() const { return question() ? asked_ - 1 : -1; }
  /// The replies the pending question accepts: the asked concept's states, in schema order,
  /// then ambiguous_question and invalid_question.
  std::vector<std::string> choices() const;
  const GraphMemory& memory() const { return dialog_->memory(); }
  const std::vector<AskAnswer>& answers() const { return answers_; }
  const AskConfig& config() const { return config_; }
  /// The last "next image": what the visual system trained on, and what changed.
  const AskTraining& last_training() const { return training_note_; }

  /// The person's reply to the pending question: f_o, then the policy's next question.
  /// Throws AskRequestError (changing nothing) for a reply that is not one of choices().
  void answer(const std::string& reply);
  /// The same, for a reply that names its question: one sent twice (or late, or to a
  /// question not yet asked) is refused with AskRequestError(wrong_time), changing
  /// nothing, instead of being taken as the reply to the question after it.
  void answer(int question_id, const std::string& reply);
  /// The person labels object `object` of image `image` (the current one): its `concept` is
  /// `state`. The memory takes it as it takes an answer (one-hot, top-down), the session file
  /// and the labels record it as the person's, an undo takes it back, and the visual system
  /// trains on it after the image. It uses no question of the budget, and a question waiting
  /// stays waiting. Allowed while a question waits and after the dialog on the image is over.
  /// The label the entry already holds from the person (sent twice) changes nothing.
  /// Throws AskRequestError: bad_reply for an object, concept or state the image does not
  /// have, wrong_time for another image than the current one.
  void label(int image, int object, const std::string& concept_name, const std::string& state);
  /// Ends the dialog on the current image (whether or not questions remain): the visual
  /// system trains on every final memory so far, and the next image starts.
  void next_image();
  /// The same, naming the image it leaves (position()): a resent request is refused with
  /// AskRequestError(wrong_time) instead of skipping the image after it.
  void next_image(int from_image);

  /// The session file without its last reply, positioned at the question that reply
  /// answered (undoing a "next image" after it too). Plug-ins keep state that cannot be
  /// rolled back, so an undo replays this file into a fresh session instead of reversing
  /// this one. Throws AskRequestError(wrong_time) unless `question_id` is the last reply's:
  /// a resent undo must not take back the reply before it.
  nlohmann::ordered_json session_before_last(ReplyId last) const;
  nlohmann::ordered_json session_before_last(int question_id) const {
    return session_before_last(ReplyId{false, question_id});
  }
  /// The reply an undo would take back (ReplyId::id -1 when there is none).
  ReplyId last_reply() const;

  /// Feeds the replies of a session file (session_json's layout) through this fresh session.
  /// Each recorded question must be the one the policy asks again, so a file made with
  /// another policy, vision, seed or dataset is refused (curio::Error naming the reply).
  void replay(const nlohmann::json& session, const std::string& source_name);

  /// GET /api/state (docs/ask.md): image, position, question, beliefs.
  nlohmann::ordered_json state_json() const;
  /// The session file: dataset identity, configuration, position and every reply.
  nlohmann::ordered_json session_json() const;
  /// The person's labels in curio-data import-boxes' input format: every object whose every
  /// concept the person has answered (the last answer wins), in dataset order.
  /// With `incomplete`, also "incomplete": the objects answered about but not about every
  /// concept, current image included, with the states given so far (GET /api/labels: every
  /// answer shows, while import-boxes needs whole objects).
  nlohmann::ordered_json labels_json(bool incomplete = false) const;

 private:
  void begin_image();
  void ask_next();
  void note_training();        ///< step 2.4 for the current image, noted in training_note_
  void check_waiting() const;  ///< AskRequestError(wrong_time) unless a question waits
  /// AskRequestError(wrong_time) unless `image` is position(): a request resent after the
  /// person moved on.
  void check_current_image(int image) const;
  Answer parse_reply(const std::string& reply) const;
  nlohmann::ordered_json answer_json(const AskAnswer& a) const;
  /// state_json's counts of answers and labels and what an undo would take back.
  void add_replies(nlohmann::ordered_json& j) const;
  /// state_json's "last": the last question answered on the current image; null if none.
  nlohmann::ordered_json last_json() const;
  /// Per object of the current image: its box and, per concept, the memory's state and
  /// source and the visual system's guess (state_json's "beliefs").
  nlohmann::ordered_json beliefs_json() const;

  /// The answer or label that set entry (object, concept) of the current image last; null
  /// when none did (f_v or nothing).
  const AskAnswer* last_writer(int object, int concept_index) const;
  int labels_given() const;

  const Dataset* data_;
  Agent agent_;
  AskConfig config_;
  RolloutOptions options_;  ///< config_'s rounds, dialog_end, threshold_floor and training
  Saver saver_;
  std::unique_ptr<EpisodeDialog> dialog_;

  int position_ = 0;
  int asked_ = 0;  ///< questions the policy asked in this session, the pending one included
  std::vector<AskAnswer> answers_;
  AskTraining training_note_;
};

}  // namespace curio
