#include "engine/app/describe_cmd.h"

#include <algorithm>
#include <cstdio>

#include <CLI/CLI.hpp>

#include "controllers/builtin.h"
#include "engine/analytic/model.h"
#include "engine/sim/plugin_loader.h"
#include "engine/spec/element_catalog.h"

namespace tvsim {

namespace {

std::string type_text(const ParamDecl& d) {
  std::string t = to_string(d.type);
  if (d.type == ParamType::Numbers && d.count > 0) t += " (" + std::to_string(d.count) + ")";
  if (d.type == ParamType::Choice) {
    t.clear();
    for (const auto& c : d.choices) t += (t.empty() ? "" : " | ") + c;
  }
  return t;
}

std::string default_text(const ParamDecl& d) {
  if (d.required) return "required";
  if (d.default_value.empty()) return "-";
  return d.default_value;
}

// Markdown table cells: no '|' inside, and no '<' that a renderer would take for a tag.
std::string cell(std::string s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : c == '<' ? std::string("&lt;") : std::string(1, c);
  return out;
}

std::string default_cell(const ParamDecl& d) {
  if (d.required) return "required";
  if (d.default_value.empty()) return "-";
  if (!d.has_literal_default()) return d.default_value;
  return "`" + d.default_value + "`";
}


std::string kind_heading(const std::string& kind) {
  if (kind == "controller") return "Controllers";
  if (kind == "analytic model") return "Analytic models";
  if (kind == "element") return "Scene elements: effectors, sensors, actuators";
  return "Channels of every body";
}

std::string kind_plural(const std::string& kind) {
  if (kind == "controller") return "controllers";
  if (kind == "analytic model") return "analytic models";
  if (kind == "element") return "elements";
  return "bodies";
}

// A channel's full name pattern with its components ("<body>.base.q<c>, <c> = w x y z").
std::string channel_names(const ChannelDecl& c) {
  if (c.components.empty()) return c.pattern;
  return c.pattern + " (<c>: " + c.components + ")";
}

std::string channel_unit(const ChannelDecl& c) {
  return c.linear_unit.empty() ? c.unit : c.unit + " (prismatic: " + c.linear_unit + ")";
}

// Text columns, left-aligned, two spaces apart, the last one unpadded.
std::string table(const std::vector<std::vector<std::string>>& rows) {
  std::vector<size_t> w;
  for (const auto& r : rows)
    for (size_t i = 0; i < r.size(); ++i) {
      if (w.size() <= i) w.push_back(0);
      w[i] = std::max(w[i], r[i].size());
    }
  std::string s;
  for (const auto& r : rows) {
    std::string line = " ";
    for (size_t i = 0; i < r.size(); ++i) {
      line += " " + r[i];
      if (i + 1 < r.size()) line += std::string(w[i] - r[i].size() + 1, ' ');
    }
    while (!line.empty() && line.back() == ' ') line.pop_back();
    s += line + "\n";
  }
  return s;
}

std::string md_row(const std::vector<std::string>& cells) {
  std::string s = "|";
  for (const auto& c : cells) s += " " + c + " |";
  return s + "\n";
}

}  // namespace

std::vector<DescribedType> builtin_types() {
  std::vector<DescribedType> out;
  ControllerRegistry reg;
  register_builtin_controllers(reg);
  for (const auto& [name, f] : reg.all()) out.push_back({"controller", name, reg.params(name), nullptr});
  const auto& model_params = analytic_model_params();
  for (const auto& [name, f] : analytic_models()) {
    auto it = model_params.find(name);
    out.push_back({"analytic model", name, it == model_params.end() ? nullptr : it->second, nullptr});
  }
  for (const ElementKind& k : element_catalog()) out.push_back({"element", k.name, k.params, &k});
  out.push_back({"body", body_channels().name, nullptr, &body_channels()});
  return out;
}

std::string describe_text(const DescribedType& t) {
  std::string s = t.kind + " " + t.name;
  const std::string summary = t.params ? t.params->summary() : t.element ? t.element->summary : std::string();
  if (!summary.empty()) s += ": " + summary;
  s += "\n";
  if (const ElementKind* k = t.element; k && t.kind == "element") {
    if (!k->parent.empty()) s += "  a child element of <" + k->parent + ">\n";
    s += "  name: " + k->name_rule() + "\n";
    if (!k->link_rule.empty() && k->link_rule != "-") s += "  link: " + k->link_rule + "\n";
    if (!k->children.empty()) {
      std::string c;
      for (const auto& x : k->children) c += (c.empty() ? "<" : ", <") + x + ">";
      s += "  children: " + c + "\n";
    }
  }
  if (t.params) {
    if (t.params->all().empty()) {
      s += "  (no parameters)\n";
    } else {
      std::vector<std::vector<std::string>> rows{{"parameter", "type", "unit", "default", "meaning"}};
      for (const auto& d : t.params->all()) rows.push_back({d.name, type_text(d), d.unit, default_text(d), d.doc});
      s += table(rows);
    }
  } else if (!t.element) {
    s += "  (parameters not declared)\n";
  }
  if (const ElementKind* k = t.element) {
    if (!k->channels.empty()) {
      std::vector<std::vector<std::string>> rows{{"channel", "unit", "when", "meaning"}};
      for (const auto& c : k->channels)
        rows.push_back({channel_names(c), channel_unit(c), c.when.empty() ? "-" : c.when, c.description});
      s += "\n" + table(rows);
    }
    for (const auto& d : k->drawables) s += "\n  drawn (" + d.what + " " + d.name + "): " + d.description + "\n";
    for (const auto& r : k->readouts)
      s += "\n  overlay " + r.overlay + ": \"" + r.label + ": <" + r.channel + ">" + r.suffix + "\"\n";
  }
  return s;
}

std::string describe_markdown(const DescribedType& t) {
  std::string s = "### `" + t.name + "`\n\n";
  const std::string summary = t.params ? t.params->summary() : t.element ? t.element->summary : std::string();
  if (!summary.empty()) s += cell(summary) + ".\n\n";
  if (const ElementKind* k = t.element; k && t.kind == "element") {
    std::string facts;
    if (!k->parent.empty()) facts += "- a child element of `<" + k->parent + ">`\n";
    facts += "- `name`: " + cell(k->name_rule()) + "\n";
    if (!k->link_rule.empty() && k->link_rule != "-") facts += "- `link`: " + cell(k->link_rule) + "\n";
    for (const auto& c : k->children) facts += "- takes `<" + c + ">` children\n";
    if (k->contact) facts += "- adds rigid bodies to the dynamics world: the scene runs Bullet's stepping\n";
    if (!facts.empty()) s += facts + "\n";
  }
  if (t.params) {
    if (t.params->all().empty()) {
      s += "No parameters.\n";
    } else {
      s += "| parameter | type | unit | default | meaning |\n|---|---|---|---|---|\n";
      for (const auto& d : t.params->all())
        s += md_row({"`" + d.name + "`", cell(type_text(d)), cell(d.unit), cell(default_cell(d)), cell(d.doc)});
    }
  } else if (!t.element) {
    s += "Parameters not declared.\n";
  }
  if (const ElementKind* k = t.element) {
    if (!k->channels.empty()) {
      s += std::string(t.params ? "\n" : "") + "| channel | unit | when | meaning |\n|---|---|---|---|\n";
      for (const auto& c : k->channels)
        s += md_row({"`" + c.pattern + "`" + (c.components.empty() ? "" : " (`<c>`: " + c.components + ")"),
                     cell(channel_unit(c)), cell(c.when.empty() ? "-" : c.when), cell(c.description)});
    }
    if (!k->drawables.empty()) {
      s += "\nDrawn in frames:\n";
      for (const auto& d : k->drawables) s += "- `" + d.name + "` (" + d.what + "): " + cell(d.description) + "\n";
    }
    if (!k->readouts.empty()) {
      s += "\nCamera overlays:\n";
      for (const auto& r : k->readouts)
        s += "- `" + r.overlay + "`: " + cell(r.label) + ": the channel `" + r.channel + "`" + cell(r.suffix) + "\n";
    }
  }
  return s;
}

std::string parameters_markdown() {
  std::string s =
      "# Parameters of the built-in controllers, analytic models and scene elements\n\n"
      "Generated by `tvsim describe --markdown` from the declarations in the code, the same ones\n"
      "`tvsim run` and `tvsim check` validate scenes against; do not edit by hand (a test fails\n"
      "when this file is stale: regenerate it with `build/tvsim describe --markdown > docs/parameters.md`).\n"
      "`tvsim describe NAME` prints one of them, `tvsim describe NAME --markdown` its section here.\n\n"
      "Parameters are the attributes (and `<param name value/>` children) of a `<controller>`,\n"
      "`<analytic>` or scene element (`name`, `body` and `link` are the element's own); the scene\n"
      "format is in scenes/README.md. Types: `number`\n"
      "(one finite number), `integer`, `boolean` (`true`/`false`), `string`, `numbers` (numbers\n"
      "separated by spaces or commas; how many is given in brackets or in the meaning), or the\n"
      "words a choice accepts. A default in parentheses is derived by the code; `-` means none (the\n"
      "meaning says what its absence does). `<i>` in a name stands for a whole number (`khat0`,\n"
      "`khat1_sigma`). Units are SI; `1` marks a pure number. Names are case-sensitive.\n\n"
      "Channels are the log columns an element declares (log.csv, log.h5; their units and meanings\n"
      "are also in the run's log_columns.json): `<body>` is the multibody's name, `<name>` the\n"
      "element's, `<c>` one of the listed components.\n";
  std::string kind;
  for (const DescribedType& t : builtin_types()) {
    if (t.kind != kind) {
      kind = t.kind;
      s += "\n## " + kind_heading(kind) + "\n";
    }
    s += "\n" + describe_markdown(t);
  }
  return s;
}

CLI::App* add_describe_command(CLI::App& app) {
  CLI::App* cmd = app.add_subcommand("describe", "parameters and channels of a built-in controller, analytic model or scene element");
  cmd->add_option("name", "a controller type, analytic model or scene element (default: all)");
  cmd->add_flag("--markdown")->description("as markdown: all of them (docs/parameters.md), or NAME's section of it");
  cmd->add_option("--plugin", "also the controllers of this plugin library (repeatable)")->expected(1)->multi_option_policy(
      CLI::MultiOptionPolicy::TakeAll);
  return cmd;
}

int run_describe_command(const CLI::App& cmd) {
  // What the parsed subcommand holds (no process-wide options).
  const std::string name = cmd.get_option("name")->count() ? cmd.get_option("name")->as<std::string>() : "";
  const std::vector<std::string> plugins = cmd.get_option("--plugin")->count()
                                               ? cmd.get_option("--plugin")->as<std::vector<std::string>>()
                                               : std::vector<std::string>{};
  const bool markdown = cmd.get_option("--markdown")->count() != 0;
  if (markdown && name.empty() && plugins.empty()) {
    std::fputs(parameters_markdown().c_str(), stdout);
    return 0;
  }
  bool found = false;
  std::string known;
  // Destroyed in reverse order: what the plugins made (factories, declarations) before
  // the libraries are unloaded.
  PluginLibraries libraries;
  ControllerRegistry from_plugins;
  std::vector<DescribedType> types = builtin_types();
  for (const auto& p : plugins) libraries.load(p, {}, from_plugins);
  for (const auto& [name, f] : from_plugins.all()) types.push_back({"controller", name, from_plugins.params(name), nullptr});
  for (const DescribedType& t : types) {
    known += (known.empty() ? "" : ", ") + t.name;
    if (!name.empty() && t.name != name) continue;
    if (found) std::fputs("\n", stdout);
    std::fputs((markdown ? describe_markdown(t) : describe_text(t)).c_str(), stdout);
    found = true;
  }
  if (!found) {
    std::fprintf(stderr, "error: describe: no controller, analytic model or scene element named '%s' (known: %s)\n",
                 name.c_str(), known.c_str());
    return 2;
  }
  return 0;
}

int run_list_command() {
  std::string kind;
  for (const DescribedType& t : builtin_types()) {
    if (t.kind != kind) {
      kind = t.kind;
      std::printf("%s:\n", kind_plural(kind).c_str());
    }
    std::string summary = t.params ? t.params->summary() : t.element ? t.element->summary : std::string();
    if (t.element && !t.element->parent.empty()) summary = "(inside <" + t.element->parent + ">) " + summary;
    std::printf("  %-26s %s\n", t.name.c_str(), summary.c_str());
  }
  std::printf("(tvsim describe NAME prints a type's parameters and channels)\n");
  return 0;
}

}  // namespace tvsim
