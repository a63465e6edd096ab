// SPDX-License-Identifier: Apache-2.0
// corral check SCENARIO...: validates files and prints the resolved scenario.
#include <CLI/CLI.hpp>
#include <iostream>

#include "common.h"

namespace corral::cli {

void add_check(CLI::App& app) {
  auto* cmd = app.add_subcommand(
      "check",
      "Validate scenario files strictly and print each resolved scenario (every default\n"
      "filled in) as YAML. Exit 0 when every file is valid, 2 otherwise; each error is\n"
      "printed as FILE:LINE:COLUMN: message (a file that cannot be read: FILE: message).\n"
      "Warnings (what a user may mean, such as an event after the end) go to standard\n"
      "error; --strict makes them errors. The rules: docs/SCENARIO.md.");
  auto files = std::make_shared<std::vector<std::string>>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto quiet = std::make_shared<bool>(false);
  auto strict = std::make_shared<bool>(false);
  // No CLI::ExistingFile: a missing path is the loader's to report, as `FILE: message`
  // with exit 2 like every other input error.
  cmd->add_option("SCENARIO", *files, "scenario YAML files")->required();
  cmd->add_option("--set", *sets, "override a key, KEY=VALUE (e.g. controller.kappa=3)");
  cmd->add_flag("-q,--quiet", *quiet, "print only errors");
  cmd->add_flag("--strict", *strict, "treat every warning as an error (exit 2)");
  cmd->callback([=] {
    int bad = 0;
    for (const auto& f : *files) {
      try {
        std::vector<std::string> warnings;
        const Scenario s = load_scenario(f, *sets, &warnings);
        for (const auto& w : warnings)
          std::cerr << w << (*strict ? " (an error with --strict)" : "") << "\n";
        if (*strict && !warnings.empty()) {
          ++bad;
          continue;
        }
        if (!*quiet) {
          std::cout << "# " << f << ": valid\n" << scenario::to_yaml(s);
          if (files->size() > 1) std::cout << "---\n";
        }
      } catch (const scenario::ScenarioError& e) {
        std::cerr << e.what() << "\n";
        ++bad;
      }
    }
    g_exit = bad ? kBadInput : kOk;
  });
}

}  // namespace corral::cli
