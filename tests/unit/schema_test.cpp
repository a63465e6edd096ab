// SPDX-License-Identifier: Apache-2.0
/// @file schema_test.cpp
/// The scenario schema (scenario_schema.h) as its users read it: keys unique per section,
/// every default shown as the loader applies it, the reference page listing every key,
/// and `corral inject`'s checks (bus/inject.cpp) taking their ranges from the table.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "corral/bus/inject.h"
#include "corral/common/scenario_schema.h"
#include "corral/scenario/loader.h"

namespace corral {
namespace {

TEST(Schema, KeysAreUniqueInEverySection) {
  schema::for_each_section([](const auto& sec) {
    std::set<std::string> seen;
    for (const auto& f : sec.fields)
      EXPECT_TRUE(seen.insert(std::string(f.key)).second) << sec.path << "." << f.key;
  });
}

TEST(Schema, TheReferenceShowsTheDefaultsTheLoaderApplies) {
  // Given the smallest valid file, every key the reference shows with a value as its
  // default has that value after loading (the defaults are the structs', read by both).
  const Scenario s = scenario::load_string(
      "name: m\nseed: 1\nduration: 10\ndt: 0.1\nhunters:\n  - {id: 1, pose: [0, 0, 0]}\n"
      "  - {id: 2, pose: [2, 0, 0]}\n  - {id: 3, pose: [0, 2, 0]}\ntarget:\n  pose: [1, 1, 0]\n",
      "m.yaml");
  const std::string yaml = scenario::to_yaml(s);
  int checked = 0;
  for (const auto& sec : schema::reference()) {
    if (sec.path.find("[]") != std::string::npos || sec.path.empty()) continue;
    for (const auto& k : sec.keys) {
      if (!k.default_is_value) continue;
      // "controller.kappa" -> the line "  kappa: 4" (or "    S: [...]" in decision.sets).
      const std::string key = k.path.substr(k.path.rfind('.') + 1);
      const std::string pad(sec.path.find('.') == std::string::npos ? 2 : 4, ' ');
      const std::string line = "\n" + pad + key + ": " + k.default_text + "\n";
      EXPECT_NE(yaml.find(line), std::string::npos) << k.path << ": " << line << yaml;
      ++checked;
    }
  }
  EXPECT_GT(checked, 40);
}

TEST(Schema, NumbersAreWrittenShortestAndReadableByYaml11) {
  EXPECT_EQ(schema::number_text(0.05), "0.05");
  EXPECT_EQ(schema::number_text(0.1 + 0.2), "0.30000000000000004");
  EXPECT_EQ(schema::number_text(1e21), "1.0e+21");  // a YAML 1.1 reader: a float, not a word
  EXPECT_EQ(schema::number_text(kInf), ".inf");
  EXPECT_EQ(schema::closed_open(0, 1).text(), "[0, 1)");
  EXPECT_EQ(schema::open_closed(0, 100).text(), "(0, 100]");
}

TEST(Schema, ReferencePageListsEveryKeyAndEveryLimit) {
  const std::string md = scenario::reference_markdown();
  for (const auto& sec : schema::reference())
    for (const auto& k : sec.keys)
      EXPECT_NE(md.find("| `" + k.path + "` |"), std::string::npos) << k.path;
  EXPECT_EQ(md.find('@'), std::string::npos) << "a placeholder was left unfilled";
  EXPECT_NE(md.find("## A run's result: `result.json`"), std::string::npos);
}

/// An all_edges event with one parameter set.
EventSpec all_edges(const char* key, double v) {
  EventSpec e;
  e.kind = EventKind::all_edges;
  if (std::string(key) == "delay") e.edge.params.delay_s = v;
  if (std::string(key) == "loss") e.edge.params.loss = v;
  if (std::string(key) == "jitter") e.edge.params.jitter_s = v;
  return e;
}

TEST(Schema, InjectAcceptsExactlyTheRangesOfTheTable) {
  // Given the default scenario, for each parameter and values around its range's ends,
  const Scenario s = scenario::load_default();
  const auto& sec = schema::event_all_edges();
  for (const char* key : {"delay", "loss", "jitter"}) {
    const schema::Range r = sec.at(key).range;
    for (double v : {r.lo - 1e-9, r.lo, r.lo + 1e-9, 0.5, r.hi - 1e-9, r.hi, r.hi + 1e-9, 1e308}) {
      // when `corral inject` checks it, then it is accepted exactly when the table's
      // range holds it, and refused with the table's words;
      const std::string why = bus::check_event(all_edges(key, v), s);
      EXPECT_EQ(why.empty(), r.contains(v)) << key << " = " << v << ": " << why;
      if (!why.empty()) {
        EXPECT_EQ(why, schema::check_number(sec, key, v));
      }
    }
  }
  // One message in full: the words of the reference.
  EXPECT_EQ(bus::check_event(all_edges("loss", 1.0), s), "loss must be in [0, 1), got 1");
}

}  // namespace
}  // namespace corral
