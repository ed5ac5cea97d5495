// SPDX-License-Identifier: MIT
// report.html's pieces (engine/results/report_html.hpp).
#include "engine/results/report_html.hpp"

#include <cmath>
#include <cstdio>

#include <yaml-cpp/yaml.h>

#include <curio/engine/config/metric.hpp>
#include <curio/engine/results/text_escape.hpp>
#include <curio/errors.hpp>
#include <curio/io/number_text.hpp>

namespace curio::report_html {
namespace {

// A cell as the table prints it: AUC as a fraction, R@K in percent.
bool is_auc(const std::string& metric) { return Metric::parse(metric).value_or(Metric{}).is_auc(); }

std::string cell_text(const std::string& metric, double v) {
  return is_auc(metric) ? format_fixed(v, 2) : format_fixed(100 * v, 1);
}

// The columns under each split: R@K for every K, then AUC.
std::vector<std::string> metric_names(const std::vector<int>& recall_at) {
  std::vector<std::string> metrics;
  for (int k : recall_at) metrics.push_back(Metric::recall_at(k).name());
  metrics.push_back(Metric::auc().name());
  return metrics;
}

// The two header rows: the splits, then their metrics.
std::string table_head(const std::vector<std::string>& datasets,
                       const std::vector<std::string>& metrics) {
  // In a box of its own that scrolls sideways, its policy column fixed: nine policies over
  // three splits are wider than a 1280 px window.
  std::string h =
      "<div class=\"tablewrap\"><table class=\"results\">\n<thead><tr><th "
      "rowspan=\"2\">policy</th>";
  for (const auto& d : datasets)
    h += "<th colspan=\"" + std::to_string(metrics.size()) + "\">" + escape(d) + "</th>";
  h += "</tr>\n<tr>";
  for (size_t i = 0; i < datasets.size(); ++i)
    for (const auto& m : metrics) h += "<th>" + m + "</th>";
  h += "</tr></thead>\n<tbody>\n";
  return h;
}

// The best mean of each column ("split/metric"), compared at the precision printed, so
// that ties print bold alike.
std::map<std::string, std::string> best_cells(const std::vector<SummaryEntry>& entries,
                                              const std::vector<std::string>& policies,
                                              const std::vector<std::string>& datasets,
                                              const std::vector<std::string>& metrics) {
  std::map<std::string, std::string> best;
  for (const auto& d : datasets)
    for (const auto& m : metrics) {
      double top = -1;
      for (const auto& p : policies)
        if (const Statistic* s = find_statistic(entries, p, d, m)) top = std::max(top, s->mean);
      if (top >= 0) best[d + "/" + m] = cell_text(m, top);
    }
  return best;
}

// One policy's row; `marked` becomes true when a cell carries a † (lead_mark).
std::string policy_row(const std::vector<SummaryEntry>& entries,
                       const std::vector<Comparison>& comparisons,
                       const std::vector<std::string>& policies, const std::string& p,
                       const std::vector<std::string>& datasets,
                       const std::vector<std::string>& metrics,
                       std::map<std::string, std::string>& best, bool& marked) {
  std::string h = "<tr><th>" + escape(p) + "</th>";
  for (const auto& d : datasets)
    for (const auto& m : metrics) {
      const Statistic* s = find_statistic(entries, p, d, m);
      if (!s || s->n == 0) {
        h += "<td>&ndash;</td>";
        continue;
      }
      const std::string v = cell_text(m, s->mean);
      const std::string ci = is_auc(m) ? format_fixed(s->ci95, 2) : format_fixed(100 * s->ci95, 1);
      const bool top = best[d + "/" + m] == v;
      const std::string mark = lead_mark(entries, comparisons, policies, p, d, m);
      marked = marked || !mark.empty();
      h += std::string("<td>") + (top ? "<b>" : "") + v + mark + (top ? "</b>" : "") +
           "<span class=\"ci\"> &plusmn; " + ci + "</span></td>";
    }
  return h + "</tr>\n";
}

// The reference's grey row under policy p, or "" when it has none for p.
std::string reference_row(const Reference* reference, const std::string& p,
                          const std::vector<std::string>& datasets,
                          const std::vector<std::string>& metrics) {
  if (!reference || !reference->values.count(p)) return "";
  const auto& row = reference->values.at(p);
  std::string h = "<tr class=\"reference\"><td>&nbsp;&nbsp;" + escape(reference->label) + "</td>";
  for (const auto& d : datasets)
    for (const auto& m : metrics) {
      const auto split = row.find(d);
      const bool has = split != row.end() && split->second.count(m);
      h += "<td>" +
           (has ? (is_auc(m) ? format_fixed(split->second.at(m), 2)
                             : format_fixed(split->second.at(m), 1))
                : std::string("&ndash;")) +
           "</td>";
    }
  return h + "</tr>\n";
}

// The question bound's two rows (from the round-0 memories, then from uniform ones).
std::string bound_rows(const std::vector<SummaryEntry>& entries,
                       const std::vector<std::string>& policies,
                       const std::vector<std::string>& datasets,
                       const std::vector<std::string>& metrics) {
  std::string h;
  for (const bool blind : {false, true}) {
    h += std::string("<tr class=\"bound\"><th>") +
         (blind ? "Question bound (blind)" : "Question bound") + "</th>";
    for (const auto& d : datasets)
      for (const auto& m : metrics) {
        const Statistic* s = question_bound_cell(entries, policies, d, m, blind);
        h += s ? "<td><i>" + cell_text(m, s->mean) + "</i></td>" : "<td>&ndash;</td>";
      }
    h += "</tr>\n";
  }
  return h;
}

// The note under the table: what the numbers are, and only the marks the table uses.
std::string table_note(bool bounded, bool marked, const Reference* reference) {
  std::string h =
      "</tbody></table></div>\n<p class=\"note\">R@K: graph recall after K rounds, in percent; "
      "AUC: "
      "area under recall over rounds 0..T, in [0, 1]; mean &plusmn; 95% CI over folds. Bold: the "
      "best of each column.";
  if (bounded)
    h += " Question bound: the highest recall any sequence of questions can reach from the "
         "round-0 memories of the row whose bound is highest; blind: from uniform memories.";
  if (marked)
    h += " &dagger;: the best of its column, but its lead over the runner-up is not significant "
         "(paired Wilcoxon signed-rank test over folds, p &ge; 0.05).";
  if (reference) h += " Grey rows: " + escape(reference->source) + ".";
  return h + "</p>\n";
}

}  // namespace

std::string escape(const std::string& s) { return html_text(s); }

Reference read_reference(const std::string& path) {
  Reference r;
  try {
    const YAML::Node doc = YAML::LoadFile(path);
    r.source = doc["source"] ? doc["source"].as<std::string>() : path;
    r.label = doc["label"] ? doc["label"].as<std::string>() : "reference";
    for (const auto& row : doc["rows"])
      for (const auto& split : row.second)
        for (const auto& metric : split.second)
          r.values[row.first.as<std::string>()][split.first.as<std::string>()]
                  [metric.first.as<std::string>()] = metric.second.as<double>();
    if (doc["protocol"])
      for (const auto& kv : doc["protocol"])
        r.protocol[kv.first.as<std::string>()] = kv.second.as<int>();
  } catch (const std::exception& e) {
    throw ConfigError(path +
                      ": not a reference file ({source, rows: {LABEL: {SPLIT: {METRIC: "
                      "VALUE}}}}): " +
                      e.what());
  }
  return r;
}

std::string results_table(const std::vector<SummaryEntry>& entries,
                          const std::vector<Comparison>& comparisons,
                          const std::vector<std::string>& policies,
                          const std::vector<std::string>& datasets,
                          const std::vector<int>& recall_at, const Reference* reference) {
  const std::vector<std::string> metrics = metric_names(recall_at);
  std::string h = table_head(datasets, metrics);
  std::map<std::string, std::string> best = best_cells(entries, policies, datasets, metrics);
  bool marked = false;
  for (const auto& p : policies) {
    h += policy_row(entries, comparisons, policies, p, datasets, metrics, best, marked);
    h += reference_row(reference, p, datasets, metrics);
  }
  const bool bounded = has_bound(entries);
  if (bounded) h += bound_rows(entries, policies, datasets, metrics);
  return h + table_note(bounded, marked, reference);
}

std::string figure(const std::string& svg_file, const std::string& caption) {
  // No width: a chart with long labels is wider than 640 (its plot area is not narrower).
  // A report copied without its folder shows why its plots are missing, not a blank box.
  return "<figure><img src=\"" + escape(svg_file) + "\" alt=\"" + escape(caption) +
         "\" onerror=\"this.alt='missing: '+this.getAttribute('src')+' (report.html reads the "
         "files of its folder: copy the folder whole)'\"><figcaption>" +
         escape(caption) + "</figcaption></figure>\n";
}

// The dialog viewer's page text, in the order it appears; dialog_viewer puts the limit
// note and the data between the pieces. Raw literals, so that the script reads as script.
constexpr const char* kViewerIntro = R"HTML(<h2 id="dialogs">Dialogs</h2>
<p class="note">Pick a policy (and a second one to compare), a split, a fold and an image.
Click a round to see its question on the image: red is the target, blue the reference,
yellow every other object. In the list of rounds the one shown is highlighted in yellow, a
question the Oracle refused as ambiguous is orange and one it refused as invalid (no such
object) is dark red.
A valid answer sets the entry shown (one-hop answers may also confirm the reference's
attributes, not listed here). Recall is the share of (object, attribute) entries the agent
holds correctly after the round.</p>
<p class="note" id="viewer-limit">)HTML";
constexpr const char* kViewerContainers = R"HTML(</p>
<div id="viewer-controls"></div>
<div id="viewer" class="viewer"></div>
<script type="application/json" id="dialog-data">)HTML";
// The script: reads the data, then builds the selects (policy, compare, split, fold, image).
constexpr const char* kViewerControlsScript = R"HTML(</script>
<script>
(function () {
  const D = JSON.parse(document.getElementById('dialog-data').textContent);
  const controls = document.getElementById('viewer-controls');
  const viewer = document.getElementById('viewer');
  if (!D.policies.length) { viewer.textContent = 'No dialogs recorded.'; return; }
  const sel = {};
  function select(name, options, onchange) {
    const label = document.createElement('label');
    label.textContent = ' ' + name + ' ';
    const s = document.createElement('select');
    s.id = 'viewer-' + name;
    options.forEach(function (o) { const e = document.createElement('option'); e.value = o; e.textContent = o; s.appendChild(e); });
    s.onchange = onchange;
    label.appendChild(s);
    controls.appendChild(label);
    sel[name] = s;
  }
  const policies = D.policies.map(function (p) { return p.label; });
  select('policy', policies, draw);
  select('compare', ['(none)'].concat(policies), draw);
  select('split', D.splits, draw);
  select('fold', D.folds.map(String), draw);
  select('image', D.images_shown.map(function (i) { return String(i); }), draw);
)HTML";
// panel(): one policy's dialog on one image: the scene with numbered boxes and the rounds;
// a click on a round highlights its target and reference.
constexpr const char* kViewerPanelScript = R"HTML(  function panel(policy, split, fold, image) {
    const div = document.createElement('div');
    div.className = 'dialog';
    const runs = D.policies.find(function (p) { return p.label === policy; }).runs;
    const run = runs[split] && runs[split][fold];
    if (!run || !run[image]) { div.textContent = policy + ': no dialog for this image.'; return div; }
    const im = run[image];
    const scene = D.scenes[split][im.dataset_index];
    const h = document.createElement('h3');
    h.textContent = policy + ' — ' + split + ', fold ' + fold + ', image ' + image +
        ' (' + scene.objects + ' objects): recall ' + (100 * im.rounds[0].recall).toFixed(1) +
        '% after vision, ' + (100 * im.rounds[im.rounds.length - 1].recall).toFixed(1) + '% after ' +
        (im.rounds.length - 1) + ' rounds';
    div.appendChild(h);
    const NS = 'http://www.w3.org/2000/svg';
    const svg = document.createElementNS(NS, 'svg');
    svg.setAttribute('viewBox', '0 0 ' + scene.width + ' ' + scene.height);
    svg.setAttribute('class', 'scene');
    const img = document.createElementNS(NS, 'image');
    img.setAttribute('href', scene.image);
    img.setAttribute('width', scene.width);
    img.setAttribute('height', scene.height);
    svg.appendChild(img);
    const rects = scene.boxes.map(function (b, k) {
      const r = document.createElementNS(NS, 'rect');
      r.setAttribute('x', b[0]); r.setAttribute('y', b[1]);
      r.setAttribute('width', b[2] - b[0]); r.setAttribute('height', b[3] - b[1]);
      r.setAttribute('class', 'box');
      svg.appendChild(r);
      const t = document.createElementNS(NS, 'text');
      t.setAttribute('x', b[0] + 2); t.setAttribute('y', b[1] + 12);
      t.setAttribute('class', 'boxnum');
      t.textContent = k;
      svg.appendChild(t);
      return r;
    });
    div.appendChild(svg);
    const list = document.createElement('ol');
    list.className = 'rounds';
    list.start = 0;
    im.rounds.forEach(function (r, i) {
      const li = document.createElement('li');
      if (i === 0) {
        li.textContent = 'vision (f_v): recall ' + (100 * r.recall).toFixed(1) + '%';
      } else {
        const set = r.kind === 'answer' ? ' → object ' + r.target + ' ' + r.concept + ' := ' + r.answer : '';
        li.textContent = r.question + ' — ' + r.answer + set + ' (recall ' + (100 * r.recall).toFixed(1) + '%)';
        li.className = r.kind;
      }
      li.onclick = function () {
        rects.forEach(function (e, k) { e.setAttribute('class', 'box' + (k === r.target ? ' target' : k === r.reference ? ' reference' : '')); });
        Array.from(list.children).forEach(function (c) { c.classList.remove('current'); });
        li.classList.add('current');
      };
      list.appendChild(li);
    });
    div.appendChild(list);
    return div;
  }
)HTML";
// draw(): one panel, or two side by side when a second policy is picked; redrawn on every change.
constexpr const char* kViewerDrawScript = R"HTML(  function draw() {
    viewer.innerHTML = '';
    const split = sel.split.value, fold = sel.fold.value, image = sel.image.value;
    viewer.appendChild(panel(sel.policy.value, split, fold, image));
    if (sel.compare.value !== '(none)') viewer.appendChild(panel(sel.compare.value, split, fold, image));
  }
  draw();
})();
</script>
)HTML";

