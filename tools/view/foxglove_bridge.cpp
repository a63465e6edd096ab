// SPDX-License-Identifier: Apache-2.0
// corral view --foxglove (foxglove_bridge.h): DDS samples in, Foxglove channels out.
//   corral/scenario -> (new run) channels: the views of its hunters, /corral/truth,
//   /corral/decision corral/decision -> kept by tick (the decision of k - 1 gives tick k its
//   slots), sent on corral/truth    -> record::truth_view -> ros2::ViewEncoder -> Server::publish,
//   time
#include "corral/view/foxglove_bridge.h"

#include <map>
#include <optional>
#include <vector>

#include "corral.h"
#include "corral/bus/fleet.h"
#include "corral/bus/process.h"
#include "corral/record/mcap_export.h"
#include "corral/ros2/cdr.h"
#include "corral/ros2/msgdefs.h"
#include "corral/ros2/views.h"
#include "corral/scenario/loader.h"
#include "corral/world/world.h"
#include "corralPubSubTypes.h"

namespace corral::view {

using namespace std::chrono;

namespace {

/// The channels and state of the run being served.
struct Run {
  std::string run_id;
  std::unique_ptr<world::World> world;
  std::unique_ptr<ros2::ViewEncoder> enc;
  std::vector<std::uint32_t> view_channels;  // by view topic index
  std::uint32_t truth_channel = 0, decision_channel = 0;
  std::optional<std::uint64_t> start_ns;  // wall time of tick 0
  std::int64_t last_tick = -1;
  std::map<std::int64_t, std::vector<msg::SlotMsg>> slots;  // by decision tick (recent)
};

}  // namespace

struct FoxgloveBridge::Impl {
  FoxgloveBridgeArgs a;
  foxglove::Server server;
  bus::Participant p;
  std::unique_ptr<bus::Reader<msg::ScenarioMsg>> scen_r;
  std::unique_ptr<bus::Reader<msg::TruthMsg>> truth_r;
  std::unique_ptr<bus::Reader<msg::DecisionMsg>> dec_r;
  Run run;
  std::vector<ros2::ViewMessage> out;
  std::vector<std::uint8_t> cdr;

  static bus::BusOptions named(bus::BusOptions b) {
    b.name = "corral view foxglove";
    b.observer = true;  // it takes no domain lock (domain_lock.h)
    return b;
  }
  explicit Impl(const FoxgloveBridgeArgs& args) : a(args), server(args.server), p(named(args.bus)) {
    using namespace msg;
    scen_r = p.reader<ScenarioMsg, ScenarioMsgPubSubType>(bus::kScenarioTopic, {true, 1});
    // Every tick, as a recorder reads them (a viewer that drops one would show a gap).
    truth_r = p.reader<TruthMsg, TruthMsgPubSubType>(bus::kTruthTopic,
                                                     bus::observer_qos(bus::kTickTopicDepth));
    dec_r = p.reader<DecisionMsg, DecisionMsgPubSubType>(bus::kDecisionTopic,
                                                         bus::observer_qos(bus::kTickTopicDepth));
  }

