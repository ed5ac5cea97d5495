// SPDX-License-Identifier: MIT
// Algorithm 1 with a person as the Oracle (curio/engine/ask/ask_session.hpp).
#include <curio/engine/ask/ask_session.hpp>

#include <algorithm>
#include <map>

#include <curio/engine/host/plugin_loader.hpp>

namespace curio {
namespace {

using ojson = nlohmann::ordered_json;

const char* source_name(BeliefSource s) {
  switch (s) {
    case BeliefSource::bottom_up: return "vision";
    case BeliefSource::top_down: return "answer";
    default: return "unknown";
  }
}

ojson reference_json(int reference) { return reference >= 0 ? ojson(reference) : ojson(nullptr); }

ojson program_json(const Program& program) {
  ojson nodes = ojson::array();
  for (const ProgramNode& n : program)
    nodes.push_back(
        {{"function", n.function}, {"inputs", n.inputs}, {"value_inputs", n.value_inputs}});
  return nodes;
}

/// Checked reads from a session file that a person may have edited: every failure names
/// the field, and none is a crash.
struct Reader {
  const std::string& file;
  [[noreturn]] void fail(const std::string& where, const std::string& what) const {
    throw Error(file + ": " + where + ": " + what + " (is this a curio-ask session file?)");
  }
  const nlohmann::json& at(const nlohmann::json& j, const std::string& key,
                           const std::string& where) const {
    if (!j.is_object() || !j.contains(key)) fail(where, "missing \"" + key + "\"");
    return j[key];
  }
  int integer(const nlohmann::json& j, const std::string& key, const std::string& where) const {
    const auto& v = at(j, key, where);
    if (!v.is_number_integer()) fail(where + "." + key, "expected an integer");
    return v.get<int>();
  }
  std::string text(const nlohmann::json& j, const std::string& key,
                   const std::string& where) const {
    const auto& v = at(j, key, where);
    if (!v.is_string()) fail(where + "." + key, "expected a string");
    return v.get<std::string>();
  }
};

RolloutOptions dialog_options(const AskConfig& config) {
  RolloutOptions o;
  o.dialog = config.dialog;
  return o;
}

}  // namespace

std::string quoted_excerpt(const std::string& text, size_t max) {
  size_t end = std::min(text.size(), max);
  while (end > 0 && end < text.size() && (static_cast<unsigned char>(text[end]) & 0xC0) == 0x80)
    --end;
  std::string out = "'";
  for (size_t i = 0; i < end; ++i) {
    const unsigned char c = static_cast<unsigned char>(text[i]);
    out += c < 0x20 || c == 0x7F ? '?' : text[i];
  }
  if (end == text.size()) return out + "'";
  return out + "...' (" + std::to_string(text.size()) + " bytes)";
}

AskSession::AskSession(const Dataset& data, Policy& policy, std::string policy_name,
                       VisualSystem& vision, std::string vision_name, AskConfig config)
    : data_(&data),
      agent_{&policy, &vision, std::move(policy_name), std::move(vision_name)},
      config_(std::move(config)),
      options_(dialog_options(config_)) {
  if (data.size() == 0) throw Error("the dataset '" + data.directory + "' has no images");
  if (config_.dialog.rounds < 1) throw Error("--rounds must be at least 1");
  // run_episode's episode: the same seed gives the same streams, so the same dialogs.
  dialog_ =
      std::make_unique<EpisodeDialog>(*data.schema, agent_, options_, data.size(), config_.seed);
  begin_image();
}

void AskSession::begin_image() {
  if (done()) {
    dialog_->end_episode();
    return;
  }
  // No truth: the person is the Oracle, so the reward and recall a policy sees are 0. The
  // shipped policies use them only to learn (curio-train), never to choose.
  dialog_->begin_image(data_->view.images[position_], nullptr, position_);
  ask_next();
}

void AskSession::ask_next() {
  if (dialog_->done()) return;  // the budget is spent, or the experiment's dialog_end says so
  dialog_->ask();
  ++asked_;
}

std::vector<std::string> AskSession::choices() const {
  if (!question()) return {};
  std::vector<std::string> out = data_->schema->concepts[question()->choice.concept_index].states;
  out.push_back(kAmbiguousReply);
  out.push_back(kInvalidReply);
  return out;
}

void AskSession::check_waiting() const {
  if (!question())
    throw AskRequestError(AskRequestError::wrong_time,
                          done() ? "every image is done; there is no question to answer"
                                 : "no question is waiting on this image (the dialog is over); "
                                   "go on with the next image");
}

Answer AskSession::parse_reply(const std::string& reply) const {
  check_waiting();
  const int a = question()->choice.concept_index;
  const Concept& c = data_->schema->concepts[a];
  Answer out;
  if (reply == kAmbiguousReply) {
    out.kind = ReplyKind::ambiguous_question;
  } else if (reply == kInvalidReply) {
    out.kind = ReplyKind::invalid_question;
  } else if (const int state = c.index_of(reply); state >= 0) {
    out.kind = ReplyKind::answer;
    out.value = reply;
    out.concept_index = a;
    out.state = state;
  } else {
    std::string known;
    for (const auto& s : choices()) known += (known.empty() ? "" : ", ") + s;
    throw AskRequestError(AskRequestError::bad_reply, quoted_excerpt(reply) +
                                                          " is not a reply to a question about " +
                                                          c.name + "; expected one of: " + known);
  }
  return out;
}

void AskSession::answer(const std::string& reply) {
  const Answer answer = parse_reply(reply);
  AskAnswer record{position_,        round() + 1, question()->choice,
                   question()->text, reply,       question_id()};
  if (saver_) {
    // The file first: a reply is either saved and applied, or neither.
    ojson file = session_json();
    file["answers"].push_back(answer_json(record));
    file["position"]["round"] = record.round;
    saver_(file);
  }
  answers_.push_back(record);
  dialog_->answer(answer);  // f_o; the policy observes
  ask_next();
}

void AskSession::answer(int question_id, const std::string& reply) {
  check_waiting();
  const int waiting = this->question_id();
  if (question_id != waiting)
    throw AskRequestError(
        AskRequestError::wrong_time,
        "question " + std::to_string(question_id) +
            (question_id < waiting ? " is already answered or passed" : " has not been asked") +
            "; the question waiting is " + std::to_string(waiting) + " (GET /api/state)");
  answer(reply);
}

void AskSession::label(int image, int object, const std::string& concept_name,
                       const std::string& state) {
  if (done()) throw AskRequestError(AskRequestError::wrong_time, "every image is done");
  check_current_image(image);
  const AttributeSchema& schema = *data_->schema;
  const int objects = dialog_->memory().num_objects();
  if (object < 0 || object >= objects)
    throw AskRequestError(AskRequestError::bad_reply,
                          "object " + std::to_string(object) +
                              " is not on this image (it has objects 0 to " +
                              std::to_string(objects - 1) + ")");
  const int a = schema.index_of(concept_name);
  if (a < 0) {
    std::string known;
    for (const Concept& c : schema.concepts) known += (known.empty() ? "" : ", ") + c.name;
    throw AskRequestError(AskRequestError::bad_reply,
                          quoted_excerpt(concept_name) + " is not a concept of schema '" +
                              schema.name + "'; expected one of: " + known);
  }
  const int l = schema.concepts[a].index_of(state);
  if (l < 0) {
    std::string known;
    for (const auto& st : schema.concepts[a].states) known += (known.empty() ? "" : ", ") + st;
    throw AskRequestError(AskRequestError::bad_reply,
                          quoted_excerpt(state) + " is not a state of " + schema.concepts[a].name +
                              "; expected one of: " + known);
  }
  // The same label again (a double click, a resent request) is the label already given.
  if (const AskAnswer* last = last_writer(object, a); last && last->label && last->reply == state)
    return;
  AskAnswer record{position_, round(), {object, a, -1}, "", state, labels_given(), true};
  if (saver_) {
    ojson file = session_json();
    file["answers"].push_back(answer_json(record));
    saver_(file);
  }
  answers_.push_back(record);
  dialog_->label(object, a, l);
}

int AskSession::labels_given() const {
  return static_cast<int>(
      std::count_if(answers_.begin(), answers_.end(), [](const AskAnswer& a) { return a.label; }));
}

ReplyId AskSession::last_reply() const {
  if (answers_.empty()) return {};
  return {answers_.back().label, answers_.back().question_id};
}

const AskAnswer* AskSession::last_writer(int object, int concept_index) const {
  for (auto it = answers_.rbegin(); it != answers_.rend() && it->image == position_; ++it)
    if (it->choice.target == object && it->choice.concept_index == concept_index &&
        data_->schema->concepts[concept_index].index_of(it->reply) >= 0)
      return &*it;
  return nullptr;
}

void AskSession::note_training() {
  const ImageRef& image = data_->view.images[position_];
  const GraphMemory& memory = dialog_->memory();
  AskTraining note;
  note.image = position_;
  for (int k = 0; k < memory.num_objects(); ++k) {
    int known = 0;
    for (int a = 0; a < memory.num_concepts(); ++a) known += memory.known_state(k, a) >= 0;
    note.labels += known;
    note.objects += known > 0;
  }
  note.trained = dialog_->end_image();
  // The guesses on the image left, before and after: predicting is pure (run_episode
  // measures recognition between images the same way), so this changes no later step.
  VisualGraph after;
  if (note.trained) agent_.predict(image, memory.num_concepts(), after);
  for (int k = 0; k < memory.num_objects(); ++k)
    for (int a = 0; a < memory.num_concepts(); ++a) {
      ++note.guesses;
      note.changed += note.trained && after.argmax(k, a) != dialog_->visual().argmax(k, a);
    }
  training_note_ = note;
}

void AskSession::check_current_image(int image) const {
  if (image != position_)
    throw AskRequestError(AskRequestError::wrong_time,
                          "image " + std::to_string(image) +
                              (image < position_ ? " is already done" : " is not reached yet") +
                              "; the current image is " + std::to_string(position_) +
                              " (GET /api/state)");
}

void AskSession::next_image(int from_image) {
  if (!done()) check_current_image(from_image);
  next_image();
}

void AskSession::next_image() {
  if (done()) throw AskRequestError(AskRequestError::wrong_time, "every image is done");
  if (saver_) {
    ojson file = session_json();
    file["position"] = {
        {"image", position_ + 1}, {"round", 0}, {"done", position_ + 1 >= num_images()}};
    saver_(file);
  }
  note_training();
  ++position_;
  begin_image();
}

ojson AskSession::session_before_last(ReplyId wanted) const {
  if (answers_.empty())
    throw AskRequestError(AskRequestError::wrong_time, "there is no reply to undo");
  const AskAnswer& last = answers_.back();
  if (wanted.label != last.label || wanted.id != last.question_id) {
    const auto name = [](bool label, int id) {
      return (label ? "label " : "question ") + std::to_string(id);
    };
    throw AskRequestError(AskRequestError::wrong_time, name(wanted.label, wanted.id) +
                                                           " is not the last reply; only " +
                                                           name(last.label, last.question_id) +
                                                           " can be undone (GET /api/state)");
  }
  ojson file = session_json();
  file["answers"].erase(file["answers"].end() - 1);
  // A label used no round: the image stands where it stood when it was given.
  file["position"] = {
      {"image", last.image}, {"round", last.label ? last.round : last.round - 1}, {"done", false}};
  return file;
}

void AskSession::replay(const nlohmann::json& session, const std::string& file) {
  const Reader r{file};
  const auto& list = r.at(session, "answers", "session");
  if (!list.is_array()) r.fail("answers", "expected a list");
  const auto& pos = r.at(session, "position", "session");
  const int image = r.integer(pos, "image", "position");
  const int at_round = r.integer(pos, "round", "position");
  if (image < 0 || image > num_images())
    r.fail("position.image", "image " + std::to_string(image) + " is not in this dataset of " +
                                 std::to_string(num_images()) + " images");
  const Saver saver = std::move(saver_);  // nothing is saved while the file is read back
  saver_ = nullptr;
  for (size_t i = 0; i < list.size(); ++i) {
    const std::string where = "answers[" + std::to_string(i) + "]";
    const auto& a = list[i];
    const int at_image = r.integer(a, "image", where);
    if (at_image < position_ || at_image >= num_images())
      r.fail(where + ".image", "image " + std::to_string(at_image) + " is out of order or range");
    while (position_ < at_image) next_image();
    if (a.contains("label")) {
      // A label stands where it was given: after as many answers on its image.
      if (r.integer(a, "round", where) != round())
        r.fail(where + ".round",
               "a label given after " + std::to_string(r.integer(a, "round", where)) +
                   " answers replays after " + std::to_string(round()) + " (was it edited?)");
      try {
        label(at_image, r.integer(a, "object", where), r.text(a, "concept", where),
              r.text(a, "label", where));
      } catch (const AskRequestError& e) {
        r.fail(where, e.what());
      }
      continue;
    }
    const int target = r.integer(a, "target", where);
    const std::string concept_name = r.text(a, "concept", where);
    const auto& ref = r.at(a, "reference", where);
    if (!ref.is_null() && !ref.is_number_integer())
      r.fail(where + ".reference", "expected an integer or null");
    const QuestionChoice recorded{target, data_->schema->index_of(concept_name),
                                  ref.is_null() ? -1 : ref.get<int>()};
    const std::string text = r.text(a, "question", where);
    // The policy must ask the same question again; otherwise the file belongs to another
    // configuration, and going on would attach its replies to the wrong questions.
    if (!question() || !(question()->choice == recorded) || question()->text != text)
      throw Error(file + ": " + where + " (image " + std::to_string(at_image) + ", round " +
                  std::to_string(round() + 1) + ") does not replay: the session recorded \"" +
                  text + "\" but now " +
                  (question() ? "the policy asks \"" + question()->text + "\""
                              : std::string("no question is asked")) +
                  "; was it made with another --policy, --vision, --seed, --rounds or dataset?");
    try {
      answer(r.text(a, "answer", where));
    } catch (const AskRequestError& e) {
      r.fail(where + ".answer", e.what());
    }
  }
  while (position_ < image) next_image();
  saver_ = saver;
  if (position_ != image || round() != at_round)
    throw Error(file + ": the replies replay to image " + std::to_string(position_) + " round " +
                std::to_string(round()) + ", but the file says image " + std::to_string(image) +
                " round " + std::to_string(at_round) + " (was it edited?)");
}

ojson AskSession::answer_json(const AskAnswer& a) const {
  if (a.label)
    return {{"image", a.image},
            {"round", a.round},
            {"object", a.choice.target},
            {"concept", data_->schema->concepts[a.choice.concept_index].name},
            {"label", a.reply}};
  return {{"image", a.image},
          {"round", a.round},
          {"target", a.choice.target},
          {"concept", data_->schema->concepts[a.choice.concept_index].name},
          {"reference", reference_json(a.choice.reference)},
          {"question", a.question},
          {"answer", a.reply}};
}

ojson AskSession::session_json() const {
  ojson j;
  j["format"] = "curio-ask-session";
  j["version"] = 1;
  j["dataset"] = {{"directory", data_->directory},
                  {"scenes_hash", data_->content_hash},
                  {"images", num_images()},
                  {"schema", data_->schema->name}};
  auto texts = [](const std::map<std::string, std::string>& m) {
    ojson o = ojson::object();
    for (const auto& [key, text] : m) o[key] = text;
    return o;
  };
  j["config"] = {{"policy", config_.policy},
                 {"params", texts(config_.params)},
                 {"dialog_end", dialog_end_name(config_.dialog.dialog_end)},
                 {"vision", config_.vision},
                 {"vision_params", texts(config_.vision_params)},
                 {"rounds", config_.dialog.rounds},
                 {"seed", config_.seed},
                 {"threshold_floor", config_.dialog.threshold_floor},
                 {"training",
                  {{"enabled", config_.dialog.training.enabled},
                   {"steps", config_.dialog.training.steps},
                   {"learning_rate", config_.dialog.training.learning_rate},
                   {"lr_decay", config_.dialog.training.lr_decay},
                   {"min_labels_per_state", config_.dialog.training.min_labels_per_state}}}};
  // Only when set: a session of the default wording keeps its earlier bytes.
  if (config_.dialog.composer.describe_asked_concept) j["config"]["describe_asked_concept"] = true;
  j["position"] = {{"image", position_}, {"round", round()}, {"done", done()}};
  j["answers"] = ojson::array();
  for (const AskAnswer& a : answers_) j["answers"].push_back(answer_json(a));
  return j;
}

ojson AskSession::state_json() const {
  const AttributeSchema& schema = *data_->schema;
  ojson j;
  ojson concepts = ojson::array();
  for (const Concept& c : schema.concepts)
    concepts.push_back({{"name", c.name}, {"states", c.states}});
  j["schema"] = {{"name", schema.name}, {"concepts", concepts}};
  j["images"] = num_images();
  j["image_index"] = position_;
  j["done"] = done();
  j["rounds"] = config_.dialog.rounds;
  j["round"] = round();
  {
    ojson params = ojson::object();
    for (const auto& [key, text] : config_.params) params[key] = text;
    j["agent"] = {{"label", config_.label},
                  {"policy", config_.policy},
                  {"params", params},
                  {"rounds_from", config_.rounds_from}};
  }
  // Labels kept per concept and how many it needs before the visual system trains it.
  j["labels"] = ojson::array();
  if (dialog_) {
    const VisionUpdater& u = dialog_->vision_updater();
    for (int a = 0; a < schema.num_concepts(); ++a)
      j["labels"].push_back({{"concept", schema.concepts[a].name},
                             {"have", u.labels_per_concept()[a]},
                             {"need", u.labels_needed(a)}});
  }
  add_replies(j);
  const AskTraining& t = training_note_;
  j["trained"] =
      t.image < 0 ? ojson(nullptr)
                  : ojson{{"image", t.image},     {"labels", t.labels},   {"objects", t.objects},
                          {"trained", t.trained}, {"guesses", t.guesses}, {"changed", t.changed}};
  if (done()) {
    j["image"] = nullptr;
    j["question"] = nullptr;
    j["last"] = nullptr;
    j["beliefs"] = ojson::array();
    return j;
  }
  const ImageRef& image = data_->view.images[position_];
  j["image"] = data_->scenes[position_].image_filename;
  j["width"] = image.width;
  j["height"] = image.height;
  j["dialog_over"] = !question();
  if (question()) {
    const QuestionChoice& c = question()->choice;
    j["question"] = {{"id", question_id()},
                     {"text", question()->text},
                     {"choices", choices()},
                     {"target", c.target},
                     {"reference", reference_json(c.reference)},
                     {"concept", schema.concepts[c.concept_index].name},
                     {"program", program_json(question()->program)}};
  } else {
    j["question"] = nullptr;
  }
  j["last"] = last_json();
  j["beliefs"] = beliefs_json();
  return j;
}

void AskSession::add_replies(ojson& j) const {
  const int labels = labels_given();
  j["answers"] = static_cast<int>(answers_.size()) - labels;
  // The reply POST /api/undo takes back: the last one of all, which may be on an image
  // already left (last is only the current image's). An answer is named by its question's
  // id (undo_id), a label by its own (undo_label, with what it said in last_label).
  const ReplyId undo = last_reply();
  j["undo_id"] = undo.id >= 0 && !undo.label ? ojson(undo.id) : ojson(nullptr);
  if (labels > 0) {
    j["labels_given"] = labels;
    j["undo_label"] = undo.id >= 0 && undo.label ? ojson(undo.id) : ojson(nullptr);
    if (undo.label) {
      const AskAnswer& l = answers_.back();
      j["last_label"] = {{"id", l.question_id},
                         {"image", l.image},
                         {"object", l.choice.target},
                         {"concept", data_->schema->concepts[l.choice.concept_index].name},
                         {"state", l.reply}};
    }
  }
}

ojson AskSession::last_json() const {
  const Question* last = dialog_->last_question();
  if (!last) return nullptr;
  const QuestionChoice& c = last->choice;
  // Labels given since do not count: this is the last *answer*.
  const AskAnswer& reply = *std::find_if(answers_.rbegin(), answers_.rend(),
                                         [](const AskAnswer& a) { return !a.label; });
  return {{"id", reply.question_id},
          {"round", round()},
          {"text", last->text},
          {"answer", reply.reply},
          {"target", c.target},
          {"reference", reference_json(c.reference)},
          {"concept", data_->schema->concepts[c.concept_index].name}};
}

ojson AskSession::beliefs_json() const {
  const AttributeSchema& schema = *data_->schema;
  const ImageRef& image = data_->view.images[position_];
  const GraphMemory& memory = dialog_->memory();
  ojson beliefs = ojson::array();
  for (int k = 0; k < memory.num_objects(); ++k) {
    const Box& b = image.boxes[k];
    ojson per = ojson::array();
    for (int a = 0; a < memory.num_concepts(); ++a) {
      const int known = memory.known_state(k, a);
      double p = 0.0;
      const int guess = dialog_->visual().argmax(k, a, &p);
      const AskAnswer* writer = known >= 0 ? last_writer(k, a) : nullptr;
      per.push_back(
          {{"concept", schema.concepts[a].name},
           {"state", known >= 0 ? ojson(schema.concepts[a].states[known]) : ojson(nullptr)},
           {"source", writer && writer->label ? "label" : source_name(memory.source(k, a))},
           {"guess", schema.concepts[a].states[guess]},
           {"p", p}});
    }
    beliefs.push_back({{"object", k}, {"box", {b.x1, b.y1, b.x2, b.y2}}, {"concepts", per}});
  }
  return beliefs;
}

ojson AskSession::labels_json(bool incomplete) const {
  const AttributeSchema& schema = *data_->schema;
  // (image, object) -> state per concept; a later answer overwrites, as f_o does.
  std::map<std::pair<int, int>, std::vector<int>> labels;
  for (const AskAnswer& a : answers_) {
    const int state = schema.concepts[a.choice.concept_index].index_of(a.reply);
    if (state < 0) continue;  // ambiguous or invalid: the person said nothing about it
    auto& row = labels[{a.image, a.choice.target}];
    row.resize(schema.num_concepts(), -1);
    row[a.choice.concept_index] = state;
  }
  // import-boxes needs every concept of an object: incomplete objects go to their own list.
  ojson complete = ojson::array(), partial = ojson::array();
  for (const auto& [key, states] : labels) {
    const bool whole = std::find(states.begin(), states.end(), -1) == states.end();
    if (!whole && !incomplete) continue;
    ojson& images = whole ? complete : partial;
    const auto [image, object] = key;
    const std::string& file = data_->scenes[image].image_filename;
    if (images.empty() || images.back()["file"] != file)
      images.push_back({{"file", file}, {"objects", ojson::array()}});
    ojson l = ojson::object();
    for (int a = 0; a < schema.num_concepts(); ++a)
      if (states[a] >= 0) l[schema.concepts[a].name] = schema.concepts[a].states[states[a]];
    const Box& b = data_->view.images[image].boxes[object];
    images.back()["objects"].push_back(
        {{"object", object}, {"bbox", {b.x1, b.y1, b.x2, b.y2}}, {"labels", l}});
  }
  ojson out = {{"schema", schema.name}, {"images", complete}};
  if (incomplete) out["incomplete"] = partial;
  return out;
}

}  // namespace curio
