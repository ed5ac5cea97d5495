// SPDX-License-Identifier: MIT
// Algorithm 1 (curio/engine/rollout.hpp).
#include <curio/engine/rollout.hpp>

#include <algorithm>
#include <cmath>

#include <curio/core/composer.hpp>
#include <curio/engine/metrics.hpp>
#include <curio/engine/question_bound.hpp>

namespace curio {
namespace {

void count_known(const GraphMemory& m, const Scene& truth, RoundRecord& r) {
  r.known_bottom_up = r.known_top_down = r.correct_bottom_up = r.correct_top_down = 0;
  for (int k = 0; k < m.num_objects(); ++k)
    for (int a = 0; a < m.num_concepts(); ++a) {
      const BeliefSource s = m.source(k, a);
      const bool right = m.known_state(k, a) == truth.objects[k].states[a];
      if (s == BeliefSource::bottom_up) {
        ++r.known_bottom_up;
        r.correct_bottom_up += right;
      } else if (s == BeliefSource::top_down) {
        ++r.known_top_down;
        r.correct_top_down += right;
      }
    }
}

// One image's dialog, steps 2.1 to 2.3 of Algorithm 1: the memory, the visual beliefs it
// started from, the composer bound to both, and the last question and answer.
class ImageDialog {
 public:
  ImageDialog(const Dataset& data, const RolloutOptions& options) : data_(data), options_(options) {}

  /// G^v and f_v for image `position` of `num_images` (dataset index `index`), then the
  /// policy told a new image has begun.
  ImageRecord begin(int position, int index, int num_images, const Agent& agent) {
    position_ = position;
    index_ = index;
    truth_ = &data_.scenes[static_cast<size_t>(index)];
    image_ = &data_.view.images[static_cast<size_t>(index)];
    const double tau = begin_image_memory(*data_.schema, *image_, position, num_images,
                                          options_.threshold_floor, *agent.vision,
                                          agent.vision_name, visual_, memory_);
    composer_.bind(*data_.schema, memory_, image_->boxes, image_->width, image_->height);
    agent.begin_image(truth_->num_objects(), data_.schema->num_concepts());
    over_ = false;
    last_question_ = nullptr;
    last_answer_ = nullptr;
    return {position, index, truth_->num_objects(), 0, tau};
  }

  /// The CSV row of round t as the memory stands (round 0: right after f_v).
  RoundRecord record(int t) const {
    RoundRecord r;
    r.image = position_;
    r.dataset_index = index_;
    r.num_objects = truth_->num_objects();
    r.round = t;
    r.recall = memory_.recall(*truth_);
    count_known(memory_, *truth_, r);
    return r;
  }

  /// Round t: the policy chooses, the engine composes, the Oracle answers, f_o digests,
  /// the policy observes its reward. Once the dialog is over, the unchanged state.
  RoundRecord round(int t, const Agent& agent, Rng& rng, ImageRecord& image) {
    over_ = over_ || dialog_done(memory_, options_.dialog_end);
    if (over_) return record(t);
    const double before = memory_.recall(*truth_);
    const QuestionChoice choice = agent.choose(state(t), rng);
    question_ = composer_.compose(choice);
    answer_ = agent.answer(question_, *truth_);
    apply_reply(memory_, choice, answer_);  // f_o
    RoundRecord r = record(t);
    r.played = true;
    r.choice = choice;
    r.kind = answer_.kind;
    r.question = question_.text;
    r.answer = answer_.text();
    r.reward = r.recall - before;
    ++image.dialog_length;
    RoundOutcome outcome;
    outcome.question = &question_;
    outcome.answer = &answer_;
    outcome.reward = r.reward;
    outcome.recall = r.recall;
    outcome.dialog_over = t == options_.rounds || dialog_done(memory_, options_.dialog_end);
    agent.observe(outcome);
    last_question_ = &question_;
    last_answer_ = &answer_;
    return r;
  }

  const ImageRef& image() const { return *image_; }
  const GraphMemory& memory() const { return memory_; }

  /// The question bound from the memory as it stands (call it at round 0) and from a
  /// blind one. The bound asks the agent's Oracle; no policy sees it.
  ImageBound bound(const Agent& agent) const {
    const OracleReply oracle = [&](const Question& q) { return agent.answer(q, *truth_); };
    auto of = [&](const GraphMemory& start) {
      return question_bound(*data_.schema, start, *truth_, image_->boxes, image_->width,
                            image_->height, options_.dialog_end, oracle);
    };
    const QuestionBound seen = of(memory_);
    const QuestionBound blind = of(GraphMemory(*data_.schema, memory_.num_objects()));
    return {seen.entries, seen.right_at_start, seen.reachable, blind.reachable};
  }

 private:
  RoundState state(int t) {
    RoundState s;
    s.memory = &memory_;
    s.boxes = &image_->boxes;
    s.image_width = image_->width;
    s.image_height = image_->height;
    s.round = t;
    s.budget = options_.rounds;
    s.last_question = last_question_;
    s.last_answer = last_answer_;
    s.composer = &composer_;
    s.visual = &visual_;
    return s;
  }

