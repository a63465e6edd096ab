// SPDX-License-Identifier: Apache-2.0
#include "corral/sim/sim.h"

#include <algorithm>
#include <chrono>
#include <cstring>
#include <optional>
#include <vector>

#include "corral/agents/hunter.h"
#include "corral/agents/inbox.h"
#include "corral/common/topology.h"
#include "corral/decision/decision.h"
#include "corral/world/events.h"
#include "corral/world/target.h"
#include "corral/world/trajectory.h"
#include "corral/world/world.h"

namespace corral::sim {

void TickHasher::add(double v) {
  std::uint64_t bits;
  std::memcpy(&bits, &v, sizeof bits);
  add(static_cast<std::int64_t>(bits));
}

std::uint64_t TickHasher::of_tick(std::int64_t k, const std::vector<world::Vehicle>& vs,
                                  const std::vector<const WheelCommand*>& cmds) {
  TickHasher h;
  h.add(k);
  for (std::size_t i = 0; i < vs.size(); ++i) {
    h.add(vs[i].pose.x);
    h.add(vs[i].pose.y);
    h.add(vs[i].pose.theta);
    h.add(vs[i].heading.c);  // carried state too (MODEL-CHOICES.md, heading direction)
    h.add(vs[i].heading.s);
    if (i < cmds.size() && cmds[i]) {
      h.add(cmds[i]->v_r_mps);
      h.add(cmds[i]->v_l_mps);
    }
  }
  return h.value();
}

void TickHasher::add(std::int64_t v) {
  auto u = static_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) {
    h_ = (h_ ^ (u & 0xff)) * 0x100000001b3ULL;
    u >>= 8;
  }
}

const char* decision_csv_header() {
  return "tick,t,stage,strength_search,strength_approach,strength_hunt";
}