std::string dialog_viewer(const nlohmann::json& dialogs, const std::string& limit_note) {
  // The data goes in a JSON script element, with every '<', '>' and '&' as a \u escape:
  // no string can end the element or open an HTML comment in it.
  const std::string data = script_json(dialogs.dump());
  return kViewerIntro + escape(limit_note) + kViewerContainers + data + kViewerControlsScript +
         kViewerPanelScript + kViewerDrawScript;
}

std::string page(const std::string& title, const std::string& body) {
  return "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>curio: " +
         escape(title) +
         "</title>\n<style>\n"
         "body{font-family:sans-serif;max-width:1400px;margin:2em auto;padding:0 1em;color:#222}\n"
         ".tablewrap{overflow-x:auto;max-width:100%;margin:1em 0}\n"
         "table.results{border-collapse:collapse}\n"
         "table.results tbody th,table.results tr.reference td:first-child,"
         "table.results thead tr:first-child th:first-child{position:sticky;left:0;z-index:1}\n"
         "table.results tr.reference td:first-child{background:#fff}\n"
         "table.results th,table.results td{border:1px solid #ccc;padding:4px "
         "8px;text-align:right;white-space:nowrap}\n"
         "table.results th{background:#f4f4f4}\ntable.results tbody th{text-align:left}\n"
         "tr.reference td{color:#777;font-size:90%}\n.ci{color:#888;font-size:80%}\n"
         ".note{color:#555;font-size:90%;max-width:70em}\n"
         "figure{display:inline-block;margin:0.5em;vertical-align:top;max-width:100%}\n"
         "figure img{max-width:100%;height:auto}\n"
         "figcaption{font-size:90%;color:#444}\n"
         ".viewer{display:flex;gap:1.5em;flex-wrap:wrap}.dialog{flex:1;min-width:420px}\n"
         "svg.scene{width:100%;max-width:640px;border:1px solid #ccc}\n"
         ".box{fill:none;stroke:#ffd400;stroke-width:1.5}.box.target{stroke:#e00;stroke-width:3}\n"
         ".box.reference{stroke:#06f;stroke-width:3}\n"
         ".boxnum{fill:#ffd400;font-size:12px;font-weight:bold;paint-order:stroke;stroke:#000;"
         "stroke-width:2px}\n"
         "ol.rounds{font-size:90%;max-height:24em;overflow:auto}ol.rounds li{cursor:pointer}\n"
         "ol.rounds li.ambiguous_question{color:#a60}ol.rounds li.invalid_question{color:#b00}\n"
         "ol.rounds li.current{background:#fff3b0}\n"
         "</style></head><body>\n<h1>" +
         escape(title) +
         "</h1>\n"
         "<p class=\"note\" id=\"travels\">This page shows the plots and images of its folder: "
         "to move or share it, copy the folder whole, not report.html alone.</p>\n" +
         body + "</body></html>\n";
}

}  // namespace curio::report_html
