// SPDX-License-Identifier: Apache-2.0
// `corral target`: the target's behaviour (world::TargetBehaviour, as in the oracle) as its
// own process.
//
//   obs/0 reader --> TargetBehaviour::step --> cmd/0 writer
#include <nlohmann/json.hpp>
#include <thread>

#include "corral.h"
#include "corral/bus/convert.h"
#include "corral/bus/fleet.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/bus/validate.h"
#include "corral/world/target.h"
#include "corralPubSubTypes.h"

namespace corral::bus {

using namespace std::chrono;
using namespace msg;

namespace {

class TargetNode {
 public:
  explicit TargetNode(const ProcessArgs& a)
      : a_(a),
        ses_(a.bus, "target", kTargetId),
        rs_(ses_.await_settings(a.scenario, a.startup_timeout, *a.stop)),
        lockstep_(rs_.clock == ClockMode::lockstep),
        p_(ses_.participant()),
        obs_r_(p_.reader<ObservationMsg, ObservationMsgPubSubType>(obs_topic(kTargetId),
                                                                   tick_topic_qos(rs_, 64))),
        cmd_w_(p_.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(
            cmd_topic(kTargetId), tick_topic_qos(rs_, kTickTopicDepth))),
        guard_{p_},
        behaviour_(rs_.scenario),
        rules_(rs_.scenario) {}

  int run() {
    if (!ses_.signal().wait_until(steady_clock::now() + a_.startup_timeout, [&] {
          return (obs_r_->matched() >= 1 && cmd_w_->matched() >= 1) || a_.stop->load();
        })) {
      log_line(who_, "timed out waiting for the world to match");
      return kExitFault;
    }
    if (a_.stop->load()) return kExitSignal;
    ses_.status(kReady);
    for (;;) {
      // The first observation comes once every process is ready: the start-up limit.
      const auto limit = steps_ == 0 ? a_.startup_timeout : a_.stall_timeout;
      const bool have = ses_.signal().wait_until(steady_clock::now() + limit, [&] {
        return !obs_r_->empty() || ses_.finished() || a_.stop->load();
      });
      if (a_.stop->load()) return kExitSignal;
      if (ses_.finished() && obs_r_->empty()) break;
      if (!have) {
        log_line(who_, "no observation from the world within " +
                           std::to_string(a_.stall_timeout.count()) + " s");
        return kExitFault;
      }
      step();
    }
    ses_.report(
        nlohmann::json{{"steps", steps_}, {"bad_samples", nlohmann::json::parse(drops_.json())}}
            .dump());
    ses_.status(kFinished);
    std::this_thread::sleep_for(milliseconds(100));
    return kExitOk;
  }

 private:
  // Lockstep: every tick in order (the waypoint index is state); realtime: the newest.
  void step() {
    std::vector<ObservationMsg> in;
    obs_r_->drain(in);
    std::vector<const ObservationMsg*> ok;
    Observation obs;
    for (const auto& m : in) {  // bad samples: dropped, counted
      from_msg(m, obs);
      Drop why = rules_.observation(obs, kTargetId);
      if (why == Drop::ok && !gate_.accept(0, obs.tick)) why = Drop::old_tick;
      if (why == Drop::ok)
        ok.push_back(&m);
      else
        drops_.add(obs_topic(kTargetId), why);
    }
    if (ok.empty()) return;
    for (std::size_t i = lockstep_ ? 0 : ok.size() - 1; i < ok.size(); ++i) {
      from_msg(*ok[i], obs);
      to_msg(behaviour_.step(obs), cm_);
      cm_.obs_sent_wall_ns(ok[i]->sent_wall_ns());
      cm_.sent_wall_ns(wall_ns());
      cmd_w_->write(cm_);
      ++steps_;
    }
  }

  const ProcessArgs& a_;
  const std::string who_ = "target";
  Session ses_;
  const RunSettings rs_;
  const bool lockstep_;
  Participant& p_;
  std::unique_ptr<Reader<ObservationMsg>> obs_r_;
  std::unique_ptr<Writer<WheelCommandMsg>> cmd_w_;
  CloseGuard guard_;
  world::TargetBehaviour behaviour_;
  const SampleRules rules_;
  DropCounts drops_;
  TickGate gate_;
  WheelCommandMsg cm_;
  std::int64_t steps_ = 0;
};

}  // namespace

int run_target(const ProcessArgs& a) {
  return TargetNode(a).run();
}

}  // namespace corral::bus
