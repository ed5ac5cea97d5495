// SPDX-License-Identifier: MIT
// Algorithm 1 (curio/engine/rollout.hpp).
#include <curio/engine/rollout.hpp>

#include <cmath>

#include <curio/core/composer.hpp>
#include <curio/engine/plugin_loader.hpp>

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

void check_policy_choice(const QuestionChoice& c, int objects, int concepts, bool one_hop_allowed,
                         const std::string& policy) {
  const bool ok = c.target >= 0 && c.target < objects && c.concept_index >= 0 &&
                  c.concept_index < concepts && c.reference >= -1 && c.reference < objects &&
                  c.reference != c.target;
  if (!ok)
    throw PluginError(policy, "choose() returned an illegal choice (target " +
                                  std::to_string(c.target) + ", concept " +
                                  std::to_string(c.concept_index) + ", reference " +
                                  std::to_string(c.reference) + ") for " +
                                  std::to_string(objects) + " objects and " +
                                  std::to_string(concepts) + " concepts");
  if (c.reference >= 0 && !one_hop_allowed)
    throw PluginError(policy, "choose() picked a reference but its traits say asks_one_hop=false");
}

double begin_image_memory(const AttributeSchema& schema, const ImageRef& image, int position,
                          int num_images, double threshold_floor, VisualSystem& vision,
                          const std::string& vision_name, VisualGraph& visual,
                          GraphMemory& memory) {
  const int k_objects = static_cast<int>(image.boxes.size());
  const int concepts = schema.num_concepts();
  call_plugin(vision_name, "predict", [&] { vision.predict(image, visual); });
  if (visual.num_objects() != k_objects || visual.num_concepts() != concepts)
    throw PluginError(vision_name, "predict() returned " + std::to_string(visual.num_objects()) +
                                       " objects x " + std::to_string(visual.num_concepts()) +
                                       " concepts for an image with " +
                                       std::to_string(k_objects) + " x " +
                                       std::to_string(concepts));
  memory.reset(schema, k_objects);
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

void VisionUpdater::after_image(const ImageRef& image, const GraphMemory& memory, int position,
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
  if (!training_.enabled) return;
  request_.concept_active.assign(concepts, false);
  bool any_active = false;
  for (int a = 0; a < concepts; ++a) {
    request_.concept_active[a] =
        labels_per_concept_[a] >= training_.min_labels_per_state * schema_->concepts[a].size();
    any_active = any_active || request_.concept_active[a];
  }
  request_.learning_rate = training_.learning_rate * std::pow(training_.lr_decay, position);
  if (any_active) call_plugin(vision_name, "train", [&] { vision.train(request_); });
}

double recognition_accuracy(const Dataset& data, const std::vector<int>& images,
                            VisualSystem& vision, const std::string& vision_name) {
  long hit = 0, total = 0;
  VisualGraph predicted;
  for (int index : images) {
    const Scene& truth = data.scenes[index];
    call_plugin(vision_name, "predict", [&] { vision.predict(data.view.images[index], predicted); });
    for (int k = 0; k < truth.num_objects(); ++k)
      for (int a = 0; a < data.schema->num_concepts(); ++a) {
        hit += predicted.argmax(k, a) == truth.objects[k].states[a];
        ++total;
      }
  }
  return total ? static_cast<double>(hit) / total : 0.0;
}

EpisodeLog run_episode(const Dataset& data, const std::vector<int>& images, const Agent& agent,
                       const RolloutOptions& options, uint64_t seed,
                       const std::vector<int>& heldout) {
  const AttributeSchema& schema = *data.schema;
  const int num_images = static_cast<int>(images.size());
  const int concepts = schema.num_concepts();
  Rng master(seed);
  Rng policy_rng = master.derive(1);
  const uint64_t vision_seed = master.derive(2).next_u64();

  EpisodeLog log;
  log.rounds.reserve(static_cast<size_t>(num_images) * (options.rounds + 1));
  call_plugin(agent.vision_name, "reset", [&] { agent.vision->reset(vision_seed); });
  if (options.initial_vision_state && !options.initial_vision_state->empty())
    call_plugin(agent.vision_name, "load_state",
                [&] { agent.vision->load_state(*options.initial_vision_state); });
  EpisodeInfo episode{num_images, options.training_policy, master.derive(3).next_u64(),
                      options.training_policy && options.defer_update};
  call_plugin(agent.policy_name, "begin_episode", [&] { agent.policy->begin_episode(episode); });
  const PolicyTraits traits = agent.policy->traits();

  auto measure = [&](int seen) {
    if (options.recognition_every <= 0 || heldout.empty()) return;
    log.recognition.push_back(
        {seen, recognition_accuracy(data, heldout, *agent.vision, agent.vision_name)});
  };
  measure(0);

  VisionUpdater updater(schema, options.training);
  GraphMemory memory;
  VisualGraph visual;
  BeliefComposer composer;
  Question question;
  Answer answer;

  for (int i = 0; i < num_images; ++i) {
    const int index = images[i];
    const Scene& truth = data.scenes[index];
    const ImageRef& image = data.view.images[index];
    const int k_objects = truth.num_objects();

    const double tau = begin_image_memory(schema, image, i, num_images, options.threshold_floor,
                                          *agent.vision, agent.vision_name, visual, memory);
    composer.bind(schema, memory, image.boxes, image.width, image.height);
    call_plugin(agent.policy_name, "begin_image",
                [&] { agent.policy->begin_image(k_objects, concepts); });

    RoundRecord row;
    row.image = i;
    row.dataset_index = index;
    row.num_objects = k_objects;
    row.recall = memory.recall(truth);
    count_known(memory, truth, row);
    log.rounds.push_back(row);

    ImageRecord image_record{i, index, k_objects, 0, tau};
    bool over = false;
    const Question* last_q = nullptr;
    const Answer* last_a = nullptr;
    for (int t = 1; t <= options.rounds; ++t) {
      RoundRecord r;
      r.image = i;
      r.dataset_index = index;
      r.num_objects = k_objects;
      r.round = t;
      over = over || dialog_done(memory, options.dialog_end);
      if (over) {
        r.recall = log.rounds.back().recall;
        count_known(memory, truth, r);
        log.rounds.push_back(std::move(r));
        continue;
      }
      RoundState state;
      state.memory = &memory;
      state.boxes = &image.boxes;
      state.image_width = image.width;
      state.image_height = image.height;
      state.round = t;
      state.budget = options.rounds;
      state.last_question = last_q;
      state.last_answer = last_a;
      state.composer = &composer;
      state.visual = &visual;
      const QuestionChoice choice = call_plugin(
          agent.policy_name, "choose", [&] { return agent.policy->choose(state, policy_rng); });
      check_policy_choice(choice, k_objects, concepts, traits.asks_one_hop, agent.policy_name);
      question = composer.compose(choice);
      answer = call_plugin(agent.oracle_name, "answer",
                           [&] { return agent.oracle->answer(question, truth); });
      apply_reply(memory, choice, answer);  // f_o
      r.played = true;
      r.choice = choice;
      r.kind = answer.kind;
      r.question = question.text;
      r.answer = answer.text();
      r.recall = memory.recall(truth);
      r.reward = r.recall - log.rounds.back().recall;
      count_known(memory, truth, r);
      ++image_record.dialog_length;
      RoundOutcome outcome;
      outcome.question = &question;
      outcome.answer = &answer;
      outcome.reward = r.reward;
      outcome.recall = r.recall;
      outcome.dialog_over = t == options.rounds || dialog_done(memory, options.dialog_end);
      call_plugin(agent.policy_name, "observe", [&] { agent.policy->observe(outcome); });
      last_q = &question;
      last_a = &answer;
      log.rounds.push_back(std::move(r));
    }
    log.images.push_back(image_record);

    updater.after_image(image, memory, i, *agent.vision, agent.vision_name);
    if ((i + 1) % std::max(1, options.recognition_every) == 0 || i + 1 == num_images)
      measure(i + 1);
  }
  call_plugin(agent.policy_name, "end_episode", [&] { agent.policy->end_episode(); });
  return log;
}

}  // namespace curio