  const Dataset& data_;
  const RolloutOptions& options_;
  int position_ = 0, index_ = 0;
  const Scene* truth_ = nullptr;
  const ImageRef* image_ = nullptr;
  GraphMemory memory_;
  VisualGraph visual_;
  BeliefComposer composer_;
  Question question_;
  Answer answer_;
  const Question* last_question_ = nullptr;
  const Answer* last_answer_ = nullptr;
  bool over_ = false;
};

}  // namespace

double begin_image_memory(const AttributeSchema& schema, const ImageRef& image, int position,
                          int num_images, double threshold_floor, VisualSystem& vision,
                          const std::string& vision_name, VisualGraph& visual,
                          GraphMemory& memory) {
  const Agent seeing{nullptr, &vision, nullptr, "", vision_name, ""};
  seeing.predict(image, schema.num_concepts(), visual);
  memory.reset(schema, static_cast<int>(image.boxes.size()));
  const double tau = annealed_threshold(position + 1, num_images, threshold_floor);
  memory.apply_visual(visual, tau);
  return tau;
}

bool apply_reply(GraphMemory& memory, const QuestionChoice& choice, const Answer& answer) {
  // Only an answer to the asked concept can be digested.
  if (!(answer.valid() && answer.concept_index == choice.concept_index && answer.state >= 0))
    return false;
  memory.apply_answer(choice.target, choice.concept_index, answer.state);
  return true;
}

VisionUpdater::VisionUpdater(const AttributeSchema& schema, const VisionTraining& training)
    : schema_(&schema), training_(training), labels_per_concept_(schema.num_concepts(), 0) {
  request_.steps = training.steps;
}

bool VisionUpdater::after_image(const ImageRef& image, const GraphMemory& memory, int position,
                                VisualSystem& vision, const std::string& vision_name) {
  const int concepts = schema_->num_concepts();
  // Train V on the final memories of images 1..i: every one-hot entry is a label.
  for (int k = 0; k < memory.num_objects(); ++k) {
    TrainingExample ex;
    ex.image = &image;
    ex.object = k;
    ex.labels.assign(concepts, -1);
    bool any = false;
    for (int a = 0; a < concepts; ++a) {
      ex.labels[a] = memory.known_state(k, a);
      if (ex.labels[a] >= 0) {
        ++labels_per_concept_[a];
        any = true;
      }
    }
    if (any) request_.examples.push_back(std::move(ex));
  }
  if (!training_.enabled) return false;
  request_.concept_active.assign(concepts, false);
  bool any_active = false;
  for (int a = 0; a < concepts; ++a) {
    request_.concept_active[a] =
        labels_per_concept_[a] >= training_.min_labels_per_state * schema_->concepts[a].size();
    any_active = any_active || request_.concept_active[a];
  }
  request_.learning_rate = training_.learning_rate * std::pow(training_.lr_decay, position);
  if (any_active) call_plugin(vision_name, "train", [&] { vision.train(request_); });
  return any_active;
}

EpisodeLog run_episode(const Dataset& data, const std::vector<int>& images, const Agent& agent,
                       const RolloutOptions& options, uint64_t seed,
                       const std::vector<int>& heldout) {
  const int n = static_cast<int>(images.size());
  Rng master(seed);
  Rng policy_rng = master.derive(1);
  const uint64_t vision_seed = master.derive(2).next_u64();
  const EpisodeInfo episode{n, options.training_policy, master.derive(3).next_u64(),
                            options.training_policy && options.defer_update};
  EpisodeLog log;
  log.rounds.reserve(static_cast<size_t>(n) * (options.rounds + 1));
  auto measure = [&](int seen) {  // recognition on the held-out images, every k images
    if (options.recognition_every > 0 && !heldout.empty())
      log.recognition.push_back({seen, recognition_accuracy(data, heldout, agent)});
  };

  agent.begin_episode(vision_seed, options.initial_vision_state, episode);  // 1: V, pi
  measure(0);
  VisionUpdater updater(*data.schema, options.training);
  ImageDialog dialog(data, options);
  for (int i = 0; i < n; ++i) {                                        // 2: each image
    log.images.push_back(dialog.begin(i, images[static_cast<size_t>(i)], n, agent));  // G^v, f_v
    log.rounds.push_back(dialog.record(0));
    if (options.question_bound) log.bounds.push_back(dialog.bound(agent));
    for (int t = 1; t <= options.rounds; ++t)                          // the dialog
      log.rounds.push_back(dialog.round(t, agent, policy_rng, log.images.back()));
    updater.after_image(dialog.image(), dialog.memory(), i, agent);    // train V
    if ((i + 1) % std::max(1, options.recognition_every) == 0 || i + 1 == n) measure(i + 1);
  }
  agent.end_episode();
  return log;
}

}  // namespace curio
