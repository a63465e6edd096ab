// SPDX-License-Identifier: Apache-2.0
// The sample validation every handler applies (bus/validate.h): what passes, what is
// dropped and why.
#include "corral/bus/validate.h"

#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <limits>
#include <nlohmann/json.hpp>

#include "corral/bus/domain_lock.h"
#include "corral/bus/fleet.h"
#include "corral/bus/process.h"
#include "corral/scenario/loader.h"

namespace corral::bus {
namespace {

const double kNaN = std::numeric_limits<double>::quiet_NaN();

struct ValidateTest : ::testing::Test {
  Scenario s = scenario::load_default();
  SampleRules rules{s};
  Observation obs() const {
    Observation o;
    o.tick = 3;
    o.id = 1;
    o.set_pose(Pose{1.0, 2.0, 0.5});
    return o;
  }
  SharedState state() const {
    SharedState st;
    st.tick = 5;
    st.id = 2;
    st.pose = Pose{0.0, 1.0, 0.0};
    st.estimate = TargetEstimate{Vec2(0, 2), Vec2(0, 0.1), 4, 4};
    st.xhat = Vec2(0.1, -0.2);
    return st;
  }
};

TEST_F(ValidateTest, AGoodObservationPasses) {
  EXPECT_EQ(rules.observation(obs(), 1), Drop::ok);
}

TEST_F(ValidateTest, ObservationDrops) {
  Observation o = obs();
  o.pose.x = kNaN;
  EXPECT_EQ(rules.observation(o, 1), Drop::non_finite);
  o = obs();
  EXPECT_EQ(rules.observation(o, 2), Drop::wrong_sender);  // hunter 1's on hunter 2's topic
  o.id = 99;
  EXPECT_EQ(rules.observation(o, 99), Drop::unknown_id);
  o = obs();
  o.tick = -1;
  EXPECT_EQ(rules.observation(o, 1), Drop::bad_tick);
  o.tick = rules.max_tick() + 1;
  EXPECT_EQ(rules.observation(o, 1), Drop::bad_tick);
  o = obs();
  o.pose.y = 1e9;
  EXPECT_EQ(rules.observation(o, 1), Drop::out_of_range);
  o = obs();
  o.vehicles.push_back(SensedVehicle{1, Pose{}, 0.18});  // itself
  EXPECT_EQ(rules.observation(o, 1), Drop::malformed);
  o = obs();
  o.obstacles.push_back(SensedObstacle{7, Vec2(0, 0), 0.5, Vec2(0, 0)});  // paper-5.2 has 2
  EXPECT_EQ(rules.observation(o, 1), Drop::unknown_id);
  // The heading pair (MODEL-CHOICES.md, heading direction): finite, and cos and sin of theta.
  o = obs();
  o.heading.s = kNaN;
  EXPECT_EQ(rules.observation(o, 1), Drop::non_finite);
  o = Observation{};  // a pair never set is NaN
  o.id = 1;
  o.pose = Pose{1.0, 2.0, 0.5};
  EXPECT_EQ(rules.observation(o, 1), Drop::non_finite);
  o = obs();
  o.heading = cos_sin(0.5 + 1e-3);  // another heading's pair
  EXPECT_EQ(rules.observation(o, 1), Drop::malformed);
  o = obs();
  o.heading.c += 1e-12;  // rounding drift of a long run: accepted
  EXPECT_EQ(rules.observation(o, 1), Drop::ok);
}

TEST_F(ValidateTest, CommandDrops) {
  WheelCommand c{4, 2, 0.3, 0.2, Vec2(0.1, 0.0)};
  EXPECT_EQ(rules.command(c, 2), Drop::ok);
  EXPECT_EQ(rules.command(c, 3), Drop::wrong_sender);  // a command for vehicle 2 on 3's topic
  c.v_l_mps = kNaN;
  EXPECT_EQ(rules.command(c, 2), Drop::non_finite);
  c.v_l_mps = 1e6;
  EXPECT_EQ(rules.command(c, 2), Drop::out_of_range);
}

TEST_F(ValidateTest, StateDrops) {
  EXPECT_EQ(rules.state(state(), 2), Drop::ok);
  SharedState st = state();
  st.estimate->origin_id = 42;
  EXPECT_EQ(rules.state(st, 2), Drop::unknown_id);
  st = state();
  st.estimate->source_tick = st.tick + 1;  // a sighting from the future
  EXPECT_EQ(rules.state(st, 2), Drop::bad_tick);
  st = state();
  st.xhat = Vec2(kNaN, 0);
  EXPECT_EQ(rules.state(st, 2), Drop::non_finite);
}

TEST_F(ValidateTest, DecisionDrops) {
  decision::DecisionOutput d;
  d.tick = 7;
  d.stage = decision::Stage::hunt;
  d.strength = {0.0, 0.2, 1.0};
  d.ids = {1, 2, 3, 4};
  d.distance_m = {1.0, 2.0, kInf, 3.0};  // infinity: no estimate, allowed
  d.mu.assign(4, decision::Memberships{1.0, 0.0, 0.0});
  d.slots = {{1, 0.1, decision::slot_direction(0.1)}, {2, 1.7, decision::slot_direction(1.7)}};
  EXPECT_EQ(rules.decision(d, 2), Drop::ok);
  EXPECT_EQ(rules.decision(d, 5), Drop::malformed);  // no such stage
  auto e = d;
  e.slots.push_back({99, 0.0, decision::slot_direction(0.0)});
  EXPECT_EQ(rules.decision(e, 2), Drop::unknown_id);
  e = d;
  e.mu.pop_back();
  EXPECT_EQ(rules.decision(e, 2), Drop::malformed);
  e = d;
  e.distance_m[0] = kNaN;
  EXPECT_EQ(rules.decision(e, 2), Drop::non_finite);
  e = d;
  e.strength[1] = 1.5;
  EXPECT_EQ(rules.decision(e, 2), Drop::out_of_range);
}

TEST_F(ValidateTest, TicksIncreasePerSender) {
  TickGate g;
  EXPECT_TRUE(g.accept(1, 5));
  EXPECT_FALSE(g.accept(1, 5));  // a duplicate
  EXPECT_FALSE(g.accept(1, 4));  // a replay
  EXPECT_TRUE(g.accept(2, 4));   // another sender
  EXPECT_TRUE(g.accept(1, 6));
  g.reset(1);
  EXPECT_TRUE(g.accept(1, 2));
}

TEST_F(ValidateTest, CountsBySourceAndReason) {
  DropCounts c;
  c.add("corral/cmd/2", Drop::wrong_sender);
  c.add("corral/cmd/2", Drop::wrong_sender);
  c.add("corral/obs/1", Drop::non_finite);
  c.add("corral/obs/1", Drop::ok);  // not a drop
  EXPECT_EQ(c.total(), 3);
  EXPECT_EQ(c.json(),
            "{\"total\":3,\"by_reason\":{\"non_finite\":1,\"wrong_sender\":2},\"by_source\":{"
            "\"corral/cmd/2\":"
            "{\"wrong_sender\":2},\"corral/obs/1\":{\"non_finite\":1}}}");
}

}  // namespace
}  // namespace corral::bus

