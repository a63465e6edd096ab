// SPDX-License-Identifier: Apache-2.0
// Live MCAP recording (mcap_record.h): LiveMcap orders the samples as the export does;
// run_record_mcap is `corral record --format mcap`, an MCAP file and nothing else.
#include "corral/record/mcap_record.h"

#include <sys/resource.h>
#include <unistd.h>

#include <cinttypes>
#include <cstdio>
#include <filesystem>
#include <utility>

#include "corral/bus/fleet.h"
#include "corral/bus/process.h"
#include "corral/bus/session.h"
#include "corral/scenario/loader.h"
#include "corralPubSubTypes.h"

namespace corral::record {

using namespace std::chrono;
using namespace corral::msg;
namespace fs = std::filesystem;

LiveMcap::LiveMcap(std::string path, Scenario s, std::uint64_t fallback_start_ns)
    : path_(std::move(path)), s_(std::move(s)), fallback_start_ns_(fallback_start_ns) {}

void LiveMcap::truth(const TruthMsg& m) {
  if (last_ && m.tick_k() <= *last_) return;
  truths_.emplace(m.tick_k(), m);
  pump(false);
}

void LiveMcap::decision(const DecisionMsg& m) {
  const std::int64_t k = m.tick_k();
  if (k <= last_decision_) return;
  if (last_ && k == *last_ && !settled_) {  // the decision the written tick waited for
    file_->decision(m);
    slots_ = m.slots();
    last_decision_ = k;
    settled_ = true;
  } else if (last_ && k <= *last_) {
    return;  // its tick is written and settled without it
  } else {
    decisions_.emplace(k, m);
    settled_ = true;  // a later tick's decision: the written tick's never comes
  }
  pump(false);
}

void LiveMcap::write_tick(const TruthMsg& m) {
  if (!file_) {
    const auto sent = static_cast<std::uint64_t>(m.sent_wall_ns());
    file_ = std::make_unique<McapRunFile>(path_, s_, sent > 0 ? sent : fallback_start_ns_);
  }
  file_->tick(m, slots_);
  ++ticks_;
}

void LiveMcap::pump(bool closing) {
  while (!truths_.empty() && (settled_ || closing)) {
    auto t = truths_.begin();
    const std::int64_t k = t->first;
    write_tick(t->second);
    truths_.erase(t);
    last_ = k;
    slots_.clear();
    settled_ = false;
    // Decisions of ticks before k have no truth tick of their own: never written.
    decisions_.erase(decisions_.begin(), decisions_.lower_bound(k));
    auto d = decisions_.find(k);
    if (d != decisions_.end()) {
      file_->decision(d->second);
      slots_ = d->second.slots();
      last_decision_ = k;
      settled_ = true;
      decisions_.erase(d);
    } else if (!decisions_.empty()) {
      settled_ = true;  // a later decision is in: tick k's never comes
    }
  }
}

McapExportResult LiveMcap::close() {
  pump(true);
  if (!file_) file_ = std::make_unique<McapRunFile>(path_, s_, fallback_start_ns_);
  return file_->close();
}

std::string cpu_time_text() {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  const double s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
                   static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec) * 1e-6;
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f s CPU", s);
  return buf;
}

namespace {

/// What run_record_mcap reads: the scenario, the ticks' truth and decision, and what tells
/// it the run is over (the finish on control, the result on report).
struct McapReaders {
  std::unique_ptr<bus::Reader<ScenarioMsg>> scenario;
  std::unique_ptr<bus::Reader<TruthMsg>> truth;
  std::unique_ptr<bus::Reader<DecisionMsg>> decision;
  std::unique_ptr<bus::Reader<ControlMsg>> control;
  std::unique_ptr<bus::Reader<ReportMsg>> report;

