// SPDX-License-Identifier: Apache-2.0
/// @file mcap_live_test.cpp
/// LiveMcap (corral record --format mcap|both): whatever the interleaving of the truth and
/// decision samples, the file is byte for byte the one McapRunFile gives when driven in the
/// export's order (tools/record/src/mcap_export.cpp: per truth tick, the views with the
/// previous truth tick's decision's slots, the truth, then the tick's first decision).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "corral/record/mcap_export.h"
#include "corral/record/mcap_record.h"
#include "corral/scenario/loader.h"

namespace corral::record {
namespace {

namespace fs = std::filesystem;
constexpr std::uint64_t kStart = 1700000000000000000ull;

std::string slurp(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

struct Samples {
  Scenario s = scenario::load_default();
  std::map<std::int64_t, msg::TruthMsg> truth;
  std::map<std::int64_t, msg::DecisionMsg> decision;
};

/// Ticks 0 .. n-1 of truth, and a decision for every tick not in `no_decision`, each with
/// its own slots (so that a wrong pairing shows in the markers).
Samples make_run(std::int64_t n, const std::vector<std::int64_t>& no_decision) {
  Samples r;
  for (std::int64_t k = 0; k < n; ++k) {
    msg::TruthMsg t;
    t.tick_k(k);
    t.t(static_cast<double>(k) * r.s.dt_s);
    t.sent_wall_ns(static_cast<std::int64_t>(kStart) + k * 1000);
    for (int id : std::vector<int>{0, 1, 2, 3}) {
      msg::TruthVehicleMsg v;
      v.vid(id);
      v.pose().x(0.1 * static_cast<double>(k) + id);
      v.pose().y(-0.2 * static_cast<double>(k));
      v.live(true);
      t.vehicles().push_back(v);
    }
    t.last(k == n - 1);
    r.truth[k] = t;
    if (std::count(no_decision.begin(), no_decision.end(), k)) continue;
    msg::DecisionMsg d;
    d.tick_k(k);
    d.stage(2);
    d.strength_hunt(0.001 * static_cast<double>(k));
    for (int id : {1, 2, 3}) {
      msg::SlotMsg sl;
      sl.vid(id);
      sl.phi(0.01 * static_cast<double>(k) + id);
      d.slots().push_back(sl);
    }
    r.decision[k] = d;
  }
  return r;
}

/// The export's order, as mcap_export.cpp writes a recording.
void write_reference(const Samples& r, const fs::path& out) {
  McapRunFile f(out.string(), r.s, kStart);
  std::vector<msg::SlotMsg> slots;
  for (const auto& [k, t] : r.truth) {
    f.tick(t, slots);
    slots.clear();
    auto d = r.decision.find(k);
    if (d != r.decision.end()) {
      f.decision(d->second);
      slots = d->second.slots();
    }
  }
  f.close();
}

/// One arrival order of the run's samples: (is_truth, tick).
using Arrival = std::vector<std::pair<bool, std::int64_t>>;

void write_live(const Samples& r, const Arrival& order, const fs::path& out) {
  LiveMcap live(out.string(), r.s, 1);
  for (const auto& [is_truth, k] : order) {
    if (is_truth)
      live.truth(r.truth.at(k));
    else
      live.decision(r.decision.at(k));
  }
  live.close();
}

/// Truth k and decision k each delivered in tick order on its own topic, merged with the
/// decision's topic `lead` ticks ahead (negative: behind).
Arrival merged(const Samples& r, int lead) {
  Arrival a;
  std::vector<std::int64_t> dec;
  for (const auto& d : r.decision) dec.push_back(d.first);
  std::size_t di = 0;
  for (const auto& t : r.truth) {
    while (di < dec.size() && dec[di] < t.first + lead) a.push_back({false, dec[di++]});
    a.push_back({true, t.first});
  }
  while (di < dec.size()) a.push_back({false, dec[di++]});
  return a;
}

class LiveMcapTest : public ::testing::Test {
 protected:
  fs::path dir = fs::temp_directory_path() / ("mcap_live_test-" + std::to_string(::getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }

  void expect_same(const Samples& r, const Arrival& order, const std::string& what) {
    write_reference(r, dir / "ref.mcap");
    write_live(r, order, dir / "live.mcap");
    EXPECT_EQ(slurp(dir / "ref.mcap"), slurp(dir / "live.mcap")) << what;
    fs::remove(dir / "ref.mcap");
    fs::remove(dir / "live.mcap");
  }
};

TEST_F(LiveMcapTest, EveryInterleavingGivesTheExportsFile) {
  const Samples r = make_run(40, {});
  for (int lead : {-5, -1, 0, 1, 2, 7, 100})
    expect_same(r, merged(r, lead), "lead " + std::to_string(lead));
}

TEST_F(LiveMcapTest, MissingDecisionsAndALastOneThatNeverCame) {
  const Samples r = make_run(30, {4, 5, 17, 29});
  for (int lead : {-3, 0, 1, 4}) expect_same(r, merged(r, lead), "lead " + std::to_string(lead));
}

TEST_F(LiveMcapTest, RandomInterleavingsOfTwoInOrderTopics) {
  const Samples r = make_run(50, {9, 30});
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    Arrival a;
    auto t = r.truth.begin();
    auto d = r.decision.begin();
    while (t != r.truth.end() || d != r.decision.end()) {
      const bool take_truth = d == r.decision.end() || (t != r.truth.end() && rng() % 2);
      if (take_truth)
        a.push_back({true, (t++)->first});
      else
        a.push_back({false, (d++)->first});
    }
    expect_same(r, a, "trial " + std::to_string(trial));
  }
}

TEST_F(LiveMcapTest, DuplicatesAreIgnoredAsTheExportKeepsTheFirst) {
  const Samples r = make_run(10, {});
  Arrival a = merged(r, 1);
  Arrival dup;
  for (const auto& x : a) {
    dup.push_back(x);
    dup.push_back(x);  // every sample twice
  }
  expect_same(r, dup, "duplicates");
}

TEST_F(LiveMcapTest, NothingArrivedStillGivesAValidEmptyFile) {
  const Samples r = make_run(0, {});
  LiveMcap live((dir / "empty.mcap").string(), r.s, kStart);
  const McapExportResult res = live.close();
  EXPECT_EQ(res.ticks, 0);
  EXPECT_EQ(res.messages, 0u);
  EXPECT_TRUE(fs::exists(dir / "empty.mcap"));
  EXPECT_FALSE(fs::exists(dir / "empty.mcap.part"));
}

}  // namespace
}  // namespace corral::record