// SilenceLog (fleet.h): one entry per rise of a reader's loss count, at the listener's time.
TEST(SilenceLog, RecordsEachLossOnceWithItsWallTime) {
  using corral::bus::SilenceLog;
  SilenceLog log;
  EXPECT_TRUE(log.empty());
  const std::int64_t now = corral::bus::steady_ns();
  EXPECT_FALSE(log.update(3, 0, 0));  // nothing lost yet
  double ms = -1;
  EXPECT_TRUE(log.update(3, 1, now - 250'000'000, &ms));
  EXPECT_GE(ms, 250.0);
  EXPECT_LT(ms, 5000.0);
  EXPECT_FALSE(log.update(3, 1, now));  // the same loss, seen again
  EXPECT_TRUE(log.update(0, 1, now));   // another sender (the decision)
  EXPECT_TRUE(log.update(3, 2, now));   // a second loss of 3
  const auto j = nlohmann::json::parse(log.json());
  ASSERT_EQ(j.size(), 2u);
  ASSERT_EQ(j["3"].size(), 2u);
  ASSERT_EQ(j["0"].size(), 1u);
  const double wall_now = static_cast<double>(corral::bus::wall_ns()) * 1e-6;
  EXPECT_NEAR(j["3"][0].get<double>(), wall_now - 250.0, 2000.0);
  EXPECT_LT(j["3"][0].get<double>(), j["3"][1].get<double>());
}

