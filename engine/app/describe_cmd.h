// `tvsim list` and `tvsim describe [NAME]`: the built-in controllers, analytic models and
// effectors with their parameters (name, type, unit, default, meaning), printed from the
// same declarations (tvsim/params.h: ParamDecls) the code checks scenes against.
// `tvsim describe --markdown` writes docs/parameters.md (a test compares the two);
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

struct DescribedType {
  std::string kind;  // "controller", "analytic model", "effector"
  std::string name;  // the type, model or element name
  std::shared_ptr<const ParamDecls> params;  // null: not declared
};

// Every built-in controller, analytic model and effector kind, in that order, each sorted by name.
std::vector<DescribedType> builtin_types();

// One type as text for a terminal, and the whole set as docs/parameters.md.
std::string describe_text(const DescribedType& t);
std::string parameters_markdown();

CLI::App* add_describe_command(CLI::App& app);
// Runs what the parsed subcommand `cmd` (from add_describe_command) asks for.
int run_describe_command(const CLI::App& cmd);
int run_list_command();

}  // namespace tvsim
