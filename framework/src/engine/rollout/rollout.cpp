// SPDX-License-Identifier: MIT
// Algorithm 1 (curio/engine/rollout/rollout.hpp).
#include <curio/engine/rollout/rollout.hpp>

#include <algorithm>
#include <cmath>

#include <curio/core/composer.hpp>
#include <curio/engine/rollout/metrics.hpp>
#include <curio/engine/rollout/question_bound.hpp>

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

}  // namespace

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
    request_.concept_active[a] = labels_per_concept_[a] >= labels_needed(a);
    any_active = any_active || request_.concept_active[a];
  }
  request_.learning_rate = training_.learning_rate * std::pow(training_.lr_decay, position);
  if (any_active) call_plugin(vision_name, "train", [&] { vision.train(request_); });
  return any_active;
}

int VisionUpdater::labels_needed(int concept_index) const {
  return training_.min_labels_per_state * static_cast<int>(schema_->concepts[concept_index].size());
}

EpisodeDialog::EpisodeDialog(const AttributeSchema& schema, const Agent& agent,
                             const RolloutOptions& options, int num_images, uint64_t seed)
    : schema_(schema),
      agent_(agent),
      options_(options),
      num_images_(num_images),
      updater_(schema, options.dialog.training) {
  Rng master(seed);
  policy_rng_ = master.derive(1);
  const uint64_t vision_seed = master.derive(2).next_u64();
  const EpisodeInfo episode{num_images, options.training_policy, master.derive(3).next_u64(),
                            options.training_policy && options.defer_update};
  agent.begin_episode(vision_seed, options.initial_vision_state, episode);
}

ImageRecord EpisodeDialog::begin_image(const ImageRef& image, const Scene* truth,
                                       int dataset_index) {
  ++position_;
  dataset_index_ = dataset_index;
  truth_ = truth;
  image_ = &image;
  round_ = 0;
  pending_ = false;
  last_question_ = nullptr;
  last_answer_ = nullptr;
  agent_.predict(image, schema_.num_concepts(), visual_);  // G^v
  memory_.reset(schema_, static_cast<int>(image.boxes.size()));
  const double tau =
      annealed_threshold(position_ + 1, num_images_, options_.dialog.threshold_floor);
  memory_.apply_visual(visual_, tau);  // f_v
  composer_.bind(schema_, memory_, image.boxes, image.width, image.height,
                 options_.dialog.composer);
  agent_.begin_image(num_objects(), schema_.num_concepts());
  return {position_, dataset_index, num_objects(), 0, tau};
}

bool EpisodeDialog::done() const {
  return round_ >= options_.dialog.rounds || dialog_done(memory_, options_.dialog.dialog_end);
}

RoundState EpisodeDialog::state() {
  RoundState s;
  s.memory = &memory_;
  s.boxes = &image_->boxes;
  s.image_width = image_->width;
  s.image_height = image_->height;
  s.round = round_ + 1;
  s.budget = options_.dialog.rounds;
  s.last_question = last_question_;
  s.last_answer = last_answer_;
  s.composer = &composer_;
  s.visual = &visual_;
  return s;
}

const Question& EpisodeDialog::ask() { return compose(agent_.choose(state(), policy_rng_)); }

const Question& EpisodeDialog::ask(const QuestionChoice& choice) {
  agent_.check_choice(choice, state());
  return compose(choice);
}

const Question& EpisodeDialog::compose(const QuestionChoice& choice) {
  question_ = composer_.compose(choice);
  pending_ = true;
  return question_;
}

RoundRecord EpisodeDialog::answer(const Answer& reply) {
  if (!pending_) throw Error("EpisodeDialog::answer: no question is waiting");
  const double before = truth_ ? memory_.recall(*truth_) : 0.0;
  std::swap(answered_, question_);  // the question answered stays readable (last_question)
  answer_ = reply;
  pending_ = false;
  apply_reply(memory_, answered_.choice, answer_);  // f_o
  ++round_;
  last_question_ = &answered_;
  last_answer_ = &answer_;
  RoundRecord r = record(round_);
  r.played = true;
  r.choice = answered_.choice;
  r.kind = answer_.kind;
  r.question = answered_.text;
  r.answer = answer_.text();
  r.reward = truth_ ? r.recall - before : 0.0;
  RoundOutcome outcome;
  outcome.question = &answered_;
  outcome.answer = &answer_;
  outcome.reward = r.reward;
  outcome.recall = r.recall;
  outcome.dialog_over = done();
  agent_.observe(outcome);
  return r;
}