  void start_run(const msg::ScenarioMsg& m);
  void decision(const msg::DecisionMsg& m);
  void truth(const msg::TruthMsg& m);
  void step();
};

void FoxgloveBridge::Impl::start_run(const msg::ScenarioMsg& m) {
  const Scenario s =
      scenario::load_string(m.yaml(), "(scenario from the world: " + m.source_name() + ")");
  for (auto id : run.view_channels) server.remove_channel(id);
  if (run.truth_channel) server.remove_channel(run.truth_channel);
  if (run.decision_channel) server.remove_channel(run.decision_channel);
  run = Run();
  run.run_id = m.run_id();
  run.world = std::make_unique<world::World>(s);
  run.enc = std::make_unique<ros2::ViewEncoder>(ros2::view_params(s));
  for (const auto& t : run.enc->topics()) {
    const bool latched = t.spec.qos.durability == ros2::Durability::transient_local;
    run.view_channels.push_back(
        server.add_channel({t.spec.name, "cdr", t.spec.type, ros2::ros2msg_definition(t.spec.type),
                            "ros2msg", latched ? std::size_t{1} : a.history}));
  }
  const std::string& idl = record::corral_idl_text();
  run.truth_channel = server.add_channel(
      {"/corral/truth", "cdr", msg::TruthMsgPubSubType().getName(), idl, "omgidl", a.history});
  run.decision_channel =
      server.add_channel({"/corral/decision", "cdr", msg::DecisionMsgPubSubType().getName(), idl,
                          "omgidl", a.history});
}

void FoxgloveBridge::Impl::decision(const msg::DecisionMsg& m) {
  if (!run.enc) return;
  run.slots[m.tick_k()] = m.slots();
  while (run.slots.size() > 64) run.slots.erase(run.slots.begin());
  if (!run.start_ns) return;  // stamped like its tick: needs the run's start
  ros2::to_cdr<msg::DecisionMsgPubSubType>(m, cdr);
  const std::uint64_t at = *run.start_ns + static_cast<std::uint64_t>(ros2::sim_time_ns(
                                               m.tick_k(), run.enc->params().dt_ns));
  server.publish(run.decision_channel, at, cdr);
}

void FoxgloveBridge::Impl::truth(const msg::TruthMsg& m) {
  if (!run.enc || m.tick_k() <= run.last_tick) return;
  run.last_tick = m.tick_k();
  const std::int64_t dt_ns = run.enc->params().dt_ns;
  if (!run.start_ns)
    run.start_ns =
        static_cast<std::uint64_t>(m.sent_wall_ns() - ros2::sim_time_ns(m.tick_k(), dt_ns));
  // The slots of the decision that steers this tick (of k - 1), else the newest before it.
  static const std::vector<msg::SlotMsg> none;
  auto it = run.slots.lower_bound(m.tick_k());
  const std::vector<msg::SlotMsg>& slots = it == run.slots.begin() ? none : std::prev(it)->second;
  run.enc->encode(record::truth_view(m, slots, *run.world), out);
  const std::uint64_t at =
      *run.start_ns + static_cast<std::uint64_t>(ros2::sim_time_ns(m.tick_k(), dt_ns));
  for (const auto& v : out) server.publish(run.view_channels[v.topic], at, v.cdr);
  ros2::to_cdr<msg::TruthMsgPubSubType>(m, cdr);
  server.publish(run.truth_channel, at, cdr);
  server.broadcast_time(at);
}

void FoxgloveBridge::Impl::step() {
  std::vector<msg::ScenarioMsg> sc;
  std::vector<msg::DecisionMsg> dc;
  std::vector<msg::TruthMsg> tr;
  p.signal().wait_until(steady_clock::now() + milliseconds(10), [&] { return a.stop->load(); });
  scen_r->drain(sc);
  for (const auto& m : sc) {
    if (run.enc && m.run_id() == run.run_id) continue;
    try {
      start_run(m);
      bus::log_line("view", "foxglove: serving run " + m.run_id());
    } catch (const std::exception& e) {
      bus::log_line("view",
                    std::string("foxglove: ignoring a scenario that does not load: ") + e.what());
    }
  }
  dec_r->drain(dc);
  for (const auto& m : dc) decision(m);
  truth_r->drain(tr);
  for (const auto& m : tr) truth(m);
}

FoxgloveBridge::FoxgloveBridge(const FoxgloveBridgeArgs& a) : impl_(std::make_unique<Impl>(a)) {}
FoxgloveBridge::~FoxgloveBridge() = default;
int FoxgloveBridge::port() const {
  return impl_->server.port();
}

void FoxgloveBridge::run() {
  bus::CloseGuard guard{impl_->p};
  while (!impl_->a.stop->load()) impl_->step();
}

}  // namespace corral::view
