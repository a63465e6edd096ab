// SPDX-License-Identifier: Apache-2.0
// `corral world`: ground truth and the sim clock as their own process.
//
//   World::observe --> obs/<id> writers ...  cmd/<id> readers --> World::step
//   decision reader (stage that steered k, slots) --> OutcomeTracker, trajectory CSV
//
// The tick order is hunting-model.md section 8, with the same core calls as the oracle
// (tools/sim/src/sim.cpp), so a lockstep run writes the oracle's trajectory byte for byte.
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <thread>

#include "corral.h"
#include "corral/bus/convert.h"
#include "corral/bus/fleet.h"
#include "corral/bus/inject.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/bus/validate.h"
#include "corral/common/topology.h"
#include "corral/scenario/json.h"
#include "corral/scenario/loader.h"
#include "corral/sim/result.h"
#include "corral/sim/sim.h"
#include "corral/world/events.h"
#include "corral/world/outcome.h"
#include "corral/world/trajectory.h"
#include "corral/world/world.h"
#include "corralPubSubTypes.h"

namespace corral::bus {

using namespace std::chrono;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

double percentile(std::vector<double> v, double q) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const double pos = q * static_cast<double>(v.size() - 1);
  const std::size_t i = static_cast<std::size_t>(pos);
  const double f = pos - static_cast<double>(i);
  return i + 1 < v.size() ? v[i] * (1 - f) + v[i + 1] * f : v[i];
}

std::string read_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

}  // namespace

