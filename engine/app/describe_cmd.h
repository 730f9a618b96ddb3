// `tvsim list` and `tvsim describe [NAME]`: the built-in controllers, analytic models and
// scene elements (effectors, sensors, actuators) with their parameters (name, type, unit,
// default, meaning), printed from the same declarations (tvsim/params.h: ParamDecls) the
// code checks scenes against; for elements also their log channels, what frames draw of
// them and what camera overlays show (the element catalog, engine/spec/element_catalog.h).
// `tvsim describe --markdown` writes docs/parameters.md (a test compares the two), and
// `tvsim describe NAME --markdown` one section of it;
// `tvsim describe --plugin libfoo.so [NAME]` prints a plugin's controllers too.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "tvsim/params.h"

namespace CLI {
class App;
}

namespace tvsim {

struct ElementKind;

struct DescribedType {
  std::string kind;  // "controller", "analytic model", "element", "body"
  std::string name;  // the type, model or element name
  std::shared_ptr<const ParamDecls> params;  // null: not declared
  const ElementKind* element = nullptr;      // elements and bodies: channels, drawables, overlays
};

// Every built-in controller and analytic model (each sorted by name), every element kind
// (in the catalog's order) and the channels of a body ("multibody").
std::vector<DescribedType> builtin_types();

// One type as text for a terminal, as a section of docs/parameters.md, and the whole set
// as docs/parameters.md.
std::string describe_text(const DescribedType& t);
std::string describe_markdown(const DescribedType& t);
std::string parameters_markdown();

CLI::App* add_describe_command(CLI::App& app);
// Runs what the parsed subcommand `cmd` (from add_describe_command) asks for.
int run_describe_command(const CLI::App& cmd);
int run_list_command();

}  // namespace tvsim
