// SPDX-License-Identifier: MIT
// curio-ask --tty: the dialog in this terminal, numbered replies on stdin
// (apps/ask/ask_tool.hpp).
#include "ask_tool.hpp"

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <limits>
#include <sstream>

#include <curio/engine/config/tool.hpp>
#include <curio/errors.hpp>

namespace curio::ask_tool {
namespace {

std::string words(std::string s) {
  for (char& c : s) c = c == '_' ? ' ' : c;
  return s;
}

std::string reply_words(const std::string& choice) {
  if (choice == curio::kAmbiguousReply) return "I can't tell which one";
  if (choice == curio::kInvalidReply) return "There is no such object";
  return words(choice);
}

void print_beliefs(const ojson& state) {
  for (const auto& o : state["beliefs"]) {
    std::printf("  object %d:", o["object"].get<int>());
    for (const auto& c : o["concepts"]) {
      const std::string src = c["source"];
      if (src == "unknown")
        std::printf("  %s ?(%s %.2f)", c["concept"].get<std::string>().c_str(),
                    words(c["guess"].get<std::string>()).c_str(), c["p"].get<double>());
      else
        std::printf("  %s=%s%s", c["concept"].get<std::string>().c_str(),
                    words(c["state"].get<std::string>()).c_str(), src == "answer" ? "*" : "~");
    }
    std::printf("\n");
  }
  std::printf("  (* your answer, ~ visual system, ? unknown: the visual guess)\n");
}

/// "l OBJECT CONCEPT STATE" ("l 2 color red"): the person's own label; a bare "l" says how.
void label_from_tty(Dialog& d, const std::string& line) {
  std::istringstream words(line.substr(1));
  std::string object_text, concept_name, state, extra;
  if (!(words >> object_text >> concept_name >> state) || (words >> extra)) {
    std::printf(
        "  to label an object, type: l OBJECT CONCEPT STATE (e.g. l 0 %s %s); b shows the "
        "objects\n",
        d.data.schema->concepts[0].name.c_str(), d.data.schema->concepts[0].states[0].c_str());
    return;
  }
  char* end = nullptr;
  const long object = std::strtol(object_text.c_str(), &end, 10);
  if (object_text.empty() || *end != '\0' || object < 0 || object > std::numeric_limits<int>::max())
    throw curio::AskRequestError(
        curio::AskRequestError::bad_reply,
        curio::quoted_excerpt(object_text) + " is not an object number (b shows them)");
  d.session().label(d.session().position(), static_cast<int>(object), concept_name, state);
  std::printf("  -> labelled: the %s of object %ld is %s\n", concept_name.c_str(), object,
              reply_words(state).c_str());
}

}  // namespace

int run_tty(Dialog& d, const Options& opt) {
  int shown_image = -1;
  std::string line;
  while (!d.session().done()) {
    const ojson state = d.session().state_json();
    if (shown_image != d.session().position()) {
      shown_image = d.session().position();
      // The path, so the person can open the image beside the terminal.
      std::printf("\nimage %d of %d: %s (%zu objects)\n  file: %s\n", d.session().position() + 1,
                  d.session().num_images(), state["image"].get<std::string>().c_str(),
                  state["beliefs"].size(),
                  d.data.view.images[d.session().position()].image_path.c_str());
    }
    const std::vector<std::string> choices = d.session().choices();
    if (const curio::Question* q = d.session().question()) {
      std::printf("Q%d: %s\n", d.session().round() + 1, q->text.c_str());
      for (size_t i = 0; i < choices.size(); ++i)
        std::printf("  %zu) %s\n", i + 1, reply_words(choices[i]).c_str());
      std::printf("  n) next image   u) undo   b) beliefs   l) label an object   q) quit\n");
      std::printf("  (type 1-%zu or a reply's name, or n, u, b, l, q; then Enter)\n> ",
                  choices.size());
    } else {
      std::printf(
          "The dialog on this image is over.  n) next image   u) undo   b) beliefs   l) label   q) "
          "quit\n");
      std::printf("  (type n, u, b, l or q; then Enter)\n> ");
    }
    std::fflush(stdout);
    if (!std::getline(std::cin, line)) break;  // end of input: everything is saved already
    line.erase(0, line.find_first_not_of(" \t\r"));
    line.erase(line.find_last_not_of(" \t\r") + 1);
    if (line == "q") break;
    if (line == "b") {
      print_beliefs(state);
      continue;
    }
    try {
      if (line == "n") {
        d.session().next_image();
      } else if (line == "u") {
        d.undo(d.session().last_reply());
        std::printf("  the last reply is taken back\n");
      } else if (line == "l" || line.rfind("l ", 0) == 0) {
        label_from_tty(d, line);
      } else {
        std::string reply = line;
        char* end = nullptr;
        const long n = std::strtol(line.c_str(), &end, 10);
        if (!line.empty() && end && *end == '\0' && n >= 1 &&
            n <= static_cast<long>(choices.size()))
          reply = choices[static_cast<size_t>(n - 1)];
        d.session().answer(reply);
        const ojson after = d.session().state_json();
        const ojson& last = after["last"];
        std::printf(
            "  -> %s: the %s of object %d%s\n", reply_words(reply).c_str(),
            last["concept"].get<std::string>().c_str(), last["target"].get<int>(),
            last["reference"].is_null()
                ? ""
                : (", relative to object " + std::to_string(last["reference"].get<int>())).c_str());
      }
      d.export_labels();
    } catch (const curio::AskRequestError& e) {
      std::printf("  %s\n", e.what());
    }
  }
  if (d.session().done()) {
    std::printf("\nAll %d images are done; labels in %s\n", d.session().num_images(),
                d.labels_file.c_str());
    print_end(end_summary(d, opt), false);
  }
  std::printf("session saved in the session file; run the same command to go on\n");
  return 0;
}

}  // namespace curio::ask_tool