int run_world(const ProcessArgs& a) {
  const std::string who = "world";
  // Bad input first, before anything is written or announced.
  std::vector<scenario::Override> ov;
  for (const auto& x : a.sets) ov.push_back(scenario::parse_override(x));
  Scenario s =
      a.scenario.empty() ? scenario::load_default(ov) : scenario::load_file(a.scenario, ov);
  const std::string source_text =
      a.scenario.empty() ? scenario::default_scenario_text() : read_file(a.scenario);
  RunSettings rs;
  rs.clock = a.clock.value_or(s.clock);
  s.clock = rs.clock;
  rs.scenario = s;
  rs.rate = a.rate;
  rs.max_missed = a.max_missed;
  rs.run_id = s.name + "-" + std::to_string(wall_ns());
  const bool lockstep = rs.clock == ClockMode::lockstep;

  const std::string dir =
      a.out.empty() ? std::string("runs/") + s.name + "-" + std::to_string(::getpid()) : a.out;
  BusOptions bus = a.bus;
  bus.reserve_readers = std::max(bus.reserve_readers,
                                 static_cast<int>(s.hunters.size()) + 16);  // a command reader each
  Session ses(bus, "world", -1);  // a bad --profile is found here, before any output
  fs::create_directories(dir);
  Participant& p = ses.participant();
  using namespace msg;
  world::World w(s);
  const auto& vs = w.vehicles();
  const std::size_t nv = vs.size();
  std::vector<std::unique_ptr<Writer<ObservationMsg>>> obs_w(nv);
  std::vector<std::unique_ptr<Reader<WheelCommandMsg>>> cmd_r(nv);
  // Per-tick topics: the same QoS on both sides (fleet.h tick_topic_qos).
  for (std::size_t i = 0; i < nv; ++i) {
    obs_w[i] = p.writer<ObservationMsg, ObservationMsgPubSubType>(
        obs_topic(vs[i].id), tick_topic_qos(rs, kTickTopicDepth));
    cmd_r[i] = p.reader<WheelCommandMsg, WheelCommandMsgPubSubType>(cmd_topic(vs[i].id),
                                                                    tick_topic_qos(rs, 64));
  }
  auto dec_r =
      p.reader<DecisionMsg, DecisionMsgPubSubType>(kDecisionTopic, tick_topic_qos(rs, 256));
  auto fleet_w = p.writer<FleetMsg, FleetMsgPubSubType>(kFleetTopic, {true, 64});
  auto clock_w = p.writer<ClockMsg, ClockMsgPubSubType>(kClockTopic, {false, 8});
  // Ground truth and the result, for recorders and viewers (docs/RECORDING.md); no
  // process of the run reads them, and a writer without readers costs next to nothing.
  auto truth_w =
      p.writer<TruthMsg, TruthMsgPubSubType>(kTruthTopic, tick_topic_qos(rs, kTickTopicDepth));
  auto result_w = p.writer<ReportMsg, ReportMsgPubSubType>(kReportTopic, {true, 256});
  CloseGuard guard{p};
  ses.publish_settings(rs, a.scenario.empty() ? "(compiled-in default)" : a.scenario, source_text);

  // Wait until every process said ready and every entity is matched.
  std::map<std::pair<std::string, int>, StatusMsg> ready;
  std::vector<StatusMsg> st;
  auto all_ready = [&] {
    st.clear();
    ses.status_reader().drain(st);
    for (const auto& m : st)
      if (m.state() == kReady) ready[{m.role(), m.vid()}] = m;
    if (!ready.count({"decision", -1}) || !ready.count({"target", 0})) return false;
    if (a.wait_recorder && !ready.count({"recorder", -1})) return false;
    for (std::size_t i = 1; i < nv; ++i)
      if (!ready.count({"vehicle", vs[i].id})) return false;
    for (std::size_t i = 0; i < nv; ++i)
      if (obs_w[i]->matched() < 1 || cmd_r[i]->matched() < 1) return false;
    return dec_r->matched() >= 1;
  };
  log_line(who, "scenario '" + s.name + "', " + std::to_string(s.hunters.size()) + " hunters, " +
                    to_string(rs.clock) + " clock, domain " + std::to_string(a.bus.domain) +
                    "; waiting for the decision, the target and every vehicle");
  if (!ses.signal().wait_until(steady_clock::now() + a.startup_timeout,
                               [&] { return all_ready() || a.stop->load(); })) {
    std::string missing;
    if (!ready.count({"decision", -1})) missing += " decision";
    if (!ready.count({"target", 0})) missing += " target";
    if (a.wait_recorder && !ready.count({"recorder", -1})) missing += " recorder";
    for (std::size_t i = 1; i < nv; ++i)
      if (!ready.count({"vehicle", vs[i].id})) missing += " vehicle-" + std::to_string(vs[i].id);
    log_line(who, "start-up timed out after " + std::to_string(a.startup_timeout.count()) +
                      " s; not ready:" +
                      (missing.empty() ? std::string(" (DDS matching incomplete)") : missing));
    ses.send_finish(-1, kExitFault, "start-up timeout");
    return kExitFault;
  }
  if (a.stop->load()) {
    ses.send_finish(-1, kExitSignal, "interrupted");
    return kExitSignal;
  }
  try {
    ses.verify_security();  // matched peers must have been authenticated (security.h)
  } catch (const BusError&) {
    ses.send_finish(-1, kExitBadInput, "DDS Security not active");
    throw;
  }
  const auto t_start = steady_clock::now();
  log_line(who, "every process is ready: started at tick 0");

  Topology topo(s);
  world::OutcomeTracker tracker(s);
  const world::EventSchedule sched(s);
  // Run-time events (corral inject): the world alone gives each its tick and number.
  RuntimeEvents injected;
  std::vector<ControlMsg> requests;
  std::int64_t event_seq = 0;
  json injected_log = json::array();
  auto take_requests = [&](std::int64_t next) {  // `next`: the first tick not yet started
    requests.clear();
    ses.take_requests(requests);
    for (auto& r : requests) {
      if (r.kind() != kEventRequest) continue;
      const EventSpec e = event_from_msg(r);
      std::string why = check_event(e, s);
      // Lockstep: at the named tick (default the next); realtime: at once.
      std::int64_t at = r.tick_k() < 0 || !lockstep ? next : r.tick_k();
      if (why.empty() && at < next)
        why = "tick " + std::to_string(at) + " has already started (the world is at tick " +
              std::to_string(next) + ")";
      if (!why.empty()) {
        log_line(who, "rejected run-time event " + describe(e) + ": " + why);
        r.kind(kEventRejected);
        r.reason(r.reason() + "\n" + why);
        ses.send_control(r);
        continue;
      }
      r.kind(kEventInForce);
      r.tick_k(at);
      r.seq(++event_seq);
      ses.send_control(r);
      injected.add(r, next - 1, true);
      log_line(who, "run-time event #" + std::to_string(event_seq) + " (" + describe(e) +
                        ") takes effect at tick " + std::to_string(at));
    }
  };
  const fs::path csv_tmp = fs::path(dir) / "trajectory.csv.tmp";
  std::ofstream csv_file(csv_tmp, std::ios::binary | std::ios::trunc);
  if (!csv_file) throw BusError("cannot write " + csv_tmp.string());
  world::TrajectoryWriter csv(csv_file);

  std::vector<Observation> obs(nv);
  ObservationMsg om;
  std::vector<WheelCommand> cmds(nv);
  std::vector<char> have(nv, 0);
  std::vector<const WheelCommand*> cmd_ptr(nv, nullptr);
  std::vector<WheelCommand> last_cmd(nv);
  std::vector<int> missed(nv, 0);
  std::vector<WheelCommandMsg> cin;
  std::map<std::int64_t, decision::DecisionOutput> decisions;
  std::vector<DecisionMsg> din;
  decision::DecisionOutput steering;
  std::vector<WheelCommand> hunter_cmds;
  std::vector<double> latency_ms, vehicle_ms, return_ms;
  long late = 0, missing = 0, zeroed = 0, bad_cmd = 0;
  std::map<std::int64_t, long> missing_at;  // realtime: tick -> commands missing at its end
  const SampleRules rules(s);
  DropCounts drops;
  TickGate cmd_gate, dec_gate;
  std::vector<std::string> cmd_topics(nv);
  for (std::size_t i = 0; i < nv; ++i) cmd_topics[i] = cmd_topic(vs[i].id);
  std::vector<char> seen(nv, 0);  // a command came since the start or the last rejoin
  std::vector<std::map<std::int64_t, WheelCommand>> pending(nv);  // commands by tick
  // Clock offset of each vehicle's host against the world's, NTP-style from one
  // observation -> command round trip: the command's stamp (vehicle clock) against the
  // midpoint of the observation's sending and the command's reception (world clock),
  // within +- half the round trip; the sample with the shortest round trip is kept.
  struct OffsetEstimate {
    double offset_ms = 0, bound_ms = -1;
    long samples = 0;
  };
  std::vector<OffsetEstimate> clock_offset(nv);
  // What the world sees of each vehicle's link: DDS matching of its observation and
  // command topics (lost when the remote participant's lease expires), and the streaks
  // of ticks its command was missing (realtime).
  std::vector<char> linked(nv, 1);
  std::vector<std::int64_t> gap_from(nv, -1);
  std::vector<json> link_log(nv, json::array());
  std::int64_t k = 0;
  const double period_s = s.dt_s / (a.rate > 0 ? a.rate : 1.0);
  const auto rt0 = steady_clock::now();
  bool interrupted = false, fault = false;
  auto interrupted_now = [&] { return interrupted; };

  TruthMsg truth;
  truth.vehicles().resize(nv);
  auto publish_truth = [&](bool last) {
    truth.tick_k(k);
    truth.t(static_cast<double>(k) * s.dt_s);
    truth.stage(static_cast<std::uint8_t>(steering.stage));
    truth.last(last);
    truth.captured(last && tracker.outcome().captured);
    truth.interrupted(last && interrupted_now());
    for (std::size_t i = 0; i < nv; ++i) {
      TruthVehicleMsg& v = truth.vehicles()[i];
      v.vid(vs[i].id);
      v.pose().x(vs[i].pose.x);
      v.pose().y(vs[i].pose.y);
      v.pose().theta(vs[i].pose.theta);
      v.live(i == 0 || topo.live(vs[i].id));
      const WheelCommand* c = last ? nullptr : cmd_ptr[i];
      v.has_cmd(c != nullptr);
      v.v_r(c ? c->v_r_mps : 0.0);
      v.v_l(c ? c->v_l_mps : 0.0);
      v.u().x(c ? c->u.x() : 0.0);
      v.u().y(c ? c->u.y() : 0.0);
    }
    truth.sent_wall_ns(wall_ns());
    truth_w->write(truth);
  };

  auto drain = [&] {
    for (std::size_t i = 0; i < nv; ++i) {
      cin.clear();
      cmd_r[i]->drain(cin);
      const std::int64_t now = wall_ns();
      for (const auto& m : cin) {
        const WheelCommand wc = from_msg(m);
        Drop why = rules.command(wc, vs[i].id);
        if (why == Drop::ok && !cmd_gate.accept(vs[i].id, wc.tick)) why = Drop::old_tick;
        if (why != Drop::ok) {
          if (why == Drop::wrong_sender || why == Drop::unknown_id) ++bad_cmd;
          drops.add(cmd_topics[i], why);
          continue;
        }
        seen[i] = 1;
        if (m.obs_sent_wall_ns() > 0) {
          latency_ms.push_back(static_cast<double>(now - m.obs_sent_wall_ns()) * 1e-6);
          vehicle_ms.push_back(static_cast<double>(m.sent_wall_ns() - m.obs_sent_wall_ns()) * 1e-6);
          return_ms.push_back(static_cast<double>(now - m.sent_wall_ns()) * 1e-6);
          const double half_rt_ms = static_cast<double>(now - m.obs_sent_wall_ns()) * 0.5e-6;
          OffsetEstimate& ce = clock_offset[i];
          ++ce.samples;
          if (ce.bound_ms < 0 || half_rt_ms < ce.bound_ms) {
            ce.bound_ms = half_rt_ms;
            ce.offset_ms = (static_cast<double>(m.sent_wall_ns() - m.obs_sent_wall_ns()) -
                            static_cast<double>(now - m.obs_sent_wall_ns()) * 0.5) *
                           1e-6;
          }
        }
        pending[i][m.tick_k()] = wc;
      }
    }
    din.clear();
    dec_r->drain(din);
    for (const auto& m : din) {
      decision::DecisionOutput d = from_msg(m);
      Drop why = rules.decision(d, m.stage());
      if (why == Drop::ok && !dec_gate.accept(-1, d.tick)) why = Drop::old_tick;
      if (why != Drop::ok) {
        drops.add(kDecisionTopic, why);
        continue;
      }
      decisions[m.tick_k()] = std::move(d);
    }
  };

  // Graceful degradation (docs/FAULTS.md). A hunter whose command writer is no longer
  // alive (liveliness) or matched (its participant's lease ended) is declared lost at a
  // tick: a kill for everyone (corral/fleet); a ready status from it afterwards (a fresh
  // `corral vehicle --id N`) makes it rejoin: a revive. In lockstep a hunter is declared
  // lost only once its process is gone as well, so a slow machine never loses one.
  struct LostRecord {
    int id;
    std::int64_t tick;
    double detect_ms;  // from the liveliness / match loss to the declaration
    std::string reason;
  };
  std::vector<LostRecord> lost_log;
  std::vector<std::pair<int, std::int64_t>> rejoin_log;
  std::vector<char> fleet_lost(nv, 0);        // declared lost (not by a scenario event)
  std::vector<char> ready_since_loss(nv, 0);  // a ready status came after the declaration
  std::vector<StatusMsg> st_run;
  auto send_fleet = [&](int id, int kind, std::int64_t tick, const std::string& why) {
    FleetMsg fm;
    fm.vid(id);
    fm.kind(kind);
    fm.tick_k(tick);
    fm.reason(why);
    fleet_w->write(fm);
  };
  auto vehicle_status = [&](int id) -> const StatusMsg* {
    auto it = ready.find({"vehicle", id});
    return it == ready.end() ? nullptr : &it->second;
  };
  auto drain_status = [&] {
    st_run.clear();
    ses.status_reader().drain(st_run);
    for (const auto& m : st_run) {
      if (m.state() != kReady) continue;
      if (m.role() == "vehicle") {
        if (!rules.is_hunter(m.vid())) {
          drops.add(kStatusTopic, Drop::unknown_id);
          continue;
        }
        const int vi = w.index_of(m.vid());
        if (vi > 0 && fleet_lost[static_cast<std::size_t>(vi)])
          ready_since_loss[static_cast<std::size_t>(vi)] = 1;
      }
      ready[{m.role(), m.vid()}] = m;
    }
  };
  std::vector<WheelCommand> last_cmd_zero(nv);
  std::int64_t tick_started_ns = 0;  // steady clock, when tick k's observations went out
  constexpr std::int64_t kOverdueBeforePidCheck_ns = 100'000'000;
  // Declares lost / rejoined hunters at tick k; returns true when one changed.
  auto check_fleet = [&](std::int64_t k, bool mid_tick) {
    drain_status();
    bool changed = false;
    for (std::size_t i = 1; i < nv; ++i) {
      const int id = vs[i].id;
      if (fleet_lost[i]) {
        if (mid_tick || !ready_since_loss[i] || cmd_r[i]->matched() < 1 || obs_w[i]->matched() < 1)
          continue;
        fleet_lost[i] = ready_since_loss[i] = 0;
        seen[i] = 0;
        if (topo.live(id)) continue;  // a scenario revive came first
        EventSpec e;
        e.kind = EventKind::revive;
        e.hunter = id;
        topo.apply(e, k);
        w.apply_event(e);
        cmd_gate.reset(id);
        send_fleet(id, kFleetRejoined, k, "ready again");
        rejoin_log.emplace_back(id, k);
        log_line(who, "hunter " + std::to_string(id) + " rejoined at tick " + std::to_string(k));
        changed = true;
        continue;
      }
      if (!topo.live(id) || !seen[i]) continue;
      const bool unmatched = cmd_r[i]->matched() < 1;
      // Liveliness only in realtime (tick_topic_qos). In lockstep: the lease, or a command
      // overdue by 100 ms (wait_all looks again at least that often) from a process
      // that is gone (this host only: a remote one is the lease's to tell).
      const bool overdue = lockstep && mid_tick && !pending[i].count(k) &&
                           steady_ns() - tick_started_ns > kOverdueBeforePidCheck_ns;
      const bool dead = unmatched || overdue || (!lockstep && cmd_r[i]->alive() < 1);
      if (!dead) continue;
      if (lockstep) {
        const StatusMsg* st = vehicle_status(id);
        if (!st || !process_gone(st->pid(), st->host())) continue;
      }
      std::int64_t since = std::max(cmd_r[i]->lost_at_ns(), cmd_r[i]->unmatched_at_ns());
      if (overdue && !unmatched) since = tick_started_ns;
      const double detect_ms = since > 0 ? static_cast<double>(steady_ns() - since) * 1e-6 : 0.0;
      const std::string why = unmatched ? "participant lease expired"
                              : overdue ? "its process is gone (command overdue)"
                                        : "liveliness lost";
      EventSpec e;
      e.kind = EventKind::kill;
      e.hunter = id;
      topo.apply(e, k);
      w.apply_event(e);
      fleet_lost[i] = 1;
      ready_since_loss[i] = 0;
      last_cmd[i] = last_cmd_zero[i];
      missed[i] = 0;
      pending[i].clear();
      send_fleet(id, kFleetLost, k, why);
      lost_log.push_back({id, k, detect_ms, why});
      log_line(who, "hunter " + std::to_string(id) + " lost at tick " + std::to_string(k) + " (" +
                        why + ")");
      changed = true;
    }
    return changed;
  };
  // Scenario kill / revive in a run under `corral launch`: the launcher kills the
  // process at the kill's tick and starts a fresh one at the revive's (lockstep).
  SupervisorLink supervisor(a.supervisor_fd);
  struct Restart {
    int id;
    std::int64_t killed = -1, started = -1;
  };
  std::vector<Restart> restarts;
  std::map<int, int> killed_pid;
  auto supervise = [&](const EventSpec& e, std::int64_t k) {
    if (!supervisor.active() || !lockstep) return;
    if (e.kind == EventKind::kill) {
      const StatusMsg* st = vehicle_status(e.hunter);
      killed_pid[e.hunter] = st ? st->pid() : -1;
      if (supervisor.kill_vehicle(e.hunter)) {
        restarts.push_back({e.hunter, k, -1});
        log_line(who, "tick " + std::to_string(k) + ": kill event: vehicle " +
                          std::to_string(e.hunter) + " stopped by the launcher");
      }
    } else if (e.kind == EventKind::revive && killed_pid.count(e.hunter)) {
      if (!supervisor.start_vehicle(e.hunter, k)) return;
      for (auto& r : restarts)
        if (r.id == e.hunter && r.started < 0) r.started = k;
      // Wait for the fresh process: ready (another pid) and matched.
      const int vi = w.index_of(e.hunter);
      const int old = killed_pid[e.hunter];
      killed_pid.erase(e.hunter);
      const bool ok = ses.signal().wait_until(steady_clock::now() + a.startup_timeout, [&] {
        drain_status();
        const StatusMsg* st = vehicle_status(e.hunter);
        return (st && st->pid() != old && obs_w[static_cast<std::size_t>(vi)]->matched() >= 1 &&
                cmd_r[static_cast<std::size_t>(vi)]->matched() >= 1) ||
               a.stop->load();
      });
      log_line(who, "tick " + std::to_string(k) + ": revive event: vehicle " +
                        std::to_string(e.hunter) + (ok ? " restarted" : " did not come back"));
    }
  };

  std::string fault_reason;
  for (k = 0;; ++k) {
    take_requests(k);
    for (const EventSpec* e : sched.at(k)) {
      topo.apply(*e, k);
      w.apply_event(*e);
      supervise(*e, k);
    }
    // After the scenario's own events of the tick, in sequence order (inject.h).
    for (const EventSpec& e : injected.at(k)) {
      topo.apply(e, k);
      w.apply_event(e);
      log_line(who, "tick " + std::to_string(k) + ": run-time event " + describe(e) + " in force");
      injected_log.push_back({{"tick", k},
                              {"time_s", static_cast<double>(k) * s.dt_s},
                              {"event", describe(e)},
                              {"kind", to_string(e.kind)}});
    }
    const std::int64_t events_in_force = injected.count_up_to(k);
    if (!lockstep) check_fleet(k, false);
    // Step 1: the state at tick k.
    const bool ended = tracker.evaluate(w);
    if (a.stop->load()) interrupted = true;
    if (ended || interrupted) {
      // The last row names the stage in force: the decision's output of k-1.
      if (k >= 1 && lockstep && !interrupted) {
        ses.signal().wait_until(steady_clock::now() + a.stall_timeout, [&] {
          drain();
          return decisions.count(k - 1) > 0 || a.stop->load();
        });
      }
      if (k >= 1) {
        auto d = decisions.upper_bound(k - 1);
        if (d != decisions.begin() && std::prev(d)->first <= k - 1) steering = std::prev(d)->second;
      }
      for (std::size_t i = 0; i < nv; ++i)
        csv.row(k, static_cast<double>(k) * s.dt_s, vs[i].id, vs[i].pose, nullptr,
                i == 0 ? "" : decision::to_string(steering.stage));
      if (interrupted && !ended) {
        tracker.outcome().interrupted = true;
        tracker.outcome().end_tick = k;
      }
      publish_truth(true);
      break;
    }
    // Each live vehicle gets its observation.
    const std::int64_t sent = wall_ns();
    tick_started_ns = steady_ns();
    for (std::size_t i = 0; i < nv; ++i) {
      have[i] = 0;
      cmd_ptr[i] = nullptr;
      if (i > 0 && !topo.live(vs[i].id)) continue;
      bool muted = false;  // test hook: the world stops observing this vehicle
      for (const auto& [cid, ct] : a.cut_obs) muted = muted || (cid == vs[i].id && k >= ct);
      if (muted) continue;
      w.observe(vs[i].id, obs[i]);
      to_msg(obs[i], om);
      om.sent_wall_ns(sent);
      om.events_in_force(events_in_force);
      obs_w[i]->write(om);
    }
    if (!lockstep) {
      ClockMsg cm;
      cm.tick_k(k);
      cm.sent_wall_ns(sent);
      clock_w->write(cm);
    }
    // Step 4's wait: every live vehicle's wheel speeds for tick k (and, for the record,
    // the decision's output of k-1, which steered this tick).
    auto complete = [&] {
      drain();
      for (std::size_t i = 0; i < nv; ++i) {
        if (i > 0 && !topo.live(vs[i].id)) continue;
        if (!pending[i].count(k)) return false;
      }
      return k == 0 || decisions.count(k - 1) > 0;
    };
    if (lockstep) {
      // Woken once, by the last of the commands of tick k and the decision's output of
      // k-1 to arrive (Signal::wait_all), not once per sample.
      const auto limit = steady_clock::now() + a.stall_timeout;
      const auto missing = [&]() -> std::uint64_t {
        drain();
        if (a.stop->load()) return 0;
        check_fleet(k, true);  // a hunter declared lost is no longer waited for
        std::uint64_t m = 0;
        for (std::size_t i = 0; i < nv; ++i)
          if ((i == 0 || topo.live(vs[i].id)) && !pending[i].count(k)) m |= cmd_r[i]->bit();
        if (k > 0 && !decisions.count(k - 1)) m |= dec_r->bit();
        return m;
      };
      if (!ses.signal().wait_all(limit, missing)) {
        std::string who_missing;
        for (std::size_t i = 0; i < nv; ++i)
          if ((i == 0 || topo.live(vs[i].id)) && !pending[i].count(k))
            who_missing += i == 0 ? " target" : " vehicle-" + std::to_string(vs[i].id);
        if (k > 0 && !decisions.count(k - 1)) who_missing += " decision";
        fault = true;
        fault_reason = "no progress at tick " + std::to_string(k) + " for " +
                       std::to_string(a.stall_timeout.count()) + " s; waiting for:" + who_missing;
        break;
      }
      if (a.stop->load()) {
        interrupted = true;
        tracker.outcome().interrupted = true;
        tracker.outcome().end_tick = k;
        break;
      }
    } else {
      // Realtime: the tick lasts dt / rate of wall time whatever arrives; commands are
      // drained as they come so that the loop latency is measured at reception.
      const auto tick_end = rt0 + duration_cast<steady_clock::duration>(
                                      duration<double>(period_s * static_cast<double>(k + 1)));
      ses.signal().wait_until(tick_end, [&] { return complete() || a.stop->load(); });
      std::this_thread::sleep_until(tick_end);
      drain();
    }
    hunter_cmds.clear();
    for (std::size_t i = 0; i < nv; ++i) {
      const bool m = obs_w[i]->matched() >= 1 && cmd_r[i]->matched() >= 1;
      if (m != static_cast<bool>(linked[i])) {
        linked[i] = m;
        link_log[i].push_back(
            {{"tick", k}, {"event", m ? "matched again" : "unmatched (lease expired)"}});
        log_line(who,
                 "tick " + std::to_string(k) + ": " +
                     (i == 0 ? std::string("target") : "vehicle " + std::to_string(vs[i].id)) +
                     (m ? " is back on DDS" : " lost on DDS (its participant's lease expired)"));
      }
      if (i > 0 && !topo.live(vs[i].id)) continue;
      const bool has_cmd = pending[i].count(k) > 0;
      if (!has_cmd && gap_from[i] < 0) gap_from[i] = k;
      if (has_cmd && gap_from[i] >= 0) {
        if (k - gap_from[i] > rs.max_missed)
          link_log[i].push_back({{"tick", gap_from[i]},
                                 {"event", "commands missing"},
                                 {"until_tick", k},
                                 {"ticks", k - gap_from[i]}});
        gap_from[i] = -1;
      }
      auto it = pending[i].find(k);
      if (it != pending[i].end()) {
        cmds[i] = it->second;
        last_cmd[i] = it->second;
        missed[i] = 0;
      } else {
        // Realtime: keep the last command; zero the wheels after max_missed ticks.
        ++missing;
        ++missing_at[k];
        cmds[i] = last_cmd[i];
        cmds[i].tick = k;
        if (++missed[i] > rs.max_missed) {
          cmds[i].v_r_mps = cmds[i].v_l_mps = 0.0;
          cmds[i].u = Vec2(0, 0);
          ++zeroed;
        }
      }
      // Older commands still queued arrived too late for their tick.
      for (auto p2 = pending[i].begin(); p2 != pending[i].end() && p2->first <= k;) {
        if (p2->first < k) ++late;
        p2 = pending[i].erase(p2);
      }
      cmd_ptr[i] = &cmds[i];
      if (i > 0) hunter_cmds.push_back(cmds[i]);
    }
    if (k >= 1) {
      auto d = lockstep ? decisions.find(k - 1) : decisions.upper_bound(k - 1);
      if (!lockstep && d != decisions.begin()) d = std::prev(d);
      if (d != decisions.end() && (lockstep || d->first <= k - 1)) steering = d->second;
      decisions.erase(decisions.begin(), decisions.lower_bound(k - 1));
    }
    tracker.add_commands(hunter_cmds, static_cast<int>(steering.stage));
    tracker.add_disagreement(world::consensus_disagreement(w, topo, steering, s));
    for (std::size_t i = 0; i < nv; ++i)
      csv.row(k, static_cast<double>(k) * s.dt_s, vs[i].id, vs[i].pose, cmd_ptr[i],
              i == 0 ? "" : decision::to_string(steering.stage));
    publish_truth(false);
    if (a.trace_hash) {
      std::printf("trace %lld %016llx\n", static_cast<long long>(k),
                  static_cast<unsigned long long>(sim::TickHasher::of_tick(k, vs, cmd_ptr)));
    }
    w.step(cmd_ptr);
  }
  const double wall_s = duration<double>(steady_clock::now() - t_start).count();
  const int code = fault ? kExitFault : interrupted ? kExitSignal : 0;
  ses.send_finish(k, code, fault ? fault_reason : interrupted ? "interrupted" : "finished");
  // The status this process returns (the outcome is complete: finish() below only adds
  // the lost hunters and path lengths), known from here on, for an abort in Fast DDS
  // while the others leave.
  const int exit_code = fault                               ? kExitFault
                        : interrupted                       ? kExitSignal
                        : sim::succeeded(tracker.outcome()) ? kExitOk
                                                            : kExitNotCaptured;
  mark_run_over(who, exit_code);
  if (fault) log_line(who, fault_reason);

  std::vector<int> lost;
  for (int id : topo.ids())
    if (!topo.live(id) || topo.is_cut(id)) lost.push_back(id);
  tracker.finish(w, lost);
  csv.flush();
  csv_file.close();
  fs::rename(csv_tmp, fs::path(dir) / "trajectory.csv");

  // Everyone's counters, for a moment.
  json reports = json::object();
  std::vector<ReportMsg> rin;
  std::size_t expect_reports = 2;  // the decision, the target, every hunter live at the end
  for (int id : topo.ids()) expect_reports += topo.live(id) ? 1 : 0;
  ses.signal().wait_until(steady_clock::now() + seconds(3), [&] {
    ses.report_reader().drain(rin);
    for (const auto& r : rin) {
      const bool known = (r.role() == "vehicle" && rules.is_hunter(r.vid())) ||
                         r.role() == "decision" || r.role() == "target";
      json body = json::parse(r.json(), nullptr, false);
      if (!known || !body.is_object()) {
        drops.add(kReportTopic, known ? Drop::malformed : Drop::unknown_id);
        continue;
      }
      const std::string key =
          r.role() == "vehicle" ? "vehicle-" + std::to_string(r.vid()) : r.role();
      reports[key] = std::move(body);
    }
    rin.clear();
    return reports.size() >= expect_reports;
  });

  const world::Outcome& o = tracker.outcome();
  json res = sim::outcome_json(s, o);
  json run = {{"mode", "distributed"},
              {"clock", to_string(rs.clock)},
              {"domain", a.bus.domain},
              {"corral_version", CORRAL_VERSION_STRING},
              {"wall_time_s", wall_s},
              {"ticks_per_s", wall_s > 0 ? static_cast<double>(o.ticks()) / wall_s : 0.0},
              {"late_commands", late},
              {"missing_commands", missing},
              {"missing_commands_by_tick",
               [&] {
                 nlohmann::json j = nlohmann::json::object();
                 for (const auto& [t, n] : missing_at) j[std::to_string(t)] = n;
                 return j;
               }()},
              {"zeroed_commands", zeroed},
              {"bad_commands_dropped", bad_cmd},
              {"processes", reports}};
  // Faults (docs/FAULTS.md): hunters lost and rejoined, processes restarted at scenario
  // events, and every bad sample dropped, the world's and those the others reported.
  json lost_j = json::array();
  for (const auto& l : lost_log)
    lost_j.push_back({{"id", l.id},
                      {"tick", l.tick},
                      {"time_s", static_cast<double>(l.tick) * s.dt_s},
                      {"reason", l.reason},
                      {"detection_ms", l.detect_ms}});
  json rejoined_j = json::array();
  for (const auto& [id, t] : rejoin_log)
    rejoined_j.push_back({{"id", id}, {"tick", t}, {"time_s", static_cast<double>(t) * s.dt_s}});
  run["lost"] = lost_j;
  run["rejoined"] = rejoined_j;
  if (!restarts.empty()) {
    json rj2 = json::array();
    for (const auto& r : restarts)
      rj2.push_back({{"id", r.id}, {"killed_at_tick", r.killed}, {"started_at_tick", r.started}});
    run["restarted"] = rj2;
  }
  {
    json bad = json::object();
    long total = drops.total();
    bad["world"] = json::parse(drops.json());
    for (auto& [name, rep] : reports.items())
      if (rep.is_object() && rep.contains("bad_samples") && rep["bad_samples"].is_object()) {
        bad[name] = rep["bad_samples"];
        if (rep["bad_samples"].contains("total") && rep["bad_samples"]["total"].is_number_integer())
          total += rep["bad_samples"]["total"].get<long>();
      }
    bad["total"] = total;
    run["bad_samples"] = bad;
  }
  if (!latency_ms.empty())
    run["loop_latency_ms"] = {{"p50", percentile(latency_ms, 0.5)},
                              {"p99", percentile(latency_ms, 0.99)},
                              {"max", *std::max_element(latency_ms.begin(), latency_ms.end())},
                              {"samples", latency_ms.size()}};
  if (!vehicle_ms.empty())
    run["loop_breakdown_ms"] = {{"obs_to_command_sent_p50", percentile(vehicle_ms, 0.5)},
                                {"command_to_world_p50", percentile(return_ms, 0.5)}};
  run["dds"] = ses.security_json();
  if (!lockstep) run["rate"] = a.rate;
  if (fault) run["fault"] = fault_reason;
  run["injected_events"] = injected_log;
  {
    json links = json::object();
    for (std::size_t i = 0; i < nv; ++i) {
      if (gap_from[i] >= 0)
        link_log[i].push_back({{"tick", gap_from[i]},
                               {"event", "commands missing"},
                               {"until_tick", nullptr},
                               {"ticks", k - gap_from[i]}});
      if (!link_log[i].empty())
        links[i == 0 ? "target" : "vehicle-" + std::to_string(vs[i].id)] = link_log[i];
    }
    run["links"] = links;
  }
  {
    // Per vehicle and per host: what realtime sample ages across hosts are measured with.
    json per_vehicle = json::object(), per_host = json::object();
    char self[256] = {0};
    ::gethostname(self, sizeof self - 1);
    for (std::size_t i = 0; i < nv; ++i) {
      const OffsetEstimate& ce = clock_offset[i];
      if (ce.bound_ms < 0) continue;
      const std::string key = i == 0 ? "target" : "vehicle-" + std::to_string(vs[i].id);
      auto r = ready.find({i == 0 ? "target" : "vehicle", vs[i].id});
      const std::string host = r != ready.end() ? r->second.host() : "?";
      per_vehicle[key] = {{"host", host},
                          {"offset_ms", ce.offset_ms},
                          {"uncertainty_ms", ce.bound_ms},
                          {"samples", ce.samples}};
      if (!per_host.contains(host) || per_host[host]["uncertainty_ms"].get<double>() > ce.bound_ms)
        per_host[host] = {{"offset_ms", ce.offset_ms}, {"uncertainty_ms", ce.bound_ms}};
    }
    run["clock_offset_ms"] = {
        {"world_host", self}, {"hosts", per_host}, {"processes", per_vehicle}};
    for (const auto& [host, v] : per_host.items())
      if (std::abs(v["offset_ms"].get<double>()) > 1.0 + v["uncertainty_ms"].get<double>())
        log_line(who, "host " + host + ": clock offset " +
                          std::to_string(v["offset_ms"].get<double>()) +
                          " ms against the world's (synchronise the clocks, e.g. chrony: realtime "
                          "sample ages "
                          "across hosts depend on it)");
  }
  res["run"] = run;
  sim::write_atomic(fs::path(dir) / "result.json", res.dump(2) + "\n");
  {
    ReportMsg rm;  // the result for recorders (role "result"); the world's reader ignores it now
    rm.role("result");
    rm.vid(-1);
    rm.json(res.dump());
    result_w->write(rm);
  }
  json rj = {
      {"corral_version", CORRAL_VERSION_STRING},
      {"command", a.command_line},
      {"scenario", scenario::to_json(s)},
      {"scenario_file", a.scenario.empty() ? "(compiled-in default: paper-5.2)" : a.scenario},
      {"clock", to_string(rs.clock)},
      {"rerun", "corral launch " + a.scenario + " --clock " + to_string(rs.clock)}};
  sim::write_atomic(fs::path(dir) / "run.json", rj.dump(2) + "\n");
  if (!a.trace_hash) sim::print_summary(stdout, s, o, dir);
  if (a.json) std::printf("%s\n", res.dump().c_str());
  std::fflush(stdout);
  // A recorder may lag behind (it runs at a lower priority): the run's samples stay with
  // their writers until it has acknowledged them, or 5 s. A writer deleted earlier takes
  // its unacknowledged samples with it.
  if (truth_w->matched() > 0)
    truth_w->raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
  for (auto& w : obs_w)
    if (w && w->matched() > 0)
      w->raw()->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
  std::this_thread::sleep_for(milliseconds(200));  // the finish reaches everyone
  return exit_code;
}

}  // namespace corral::bus
