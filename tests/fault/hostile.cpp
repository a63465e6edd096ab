// SPDX-License-Identifier: Apache-2.0
// corral_hostile: a stranger on the run's DDS domain (test program, docs/FAULTS.md). It
// publishes, on corral's own topics, observations with NaN poses, samples with unknown
// ids, commands for other vehicles, decisions naming unknown hunters and a fleet word
// about a hunter that does not exist; every corral handler must drop and count them.
//   corral_hostile DOMAIN SECONDS
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <limits>
#include <thread>

#include "corral.h"
#include "corral/bus/bus.h"
#include "corralPubSubTypes.h"

using namespace corral;
using namespace corral::bus;
using namespace corral::msg;

static volatile std::sig_atomic_t g_stop = 0;
static void on_term(int) {
  g_stop = 1;
}

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: corral_hostile DOMAIN SECONDS\n");
    return 2;
  }
  std::signal(SIGTERM, on_term);
  std::signal(SIGINT, on_term);
  BusOptions o;
  o.domain = std::atoi(argv[1]);
  o.name = "hostile";
  const double seconds = std::atof(argv[2]);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  Participant p(o);
  auto obs1 = p.writer<ObservationMsg, ObservationMsgPubSubType>(obs_topic(1));
  auto obs2 = p.writer<ObservationMsg, ObservationMsgPubSubType>(obs_topic(2));
  auto obs0 = p.writer<ObservationMsg, ObservationMsgPubSubType>(obs_topic(0));
  auto st1 = p.writer<SharedStateMsg, SharedStateMsgPubSubType>(state_topic(1));
  auto st2 = p.writer<SharedStateMsg, SharedStateMsgPubSubType>(state_topic(2));
  auto cmd1 = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(cmd_topic(1));
  auto cmd2 = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(cmd_topic(2));
  auto cmd4 = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(cmd_topic(4));
  auto dec = p.writer<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic, {true, 256});
  auto ctl = p.writer<ControlMsg, ControlMsgPubSubType>(kControlTopic, {true, 256});
  CloseGuard guard{p};
  std::printf("hostile: publishing on domain %d\n", o.domain);
  std::fflush(stdout);
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  long sent = 0;
  for (std::int64_t k = 1; !g_stop && std::chrono::steady_clock::now() < end; ++k) {
    const std::int64_t tick = k % 200;
    ObservationMsg om;  // a NaN pose for hunter 1; an unknown id on hunter 2's topic
    om.tick_k(tick);
    om.vid(1);
    om.pose().x(nan);
    obs1->write(om);
    om.vid(99);
    om.pose().x(1.0);
    obs2->write(om);
    om.vid(0);
    om.velocity().y(nan);
    obs0->write(om);
    SharedStateMsg sm;  // a NaN pose from "hunter 1"; hunter 3 speaking on hunter 2's topic
    sm.tick_k(tick);
    sm.vid(1);
    sm.pose().y(nan);
    st1->write(sm);
    sm.vid(3);
    sm.pose().y(0.0);
    st2->write(sm);
    WheelCommandMsg cm;  // a command for vehicle 3 on vehicle 2's topic; NaN; an unknown id
    cm.tick_k(tick);
    cm.vid(3);
    cm.v_r(0.7);
    cm.v_l(-0.7);
    cmd2->write(cm);
    cm.vid(1);
    cm.v_r(nan);
    cmd1->write(cm);
    cm.vid(42);
    cm.v_r(0.5);
    cmd4->write(cm);
    DecisionMsg dm;  // hunt, with a slot for a hunter that does not exist
    dm.tick_k(tick);
    dm.stage(2);
    dm.ids({99});
    dm.distance({1.0});
    dm.mu({1.0, 0.0, 0.0});
    SlotMsg sl;
    sl.vid(99);
    sl.phi(0.5);
    dm.slots({sl});
    dec->write(dm);
    ControlMsg em;  // run-time events: "hunter 77 is killed", and a kind nobody knows
    em.kind(3);
    em.tick_k(tick);
    em.seq(1000000 + k);
    em.event_kind(0);
    em.hunter_id(77);
    ctl->write(em);
    em.seq(2000000 + k);
    em.event_kind(99);
    ctl->write(em);
    sent += 10;
    std::this_thread::sleep_for(std::chrono::milliseconds(10));
  }
  std::printf("hostile: sent %ld samples\n", sent);
  return 0;
}
