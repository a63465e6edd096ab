// SPDX-License-Identifier: Apache-2.0
// `corral replay`: a recording back onto DDS, same topics, types and QoS as the run,
// paced by the recorded sim time divided by --rate. Tick by tick in section 8's order:
// observations, commands, shared states, the decision, then the tick's ground truth.
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <random>
#include <thread>

#include "corral.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/common/heading.h"
#include "corral/record/db.h"
#include "corral/record/record.h"
#include "corral/scenario/loader.h"
#include "corralPubSubTypes.h"

namespace corral::record {

using namespace std::chrono;
using namespace corral::msg;
namespace fs = std::filesystem;

namespace {

/// A query ordered by tick, read one row ahead.
struct Cursor {
  Stmt q;
  bool has = false;
  Cursor(Db& db, const std::string& sql) : q(db.prepare(sql)) { has = q.row(); }
  std::int64_t tick() const { return q.col_i(0); }
  void next() { has = q.row(); }
  bool at(std::int64_t k) const { return has && tick() == k; }
  double d(int c, double none = 0.0) const { return q.is_null(c) ? none : q.col_d(c); }
};

std::uint8_t stage_code(const std::string& s) {
  return s == "hunt" ? 2 : s == "approach" ? 1 : 0;
}

/// This replay's run id, its own (issue 26 item 5): `replay-RECORDED-XXXXXXXX`, so that a
/// viewer that showed the last replay of the same recording takes this one for a new run.
std::string fresh_run_id(const std::string& recorded) {
  std::random_device rd;
  const auto now = static_cast<std::uint64_t>(system_clock::now().time_since_epoch().count());
  const std::uint64_t x = (static_cast<std::uint64_t>(rd()) << 16) ^ now ^
                          (static_cast<std::uint64_t>(::getpid()) << 40);
  char hex[16];
  std::snprintf(hex, sizeof hex, "%08x", static_cast<unsigned>((x ^ (x >> 32)) & 0xffffffffu));
  return "replay-" + recorded + "-" + hex;
}

}  // namespace

int run_replay(const ReplayArgs& a) {
  const std::string who = "replay";
  if (fs::is_directory(a.db))
    throw bus::BusError(
        a.db + ": a folder; replay needs a recording (corral record / corral launch --record)",
        true);
  if (!fs::exists(a.db)) throw bus::BusError(a.db + ": no such file", true);
  std::unique_ptr<Db> dbp;
  try {
    dbp = std::make_unique<Db>(a.db, true);
  } catch (const DbError& e) {
    throw bus::BusError(e.what(), true);
  }
  Db& db = *dbp;
  if (!db.has_table("truth") || !db.has_table("scenario"))
    throw bus::BusError(a.db + ": not a corral recording (no truth / scenario table)", true);
  ScenarioMsg sm;
  double dt = 0;
  {
    Stmt q = db.prepare(
        "SELECT run_id, source_name, source_digest, clock, rate, max_missed, dt, yaml FROM "
        "scenario LIMIT 1");
    if (!q.row() || q.is_null(7)) throw bus::BusError(a.db + ": no scenario YAML recorded", true);
    sm.run_id(fresh_run_id(q.col_t(0)));
    sm.source_name(q.col_t(1));
    sm.source_digest(q.col_t(2));
    sm.clock(q.col_t(3) == "lockstep" ? 1 : 0);
    sm.rate(q.is_null(4) ? 1.0 : q.col_d(4));
    sm.max_missed(static_cast<int32_t>(q.is_null(5) ? 5 : q.col_i(5)));
    dt = q.col_d(6);
    sm.yaml(q.col_t(7));
  }
  const Scenario s = scenario::load_string(sm.yaml(), a.db + " (scenario table)");
  std::vector<int> ids{0};
  for (int id : s.hunter_ids()) ids.push_back(id);

  std::int64_t first = 0, last = -1, end_tick = -1;
  bool captured = false, interrupted = false;
  {
    Stmt q = db.prepare("SELECT min(tick), max(tick) FROM truth");
    if (q.row() && !q.is_null(0)) {
      first = q.col_i(0);
      last = q.col_i(1);
    }
    Stmt e = db.prepare("SELECT tick, captured, interrupted FROM run_end LIMIT 1");
    if (e.row()) {
      end_tick = e.col_i(0);
      captured = e.col_i(1) != 0;
      interrupted = e.col_i(2) != 0;
    }
  }
  if (last < 0) throw bus::BusError(a.db + ": the truth table is empty", true);

  bus::BusOptions bo = a.bus;
  bo.name = "corral replay";
  bo.world = true;  // it stands in for the world: one per domain (domain_lock.h)
  bus::Participant p(bo);
  auto scen_w = p.writer<ScenarioMsg, ScenarioMsgPubSubType>(bus::kScenarioTopic, {true, 1});
  auto truth_w =
      p.writer<TruthMsg, TruthMsgPubSubType>(bus::kTruthTopic, {true, bus::kTickTopicDepth});
  auto dec_w = p.writer<DecisionMsg, DecisionMsgPubSubType>(bus::kDecisionTopic,
                                                            {true, bus::kTickTopicDepth});
  auto ctl_w = p.writer<ControlMsg, ControlMsgPubSubType>(bus::kControlTopic, {true, 1});
  auto rep_w = p.writer<ReportMsg, ReportMsgPubSubType>(bus::kReportTopic, {true, 256});
  std::map<int, std::unique_ptr<bus::Writer<ObservationMsg>>> obs_w;
  std::map<int, std::unique_ptr<bus::Writer<WheelCommandMsg>>> cmd_w;
  std::map<int, std::unique_ptr<bus::Writer<SharedStateMsg>>> st_w;
  for (int id : ids) {
    obs_w[id] = p.writer<ObservationMsg, ObservationMsgPubSubType>(bus::obs_topic(id),
                                                                   {true, bus::kTickTopicDepth});
    cmd_w[id] = p.writer<WheelCommandMsg, WheelCommandMsgPubSubType>(bus::cmd_topic(id),
                                                                     {true, bus::kTickTopicDepth});
    if (id)
      st_w[id] = p.writer<SharedStateMsg, SharedStateMsgPubSubType>(bus::state_topic(id),
                                                                    {true, bus::kTickTopicDepth});
  }
  bus::CloseGuard guard{p};
  scen_w->write(sm);
  // A viewer already running sees the run from its first tick.
  p.signal().wait_until(steady_clock::now() + seconds(2),
                        [&] { return truth_w->matched() > 0 || a.stop->load(); });
  bus::log_line(who,
                "replaying '" + s.name + "' ticks " + std::to_string(first) + "-" +
                    std::to_string(last) + " on domain " + std::to_string(a.bus.domain) +
                    (a.rate > 0 ? ", " + std::to_string(a.rate) + "x" : ", as fast as possible"));

  Cursor truth(db,
               "SELECT tick, t, vid, x, y, theta, live, v_r, v_l, u_x, u_y, stage, src_wall_ns "
               "FROM truth ORDER BY tick, rowid");
  // Schema 1 has no heading pair: its runs took libm's cos and sin of theta (NULL below).
  const bool has_heading = db.meta("schema_version").value_or("1") != "1";
  Cursor obs(
      db, std::string(
              "SELECT tick, vid, x, y, theta, vx, vy, target_seen, target_x, target_y, target_vx, "
              "target_vy, src_wall_ns, ") +
              (has_heading ? "heading_c, heading_s" : "NULL, NULL") +
              " FROM observation ORDER BY tick, vid, rowid");
  Cursor oo(db,
            "SELECT tick, vid, obstacle, cx, cy, radius, vx, vy FROM observation_obstacle ORDER BY "
            "tick, vid, rowid");
  Cursor ov(db,
            "SELECT tick, vid, other, x, y, theta, radius FROM observation_vehicle ORDER BY tick, "
            "vid, rowid");
  Cursor cmd(db,
             "SELECT tick, vid, v_r, v_l, u_x, u_y, obs_src_wall_ns, src_wall_ns FROM command "
             "ORDER BY tick, rowid");
  Cursor st(db,
            "SELECT tick, vid, x, y, theta, has_estimate, est_x, est_y, est_vx, est_vy, "
            "est_source_tick, est_origin, "
            "has_xhat, xhat_x, xhat_y, src_wall_ns FROM shared_state ORDER BY tick, rowid");
  Cursor dec(db,
             "SELECT tick, stage, strength_search, strength_approach, strength_hunt, src_wall_ns "
             "FROM decision "
             "ORDER BY tick, rowid");
  Cursor dh(
      db, "SELECT tick, vid, distance, mu_s, mu_m, mu_l FROM decision_hunter ORDER BY tick, rowid");
  Cursor ds(db, "SELECT tick, vid, phi FROM decision_slot ORDER BY tick, rowid");

  const auto t0 = steady_clock::now();
  std::int64_t k = first;
  auto skip_before = [](Cursor& c, std::int64_t k) {
    while (c.has && c.tick() < k) c.next();
  };
  for (; k <= last && !a.stop->load(); ++k) {
    if (a.rate > 0) {
      const double wall_s = static_cast<double>(k - first) * dt / a.rate;
      std::this_thread::sleep_until(
          t0 + duration_cast<steady_clock::duration>(duration<double>(wall_s)));
    }
    for (Cursor* c : {&obs, &oo, &ov, &cmd, &st, &dec, &dh, &ds}) skip_before(*c, k);
    while (obs.at(k)) {
      ObservationMsg m;
      const int vid = static_cast<int>(obs.q.col_i(1));
      m.tick_k(k);
      m.vid(vid);
      m.pose().x(obs.d(2));
      m.pose().y(obs.d(3));
      m.pose().theta(obs.d(4));
      const CosSin h = obs.q.is_null(13) ? cos_sin(obs.d(4)) : CosSin{obs.d(13), obs.d(14)};
      m.heading_dir().x(h.c);
      m.heading_dir().y(h.s);
      m.velocity().x(obs.d(5));
      m.velocity().y(obs.d(6));
      m.target_seen(obs.q.col_i(7) != 0);
      m.target_position().x(obs.d(8));
      m.target_position().y(obs.d(9));
      m.target_velocity().x(obs.d(10));
      m.target_velocity().y(obs.d(11));
      m.sent_wall_ns(obs.q.col_i(12));
      while (oo.at(k) && oo.q.col_i(1) < vid) oo.next();
      while (oo.at(k) && oo.q.col_i(1) == vid) {
        SensedObstacleMsg o;
        o.index(static_cast<int32_t>(oo.q.col_i(2)));
        o.center().x(oo.d(3));
        o.center().y(oo.d(4));
        o.radius(oo.d(5));
        o.velocity().x(oo.d(6));
        o.velocity().y(oo.d(7));
        m.obstacles().push_back(o);
        oo.next();
      }
      while (ov.at(k) && ov.q.col_i(1) < vid) ov.next();
      while (ov.at(k) && ov.q.col_i(1) == vid) {
        SensedVehicleMsg v;
        v.vid(static_cast<int32_t>(ov.q.col_i(2)));
        v.pose().x(ov.d(3));
        v.pose().y(ov.d(4));
        v.pose().theta(ov.d(5));
        v.radius(ov.d(6));
        m.vehicles().push_back(v);
        ov.next();
      }
      if (obs_w.count(vid)) obs_w[vid]->write(m);
      obs.next();
    }
    while (cmd.at(k)) {
      WheelCommandMsg m;
      const int vid = static_cast<int>(cmd.q.col_i(1));
      m.tick_k(k);
      m.vid(vid);
      m.v_r(cmd.d(2));
      m.v_l(cmd.d(3));
      m.u().x(cmd.d(4));
      m.u().y(cmd.d(5));
      m.obs_sent_wall_ns(cmd.q.col_i(6));
      m.sent_wall_ns(cmd.q.col_i(7));
      if (cmd_w.count(vid)) cmd_w[vid]->write(m);
      cmd.next();
    }
    while (st.at(k)) {
      SharedStateMsg m;
      const int vid = static_cast<int>(st.q.col_i(1));
      m.tick_k(k);
      m.vid(vid);
      m.pose().x(st.d(2));
      m.pose().y(st.d(3));
      m.pose().theta(st.d(4));
      m.has_estimate(st.q.col_i(5) != 0);
      m.est_position().x(st.d(6));
      m.est_position().y(st.d(7));
      m.est_velocity().x(st.d(8));
      m.est_velocity().y(st.d(9));
      m.est_source_tick(st.q.col_i(10));
      m.est_origin(static_cast<int32_t>(st.q.col_i(11)));
      m.has_xhat(st.q.col_i(12) != 0);
      m.xhat().x(st.d(13));
      m.xhat().y(st.d(14));
      m.sent_wall_ns(st.q.col_i(15));
      if (st_w.count(vid)) st_w[vid]->write(m);
      st.next();
    }
    while (dec.at(k)) {
      DecisionMsg m;
      m.tick_k(k);
      m.stage(stage_code(dec.q.col_t(1)));
      m.strength_search(dec.d(2));
      m.strength_approach(dec.d(3));
      m.strength_hunt(dec.d(4));
      m.sent_wall_ns(dec.q.col_i(5));
      while (dh.at(k)) {
        m.ids().push_back(static_cast<int32_t>(dh.q.col_i(1)));
        m.distance().push_back(dh.d(2, INFINITY));
        for (int c = 3; c < 6; ++c) m.mu().push_back(dh.d(c));
        dh.next();
      }
      while (ds.at(k)) {
        SlotMsg sl;
        sl.vid(static_cast<int32_t>(ds.q.col_i(1)));
        sl.phi(ds.d(2));
        m.slots().push_back(sl);
        ds.next();
      }
      dec_w->write(m);
      dec.next();
    }
    if (truth.at(k)) {
      TruthMsg m;
      m.tick_k(k);
      m.t(truth.d(1));
      bool staged = false;
      while (truth.at(k)) {
        TruthVehicleMsg v;
        v.vid(static_cast<int32_t>(truth.q.col_i(2)));
        v.pose().x(truth.d(3));
        v.pose().y(truth.d(4));
        v.pose().theta(truth.d(5));
        v.live(truth.q.is_null(6) || truth.q.col_i(6) != 0);
        v.has_cmd(!truth.q.is_null(7));
        v.v_r(truth.d(7));
        v.v_l(truth.d(8));
        v.u().x(truth.d(9));
        v.u().y(truth.d(10));
        if (!staged && !truth.q.is_null(11)) {
          m.stage(stage_code(truth.q.col_t(11)));
          staged = true;
        }
        m.sent_wall_ns(truth.q.col_i(12));
        m.vehicles().push_back(v);
        truth.next();
      }
      m.last(k == end_tick);
      m.captured(k == end_tick && captured);
      m.interrupted(k == end_tick && interrupted);
      truth_w->write(m);
    }
    if (a.progress) {
      const int width = 30;
      const int fill =
          last > first ? static_cast<int>((k - first) * width / (last - first)) : width;
      std::fprintf(stderr, "\r[%.*s%*s] t = %.2f / %.2f s", fill,
                   "==============================", width - fill, "", static_cast<double>(k) * dt,
                   static_cast<double>(last) * dt);
      std::fflush(stderr);
    }
  }
  if (a.progress) std::fprintf(stderr, "\n");
  const bool stopped = k <= last;
  ControlMsg c;
  c.kind(bus::kFinish);
  c.tick_k(std::min(k, last));
  c.code(stopped ? bus::kExitSignal : 0);
  c.reason(stopped ? "replay interrupted" : "replay finished");
  ctl_w->write(c);
  {
    Stmt q = db.prepare("SELECT json FROM result LIMIT 1");
    if (q.row()) {
      ReportMsg r;
      r.role("result");
      r.vid(-1);
      r.json(q.col_t(0));
      rep_w->write(r);
    }
  }
  // Reliable delivery of everything written (a late-matching reader is still being sent the
  // history): wait, bounded, until every reader has acknowledged every writer's samples.
  {
    const eprosima::fastrtps::Duration_t limit(5, 0);
    std::vector<bus::dds::DataWriter*> ws = {truth_w->raw(), dec_w->raw(), ctl_w->raw(),
                                             rep_w->raw()};
    for (auto& [id, w] : obs_w) ws.push_back(w->raw());
    for (auto& [id, w] : cmd_w) ws.push_back(w->raw());
    for (auto& [id, w] : st_w) ws.push_back(w->raw());
    for (auto* w : ws) w->wait_for_acknowledgments(limit);
  }
  std::this_thread::sleep_for(milliseconds(200));
  bus::log_line(who, stopped ? "interrupted at tick " + std::to_string(k) : "done");
  return stopped ? bus::kExitSignal : bus::kExitOk;
}

}  // namespace corral::record
