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
      "printed as FILE:LINE:COLUMN: message.");
  auto files = std::make_shared<std::vector<std::string>>();
  auto sets = std::make_shared<std::vector<std::string>>();
  auto quiet = std::make_shared<bool>(false);
  cmd->add_option("SCENARIO", *files, "scenario YAML files")->required()->check(CLI::ExistingFile);
  cmd->add_option("--set", *sets, "override a key, KEY=VALUE (e.g. controller.kappa=3)");
  cmd->add_flag("-q,--quiet", *quiet, "print only errors");
  cmd->callback([=] {
    int bad = 0;
    for (const auto& f : *files) {
      try {
        const Scenario s = load_scenario(f, *sets);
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