  explicit McapReaders(bus::Participant& p)
      : scenario(p.reader<ScenarioMsg, ScenarioMsgPubSubType>(bus::kScenarioTopic, {true, 1})),
        truth(p.reader<TruthMsg, TruthMsgPubSubType>(bus::kTruthTopic,
                                                     bus::observer_qos(bus::kTickTopicDepth))),
        decision(p.reader<DecisionMsg, DecisionMsgPubSubType>(
            bus::kDecisionTopic, bus::observer_qos(bus::kTickTopicDepth))),
        control(p.reader<ControlMsg, ControlMsgPubSubType>(bus::kControlTopic, {true, 1})),
        report(p.reader<ReportMsg, ReportMsgPubSubType>(bus::kReportTopic, {true, 256})) {}
};

/// The world's scenario, waited for up to a.startup_timeout; nullopt on a signal.
std::optional<ScenarioMsg> await_scenario(bus::Session& ses, McapReaders& r, const RecordArgs& a) {
  std::vector<ScenarioMsg> scen;
  const auto deadline = steady_clock::now() + a.startup_timeout;
  while (scen.empty()) {
    ses.signal().wait_until(std::min(deadline, steady_clock::now() + milliseconds(200)),
                            [&] { return !r.scenario->empty() || a.stop->load(); });
    r.scenario->drain(scen);
    if (a.stop->load()) return std::nullopt;
    if (scen.empty() && steady_clock::now() >= deadline)
      throw bus::BusError("no world on domain " + std::to_string(a.bus.domain) +
                          ": no scenario within " + std::to_string(a.startup_timeout.count()) +
                          " s");
  }
  return scen.back();
}

/// Where the run stands, from what was drained.
struct McapProgress {
  std::int64_t last_tick = -1;
  long long samples = 0;
  bool finished = false, have_result = false, have_last_truth = false;
  steady_clock::time_point finish_at{};
};

/// Drains every reader into `live`; true when anything came.
bool drain_into(McapReaders& r, LiveMcap& live, McapProgress& pr) {
  std::vector<TruthMsg> truth;
  std::vector<DecisionMsg> dec;
  std::vector<ControlMsg> ctl;
  std::vector<ReportMsg> rep;
  r.truth->drain(truth);
  r.decision->drain(dec);
  r.control->drain(ctl);
  r.report->drain(rep);
  for (const auto& m : truth) {
    live.truth(m);
    pr.last_tick = std::max<std::int64_t>(pr.last_tick, m.tick_k());
    pr.have_last_truth = pr.have_last_truth || m.last();
  }
  for (const auto& m : dec) live.decision(m);
  if (!ctl.empty() && !pr.finished) {
    pr.finished = true;
    pr.finish_at = steady_clock::now();
  }
  for (const auto& m : rep) pr.have_result = pr.have_result || m.role() == "result";
  const std::size_t n = truth.size() + dec.size() + ctl.size() + rep.size();
  pr.samples += static_cast<long long>(n);
  return n > 0;
}

/// Drains every commit period until the run is over (as run_record: the result and the
/// last truth in and nothing new for 0.5 s, at most 8 s after the finish) or a signal.
int record_loop(bus::Session& ses, McapReaders& r, LiveMcap& live, const RecordArgs& a,
                double dt_s) {
  McapProgress pr;
  auto last_new = steady_clock::now();
  for (;;) {
    ses.signal().wait_until(steady_clock::now() + a.commit_period, [&] { return a.stop->load(); });
    if (drain_into(r, live, pr)) last_new = steady_clock::now();
    if (a.progress) {
      std::fprintf(stderr, "\rrecording: tick %" PRId64 " (t = %.2f s), %lld samples   ",
                   pr.last_tick,
                   static_cast<double>(std::max<std::int64_t>(pr.last_tick, 0)) * dt_s, pr.samples);
      std::fflush(stderr);
    }
    if (a.stop->load()) break;
    const auto now = steady_clock::now();
    if (pr.finished &&
        ((pr.have_result && pr.have_last_truth && now - last_new > milliseconds(500)) ||
         now - pr.finish_at > seconds(8)))
      break;
  }
  drain_into(r, live, pr);
  if (a.progress) std::fprintf(stderr, "\n");
  if (!pr.have_result && !a.stop->load())
    bus::log_line("recorder", "the world's result did not arrive; recording incomplete");
  return a.stop->load() ? bus::kExitSignal : bus::kExitOk;
}

}  // namespace

int run_record_mcap(const RecordArgs& a) {
  const std::string who = "recorder";
  if (fs::exists(a.mcap))
    throw bus::BusError(a.mcap + ": already exists (choose another --out)", true);
  const fs::path parent = fs::path(a.mcap).parent_path();
  if (!parent.empty() && !fs::is_directory(parent))
    throw bus::BusError(a.mcap + ": folder " + parent.string() + " does not exist", true);
  bus::Session ses(a.bus, "recorder", -1);
  bus::Participant& p = ses.participant();
  if (a.nice > 0) {  // this thread only, as run_record (recorder.cpp says why)
    const auto self = static_cast<id_t>(::gettid());
    ::setpriority(PRIO_PROCESS, self, std::min(19, ::getpriority(PRIO_PROCESS, self) + a.nice));
  }
  McapReaders r(p);
  bus::CloseGuard guard{p};
  bus::log_line(who, "waiting for a world on domain " + std::to_string(a.bus.domain));
  const auto sm = await_scenario(ses, r, a);
  if (!sm) return bus::kExitSignal;  // nothing written yet
  const Scenario s =
      scenario::load_string(sm->yaml(), "(scenario from the world: " + sm->source_name() + ")");
  LiveMcap live(a.mcap, s, static_cast<std::uint64_t>(bus::wall_ns()));
  if (!ses.signal().wait_until(steady_clock::now() + seconds(10), [&] {
        return (r.truth->matched() >= 1 && r.decision->matched() >= 1) || a.stop->load();
      }))
    bus::log_line(who,
                  "the truth or the decision is not matched after 10 s; recording what arrives");
  ses.status(bus::kReady);
  bus::log_line(who, "recording '" + s.name + "' (" + std::to_string(s.hunter_ids().size()) +
                         " hunters) to " + a.mcap);
  const int rc = record_loop(ses, r, live, a, s.dt_s);
  const McapExportResult res = live.close();
  bus::mark_run_over(who, rc);
  bus::log_line(who, "recorded " + std::to_string(res.ticks) + " ticks, " +
                         std::to_string(res.messages) + " messages, " + std::to_string(res.bytes) +
                         " bytes, " + cpu_time_text() + ": " + a.mcap);
  ses.status(bus::kFinished);
  return rc;
}

}  // namespace corral::record