SimResult run_oracle(const Scenario& s, const SimOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  world::World w(s);
  Topology topo(s);
  decision::Decision dec(s);
  world::TargetBehaviour target(s);
  world::OutcomeTracker tracker(s);
  const world::EventSchedule schedule(s);
  const std::vector<const EventSpec*> kNoEvents;  // most scenarios: no lookup per tick
  std::optional<world::TrajectoryWriter> csv;
  if (opt.csv) csv.emplace(*opt.csv);
  if (opt.decision_csv) *opt.decision_csv << decision_csv_header() << '\n';

  // Per hunter, by vehicle index (index 0 is the target).
  const auto& vs = w.vehicles();
  const std::size_t nv = vs.size();
  std::vector<std::optional<agents::Hunter>> hunters(nv);
  std::vector<agents::Inbox> inbox(nv);
  // contract_net: each hunter's contract packets in flight, posted with its shared state
  // of the same tick (same edge, same due tick); the receiver orders them itself.
  const bool contract = s.strategy == StrategyKind::contract_net;
  std::vector<std::vector<std::pair<std::int64_t, agents::ContractPacket>>> cinbox(contract ? nv
                                                                                            : 0);
  for (std::size_t i = 1; i < nv; ++i) hunters[i].emplace(s, vs[i].id);

  std::vector<Observation> obs(nv);
  std::vector<const WheelCommand*> cmd_ptr(nv, nullptr);
  std::vector<WheelCommand> hunter_cmds;
  std::vector<agents::HunterStep> steps(nv);  // each hunter's output of the tick
  // The output of tick k-1 (none before the first: tick -1, search, no slots) is the
  // decision's last output until dec.step(k) replaces it, so it is read in place rather
  // than copied every tick; everything of tick k that needs it runs before that call.
  const decision::DecisionOutput& steering = dec.last();
  SimResult res;

  for (std::int64_t k = 0;; ++k) {
    // Events of tick k, before anything else of it, in file order (section 2).
    for (const EventSpec* e : s.events.empty() ? kNoEvents : schedule.at(k)) {
      topo.apply(*e, k);
      w.apply_event(*e);
      const int i = w.index_of(e->hunter);
      if (e->kind == EventKind::kill && i > 0) {
        hunters[i].reset();
        for (std::size_t j = 1; j < nv; ++j) {
          inbox[j].forget(e->hunter);
          if (hunters[j]) hunters[j]->forget(e->hunter);
          if (contract) {
            auto& q = cinbox[j];
            q.erase(std::remove_if(q.begin(), q.end(),
                                   [&](const auto& x) { return x.second.from == e->hunter; }),
                    q.end());
          }
        }
        dec.forget(e->hunter);
      } else if (e->kind == EventKind::revive && i > 0 && !hunters[i]) {
        hunters[i].emplace(s, e->hunter);  // empty memory
        inbox[i].clear();
        if (contract) cinbox[i].clear();
      }
    }

    // Step 1: the state at tick k, collisions and capture.
    const bool ended = tracker.evaluate(w);
    const bool stop = opt.stop && opt.stop->load(std::memory_order_relaxed);
    if (ended || stop) {
      if (csv)
        for (std::size_t i = 0; i < nv; ++i)
          csv->row(k, static_cast<double>(k) * s.dt_s, vs[i].id, vs[i].pose, nullptr,
                   i == 0 ? "" : decision::to_string(steering.stage));
      if (stop && !ended) {
        tracker.outcome().interrupted = true;
        tracker.outcome().end_tick = k;
      }
      break;
    }

    // Step 2: every live hunter, then the target. Their observations first: they read
    // only the world at tick k.
    agents::Steering steer;
    steer.stage = static_cast<int>(steering.stage);
    std::fill(cmd_ptr.begin(), cmd_ptr.end(), nullptr);
    hunter_cmds.clear();
    for (std::size_t i = 1; i < nv; ++i) {
      if (!hunters[i]) continue;
      agents::Hunter& h = *hunters[i];
      inbox[i].deliver(k, [&](const SharedState& st) { h.receive(st); });
      if (contract) {
        auto& q = cinbox[i];
        auto keep = q.begin();
        for (auto& x : q) {
          if (x.first <= k)
            h.receive_contract(x.second);
          else {
            if (&*keep != &x)
              *keep = std::move(x);  // never a self-move (it would empty the packet)
            ++keep;
          }
        }
        q.erase(keep, q.end());
      }
      w.observe(vs[i].id, obs[i]);
    }
    // The target: only the part of its observation its behaviour reads.
    if (target.senses_surroundings())
      w.observe(kTargetId, obs[0]);
    else
      w.observe_self(kTargetId, obs[0]);
    for (std::size_t i = 1; i < nv; ++i) {
      if (!hunters[i]) continue;
      const decision::Slot* slot = steering.find_slot(vs[i].id);
      steer.slot_rad = slot ? std::optional<double>(slot->phi_rad) : std::nullopt;
      if (slot) steer.slot_dir = slot->dir;
      hunters[i]->step(obs[i], steer, topo, steps[i]);  // in place: read below, not copied
      ++res.stats.hunter_steps;
    }
    for (std::size_t i = 1; i < nv; ++i) {
      if (!hunters[i]) continue;
      const agents::HunterStep& hs = steps[i];
      cmd_ptr[i] = &hs.command;
      hunter_cmds.push_back(hs.command);
      std::int64_t due;
      for (const Topology::Edge* e : topo.out_edges(vs[i].id))
        if (topo.arrives(*e, k, due)) {
          // The receiver's vehicle index: ids are mapped, never indexes (id_index.h).
          const auto r = static_cast<std::size_t>(w.index_of(e->to));
          inbox[r].post(due, hs.shared);
          if (contract) cinbox[r].emplace_back(due, hs.contract);
        }
      dec.receive(hs.shared);
    }
    const WheelCommand target_cmd = target.step(obs[0]);  // lives to step 4 of this tick
    cmd_ptr[0] = &target_cmd;

    // Metrics and the trajectory of tick k (the stage that steered it: output k-1). They
    // read only the world, the commands and output k-1, so they come before step 3.
    tracker.add_commands(hunter_cmds, static_cast<int>(steering.stage));
    tracker.add_disagreement(world::consensus_disagreement(w, topo, steering, s));
    if (csv)
      for (std::size_t i = 0; i < nv; ++i)
        csv->row(k, static_cast<double>(k) * s.dt_s, vs[i].id, vs[i].pose, cmd_ptr[i],
                 i == 0 ? "" : decision::to_string(steering.stage));

    // Step 3: the decision's output of tick k steers tick k+1 (from here on `steering`
    // is output k).
    (void)dec.step(k, topo.live_ids());
    if (opt.decision_csv) {
      const decision::DecisionOutput& o = dec.last();
      std::string row = std::to_string(k) + ",";
      world::append_number(row, static_cast<double>(k) * s.dt_s);
      row += ',';
      row += decision::to_string(o.stage);
      for (double v : o.strength) {
        row += ',';
        world::append_number(row, v);
      }
      row += '\n';
      *opt.decision_csv << row;
    }
    if (opt.on_tick_hash) {
      opt.on_tick_hash(k, TickHasher::of_tick(k, vs, cmd_ptr));
    }

    // Step 4: integrate to tick k+1.
    w.step(cmd_ptr);
  }

  std::vector<int> lost;
  for (int id : topo.ids())
    if (!topo.live(id) || topo.is_cut(id)) lost.push_back(id);
  tracker.finish(w, lost);
  if (csv) csv->flush();
  res.outcome = tracker.outcome();
  res.stats.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace corral::sim