// DomainLock (domain_lock.h): a run holds its domain alone; participants share it with
// each other but never with a run; one world per domain; a run's own processes take none.
TEST(DomainLock, ARunAParticipantAndAWorldKeepEachOtherOff) {
  using corral::bus::DomainLock;
  using corral::bus::DomainUse;
  const int d = 230;  // a domain no test of the suite uses
  auto refused = [](int domain, DomainUse use) {
    try {
      DomainLock l = DomainLock::take(domain, use);
      return false;
    } catch (const corral::bus::BusError& e) {
      return e.bad_input;
    }
  };
  // The locks belong to open file descriptions: a child process sees them as another
  // process would (this process's own descriptions never conflict with each other there).
  auto in_child = [](auto f) {
    const pid_t pid = ::fork();
    if (pid == 0) ::_exit(f() ? 0 : 1);
    int st = 0;
    ::waitpid(pid, &st, 0);
    return WIFEXITED(st) && WEXITSTATUS(st) == 0;
  };
  {
    DomainLock run = DomainLock::take(d, DomainUse::run);
    EXPECT_TRUE(in_child([&] { return refused(d, DomainUse::participant); }));
    EXPECT_TRUE(in_child([&] { return refused(d, DomainUse::run); }));
    // A process the run started (the environment says so) takes nothing and is not refused.
    EXPECT_TRUE(in_child([&] {
      ::setenv(corral::bus::kDomainClaimEnv, std::to_string(d).c_str(), 1);
      return !refused(d, DomainUse::world);
    }));
  }
  {
    DomainLock world = DomainLock::take(d, DomainUse::world);
    EXPECT_TRUE(in_child([&] { return !refused(d, DomainUse::participant); }));
    EXPECT_TRUE(in_child([&] { return refused(d, DomainUse::world); }));
    EXPECT_TRUE(in_child([&] { return refused(d, DomainUse::run); }));
    // A launcher picking a domain skips this one.
    EXPECT_TRUE(in_child([&] { return DomainLock::pick(d, d + 1).domain() == d + 1; }));
  }
  EXPECT_TRUE(in_child([&] { return !refused(d, DomainUse::run); }));
}

TEST(DomainLock, PortsBoundTheDomainId) {
  EXPECT_EQ(corral::bus::max_domain_id(), 231);  // 7400 + 250 * 231 + 11 + 2 * 119 <= 65535
  corral::bus::BusOptions o;
  o.domain = 232;
  EXPECT_THROW(corral::bus::Participant p(o), corral::bus::BusError);
}

// An abort once the run is over ends the process with the run's status and a line on
// stderr (Fast DDS 2.9.1's lease-timer race at the end of a run, docs/FAULTS.md); before,
// an abort stays an abort.
TEST(RunOver, AnAbortAfterTheRunEndsWithItsStatus) {
  GTEST_FLAG_SET(death_test_style, "threadsafe");
  EXPECT_EXIT(std::abort(), ::testing::KilledBySignal(SIGABRT), "");
  EXPECT_EXIT(
      {
        corral::bus::mark_run_over("vehicle 3", 1);
        std::abort();
      },
      ::testing::ExitedWithCode(1),
      "corral vehicle 3: aborted after its run was over .*exit status 1");
  EXPECT_EXIT(
      {
        corral::bus::mark_run_over("decision", 0);
        std::abort();
      },
      ::testing::ExitedWithCode(0), "corral decision: aborted after its run was over");
}