void EpisodeDialog::label(int object, int concept_index, int state) {
  if (position_ < 0) throw Error("EpisodeDialog::label: no image is begun");
  if (object < 0 || object >= memory_.num_objects() || concept_index < 0 ||
      concept_index >= memory_.num_concepts() || state < 0 ||
      state >= schema_.concepts[concept_index].size())
    throw Error("EpisodeDialog::label: object " + std::to_string(object) + ", concept " +
                std::to_string(concept_index) + ", state " + std::to_string(state) +
                " is not an entry of this image");
  memory_.apply_answer(object, concept_index, state);
}

RoundRecord EpisodeDialog::step(const Environment& env) {
  if (!truth_) throw Error("EpisodeDialog::step: the image has no true scene for the Oracle");
  const Question& q = ask();
  return answer(env.answer(q, *truth_));
}

RoundRecord EpisodeDialog::record(int row) const {
  RoundRecord r;
  r.image = position_;
  r.dataset_index = dataset_index_;
  r.num_objects = num_objects();
  r.round = row;
  if (!truth_) return r;  // no one knows the truth: recall 0
  r.recall = memory_.recall(*truth_);
  count_known(memory_, *truth_, r);
  return r;
}

ImageBound EpisodeDialog::bound(const Environment& env) const {
  const OracleReply oracle = [&](const Question& q) { return env.answer(q, *truth_); };
  auto of = [&](const GraphMemory& start) {
    return question_bound(schema_, start, *truth_, image_->boxes, image_->width, image_->height,
                          options_.dialog.dialog_end, oracle, options_.dialog.composer);
  };
  const QuestionBound seen = of(memory_);
  const QuestionBound blind = of(GraphMemory(schema_, memory_.num_objects()));
  return {seen.entries, seen.right_at_start, seen.reachable, blind.reachable};
}

bool EpisodeDialog::end_image() {
  return updater_.after_image(*image_, memory_, position_, *agent_.vision, agent_.vision_name);
}

EpisodeLog run_episode(const Environment& env, const std::vector<int>& images, const Agent& agent,
                       const RolloutOptions& options, uint64_t seed,
                       const std::vector<int>& heldout) {
  const Dataset& data = *env.data;
  const int n = static_cast<int>(images.size());
  EpisodeLog log;
  log.budget = options.dialog.rounds;
  log.rounds.reserve(static_cast<size_t>(n) * (options.dialog.rounds + 1));
  auto measure = [&](int seen) {  // recognition on the held-out images, every k images
    if (options.recognition_every > 0 && !heldout.empty())
      log.recognition.push_back({seen, recognition_accuracy(data, heldout, agent)});
  };

  EpisodeDialog dialog(*data.schema, agent, options, n, seed);  // 1: V, pi
  measure(0);
  for (int i = 0; i < n; ++i) {  // 2: each image
    const int index = images[static_cast<size_t>(i)];
    log.images.push_back(dialog.begin_image(env.image(index), &env.truth(index), index));
    log.rounds.push_back(dialog.record(0));
    if (options.question_bound) log.bounds.push_back(dialog.bound(env));
    for (int t = 1; t <= options.dialog.rounds; ++t)  // the dialog
      log.rounds.push_back(dialog.done() ? dialog.record(t) : dialog.step(env));
    log.images.back().dialog_length = dialog.round();
    dialog.end_image();  // train V
    if ((i + 1) % std::max(1, options.recognition_every) == 0 || i + 1 == n) measure(i + 1);
  }
  dialog.end_episode();
  return log;
}

}  // namespace curio
