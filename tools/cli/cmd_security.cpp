// SPDX-License-Identifier: Apache-2.0
// corral security init DIR | check DIR | intrude: the DDS Security key store (two CAs, a
// certificate, key and permissions document per process, a governance document, all
// made and signed with the `openssl` command) and a hostile participant for the tests.
// docs/SECURITY.md explains the threat model and how to rotate what is made here.
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <nlohmann/json.hpp>
#include <thread>

#include "common.h"
#include "corral.h"
#include "corral/bus/bus.h"
#include "corral/bus/fleet.h"
#include "corral/bus/security.h"
#include "corralPubSubTypes.h"

namespace corral::cli {

namespace fs = std::filesystem;
namespace sec = bus::sec;
using nlohmann::json;

namespace {

/// Domains every corral document covers (the launcher picks 1..232; `--domain` 0..232).
constexpr int kMaxDomain = 232;

/// One identity and the topics its permissions grant (topic names of bus.h; a DDS
/// permissions <topic> is an fnmatch pattern, so corral/obs/* is every observation topic).
struct Identity {
  std::string name;
  std::vector<std::string> publish, subscribe;
};

std::vector<Identity> identities(const Scenario& s) {
  std::vector<Identity> v;
  // Only the world writes observations, the settings, the clock and the outcome (finish).
  v.push_back(
      {"world",
       {"corral/obs/*", "corral/scenario", "corral/control", "corral/clock", "corral/fleet",
        "corral/truth", "corral/status", "corral/report"},
       {"corral/cmd/*", "corral/decision", "corral/status", "corral/report", "corral/inject"}});
  // Only the decision writes stages and slots.
  v.push_back(
      {"decision",
       {"corral/decision", "corral/status", "corral/report"},
       {"corral/state/*", "corral/clock", "corral/fleet", "corral/scenario", "corral/control"}});
  v.push_back({"target",
               {"corral/cmd/0", "corral/status", "corral/report"},
               {"corral/obs/0", "corral/scenario", "corral/control"}});
  // The operator's `corral inject` (run-time topology events, which the world applies).
  v.push_back({"inject",
               {"corral/inject", "corral/status", "corral/report"},
               {"corral/scenario", "corral/control"}});
  // `corral record` and `corral view` (and `launch --record`'s recorder): they read every
  // topic of a run and write only their status (the world waits for a recorder's ready).
  v.push_back({"observer",
               {"corral/status"},
               {"corral/scenario", "corral/control", "corral/status", "corral/report",
                "corral/truth", "corral/decision", "corral/clock", "corral/fleet", "corral/obs/*",
                "corral/cmd/*", "corral/state/*", "corral/contract/*"}});
  // Hunter k writes only its own command and state.
  for (int id : s.hunter_ids()) {
    const std::string k = std::to_string(id);
    // (corral/contract/k: the contract-net strategy's bids and awards, per sender.)
    v.push_back({"vehicle-" + k,
                 {"corral/cmd/" + k, "corral/state/" + k, "corral/contract/" + k, "corral/status",
                  "corral/report"},
                 {"corral/obs/" + k, "corral/state/*", "corral/contract/*", "corral/decision",
                  "corral/fleet", "corral/scenario", "corral/control"}});
  }
  return v;
}

/// The identities of tools rather than of the run's processes (checked when used).
bool is_tool_identity(const std::string& name) {
  return name == "inject" || name == "observer";
}

std::string xml_escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else
      o += c;
  }
  return o;
}

std::string iso_utc(std::time_t t) {
  char b[32];
  std::strftime(b, sizeof b, "%Y-%m-%dT%H:%M:%S", std::gmtime(&t));
  return b;
}

std::string governance_xml() {
  return R"(<?xml version="1.0" encoding="utf-8"?>
<!-- corral governance (docs/SECURITY.md): every participant authenticated, joins only
     with a signed permissions document, discovery and liveliness encrypted, every
     topic's data encrypted and its submessages signed. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
    <domain_access_rules>
        <domain_rule>
            <domains>
                <id_range>
                    <min>0</min>
                    <max>)" +
         std::to_string(kMaxDomain) + R"(</max>
                </id_range>
            </domains>
            <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
            <enable_join_access_control>true</enable_join_access_control>
            <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
            <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
            <rtps_protection_kind>NONE</rtps_protection_kind>
            <topic_access_rules>
                <topic_rule>
                    <topic_expression>*</topic_expression>
                    <enable_discovery_protection>true</enable_discovery_protection>
                    <enable_liveliness_protection>true</enable_liveliness_protection>
                    <enable_read_access_control>true</enable_read_access_control>
                    <enable_write_access_control>true</enable_write_access_control>
                    <metadata_protection_kind>SIGN</metadata_protection_kind>
                    <data_protection_kind>ENCRYPT</data_protection_kind>
                </topic_rule>
            </topic_access_rules>
        </domain_rule>
    </domain_access_rules>
</dds>
)";
}

std::string permissions_xml(const Identity& id, std::time_t from, std::time_t until) {
  auto topics = [](const std::vector<std::string>& t) {
    std::string o;
    for (const auto& x : t) o += "                        <topic>" + xml_escape(x) + "</topic>\n";
    return o;
  };
  return R"(<?xml version="1.0" encoding="utf-8"?>
<!-- corral permissions of )" +
         id.name + R"( (docs/SECURITY.md): what is not allowed is denied. -->
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance"
    xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
    <permissions>
        <grant name="corral-)" +
         id.name + R"(">
            <subject_name>)" +
         xml_escape(sec::subject_rfc2253(id.name)) + R"(</subject_name>
            <validity>
                <not_before>)" +
         iso_utc(from) + R"(</not_before>
                <not_after>)" +
         iso_utc(until) + R"(</not_after>
            </validity>
            <allow_rule>
                <domains>
                    <id_range>
                        <min>0</min>
                        <max>)" +
         std::to_string(kMaxDomain) + R"(</max>
                    </id_range>
                </domains>
                <publish>
                    <topics>
)" + topics(id.publish) +
         R"(                    </topics>
                </publish>
                <subscribe>
                    <topics>
)" + topics(id.subscribe) +
         R"(                    </topics>
                </subscribe>
            </allow_rule>
            <default>DENY</default>
        </grant>
    </permissions>
</dds>
)";
}

/// Runs `openssl ARGS...` (no shell); its output is returned, a failure throws.
std::string openssl(const std::vector<std::string>& args) {
  int fd[2];
  if (::pipe2(fd, O_CLOEXEC) != 0) throw std::runtime_error("pipe failed");
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("fork failed");
  if (pid == 0) {
    ::dup2(fd[1], 1);
    ::dup2(fd[1], 2);
    std::vector<char*> av;
    std::string exe = "openssl";
    av.push_back(exe.data());
    for (const auto& a : args) av.push_back(const_cast<char*>(a.c_str()));
    av.push_back(nullptr);
    ::execvp("openssl", av.data());
    ::_exit(127);
  }
  ::close(fd[1]);
  std::string out;
  char buf[4096];
  for (ssize_t n; (n = ::read(fd[0], buf, sizeof buf)) > 0;)
    out.append(buf, static_cast<std::size_t>(n));
  ::close(fd[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status) && WEXITSTATUS(status) == 127)
    throw std::runtime_error("the `openssl` command is not installed (Debian package openssl)");
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    std::string cmd = "openssl";
    for (const auto& a : args) cmd += " " + a;
    throw std::runtime_error(cmd + " failed:\n" + out);
  }
  return out;
}

void write_text(const fs::path& p, const std::string& text) {
  std::ofstream f(p, std::ios::binary | std::ios::trunc);
  f << text;
  if (!f) throw std::runtime_error("cannot write " + p.string());
}

void ec_key(const fs::path& p) {
  openssl(
      {"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:P-256", "-out", p.string()});
  fs::permissions(p, fs::perms::owner_read | fs::perms::owner_write);
}

/// A self-signed CA. `signs_documents`: the permissions CA also signs S/MIME documents,
/// which OpenSSL's S/MIME purpose check wants as digitalSignature in its key usage.
void make_ca(const fs::path& key, const fs::path& cert, const std::string& cn, int days,
             bool signs_documents) {
  ec_key(key);
  openssl({"req", "-x509", "-new", "-key", key.string(), "-sha256", "-days", std::to_string(days),
           "-subj", "/O=corral/CN=" + cn, "-addext", "basicConstraints=critical,CA:TRUE", "-addext",
           std::string("keyUsage=critical,keyCertSign,cRLSign") +
               (signs_documents ? ",digitalSignature" : ""),
           "-out", cert.string()});
}

void smime_sign(const fs::path& in, const fs::path& out, const fs::path& ca_cert,
                const fs::path& ca_key) {
  openssl({"smime", "-sign", "-text", "-in", in.string(), "-out", out.string(), "-signer",
           ca_cert.string(), "-inkey", ca_key.string()});
}

struct InitArgs {
  std::string dir;
  std::string scenario;
  int days = 365;
  bool force = false;
};

/// DIR as a folder name: normalised, without the trailing separator of `keys/` (whose
/// file name would be empty, so that its sibling folders would land inside it).
fs::path store_path(const std::string& arg) {
  fs::path dir = fs::path(arg).lexically_normal();
  while (dir.has_relative_path() && dir.filename().empty()) dir = dir.parent_path();
  if (dir.empty() || dir == "." || dir == ".." || dir.filename() == ".." || dir == dir.root_path())
    throw BadInput(arg + ": not a folder name for a key store (give e.g. keys/)");
  return dir;
}

/// Each role's key, certificate (signed by the identity CA) and signed permissions.
void issue_identities(const fs::path& tmp, const std::vector<Identity>& ids, int days,
                      std::time_t now, std::time_t from, std::time_t until) {
  long serial = static_cast<long>(now % 100000000) * 1000;
  for (const auto& id : ids) {
    const fs::path d = tmp / id.name;
    fs::create_directories(d);
    ec_key(d / "key.pem");
    openssl({"req", "-new", "-key", (d / "key.pem").string(), "-subj",
             sec::subject_openssl(id.name), "-out", (d / "cert.csr").string()});
    openssl({"x509", "-req", "-in", (d / "cert.csr").string(), "-CA",
             (tmp / "identity_ca.pem").string(), "-CAkey",
             (tmp / "ca" / "identity_ca.key").string(), "-set_serial", std::to_string(++serial),
             "-days", std::to_string(days), "-sha256", "-out", (d / "cert.pem").string()});
    fs::remove(d / "cert.csr");
    write_text(d / "permissions.xml", permissions_xml(id, from, until));
    smime_sign(d / "permissions.xml", d / "permissions.p7s", tmp / "permissions_ca.pem",
               tmp / "ca" / "permissions_ca.key");
  }
}

const char* const kStoreReadme =
    "corral DDS Security key store (corral security init; docs/SECURITY.md)\n"
    "identity_ca.pem       identity CA certificate (trust anchor of every participant's "
    "certificate)\n"
    "permissions_ca.pem    permissions CA certificate (signs governance and permissions)\n"
    "governance.xml/.p7s   domain governance, and its S/MIME-signed form (the one used)\n"
    "NAME/cert.pem         NAME's identity certificate (subject CN=corral-NAME,O=corral)\n"
    "NAME/key.pem          NAME's private key: copy it only to the host that runs NAME\n"
    "NAME/permissions.*    NAME's permissions, and the signed form (the one used)\n"
    "ca/*.key              the two CA private keys: keep them offline, off every vehicle\n";

void print_store(const fs::path& dir, const Scenario& s, int days,
                 const std::vector<Identity>& ids) {
  std::printf("corral security init: key store %s (scenario '%s', valid %d days)\n", dir.c_str(),
              s.name.c_str(), days);
  std::printf("  identity CA      identity_ca.pem     (key ca/identity_ca.key)\n");
  std::printf("  permissions CA   permissions_ca.pem  (key ca/permissions_ca.key)\n");
  std::printf(
      "  governance       governance.p7s      (authentication required, unauthenticated refused,\n"
      "                                        discovery and liveliness encrypted, data "
      "encrypted)\n");
  for (const auto& id : ids) {
    std::string pub;
    for (const auto& t : id.publish) pub += (pub.empty() ? "" : " ") + t;
    std::printf("  %-16s %s/{cert,key,permissions.p7s}  %s  publishes: %s\n", id.name.c_str(),
                id.name.c_str(), sec::subject_rfc2253(id.name).c_str(), pub.c_str());
  }
  std::printf("Use: corral launch --security %s   (or --security %s on each process)\n",
              dir.c_str(), dir.c_str());
  std::printf("Move ca/ off the machines that run corral; docs/SECURITY.md says how to rotate.\n");
}

int init(const InitArgs& a) {
  const Scenario s = load_scenario(a.scenario, {});
  const fs::path dir = store_path(a.dir);
  std::error_code ec;
  if (fs::exists(dir, ec)) {
    if (!fs::is_directory(dir, ec)) throw BadInput(a.dir + ": exists and is not a directory");
    if (!fs::is_empty(dir, ec) && !a.force)
      throw BadInput(a.dir +
                     ": not empty; refusing to overwrite a key store (use --force to replace it)");
  }
  // Everything is made in a sibling folder and moved in place at the end: an error (or
  // Ctrl-C) leaves no half-made key store.
  const fs::path parent = fs::absolute(dir).parent_path();
  fs::create_directories(parent);
  const fs::path tmp = parent / (dir.filename().string() + ".tmp-" + std::to_string(::getpid()));
  struct Cleanup {
    fs::path p;
    ~Cleanup() {
      std::error_code e;
      if (!p.empty()) fs::remove_all(p, e);
    }
  } cleanup{tmp};
  fs::remove_all(tmp, ec);
  fs::create_directories(tmp / "ca");
  fs::permissions(tmp / "ca", fs::perms::owner_all);

  const std::time_t now = std::time(nullptr);
  const std::time_t from = now - 3600;  // an hour of slack for clocks a little behind
  const std::time_t until = now + static_cast<std::time_t>(a.days) * 86400;
  make_ca(tmp / "ca" / "identity_ca.key", tmp / "identity_ca.pem", "corral identity CA", a.days,
          false);
  make_ca(tmp / "ca" / "permissions_ca.key", tmp / "permissions_ca.pem", "corral permissions CA",
          a.days, true);
  write_text(tmp / "governance.xml", governance_xml());
  smime_sign(tmp / "governance.xml", tmp / "governance.p7s", tmp / "permissions_ca.pem",
             tmp / "ca" / "permissions_ca.key");

  const auto ids = identities(s);
  issue_identities(tmp, ids, a.days, now, from, until);
  // What corral's processes will check, checked now.
  for (const auto& id : ids) sec::precheck(sec::files_for(tmp.string(), id.name));
  write_text(tmp / "README.txt", kStoreReadme);

  if (fs::exists(dir, ec)) {
    const fs::path old = parent / (dir.filename().string() + ".old-" + std::to_string(::getpid()));
    fs::rename(dir, old);
    fs::rename(tmp, dir);
    fs::remove_all(old, ec);
  } else {
    fs::rename(tmp, dir);
  }
  cleanup.p.clear();

  print_store(dir, s, a.days, ids);
  return kOk;
}

/// A hostile or misconfigured participant (the tests' intruder): tries to write another
/// vehicle's command and state, to impersonate the world, and to read observations.
struct IntrudeArgs {
  int domain = 0;
  std::string security;
  std::string identity = "vehicle-1";
  int target = 2;
  double seconds = 10;
};

/// What the intruder's endpoints matched at most, and how many samples each writer wrote.
struct Matched {
  int cmd = 0, state = 0, obs = 0, obs_read = 0;
  long written = 0;
};

/// The intruder's loop: plausible samples (not garbage), what a compromised peer would
/// send to steer, every 20 ms for a.seconds or until Ctrl-C.
template <class CmdW, class StateW, class ObsW, class ObsR>
Matched write_as_peer(const IntrudeArgs& a, CmdW& cmd_w, StateW& state_w, ObsW& obs_w,
                      ObsR& obs_r) {
  using namespace msg;
  Matched m;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(a.seconds);
  for (std::int64_t k = 0; !g_stop.load() && std::chrono::steady_clock::now() < until; ++k) {
    WheelCommandMsg c;
    c.tick_k(k);
    c.vid(a.target);
    c.v_r(0.5);
    c.v_l(-0.5);
    SharedStateMsg st;
    st.tick_k(k);
    st.vid(a.target);
    ObservationMsg ob;
    ob.tick_k(k);
    ob.vid(0);
    if (cmd_w) cmd_w->write(c), m.cmd = std::max(m.cmd, cmd_w->matched());
    if (state_w) state_w->write(st), m.state = std::max(m.state, state_w->matched());
    if (obs_w) obs_w->write(ob), m.obs = std::max(m.obs, obs_w->matched());
    if (obs_r) m.obs_read = std::max(m.obs_read, obs_r->matched());
    ++m.written;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return m;
}

int intrude(const IntrudeArgs& a) {
  install_signal_handlers();
  bus::BusOptions o;
  o.domain = a.domain;
  o.name = "corral intruder";
  o.security = a.security;
  o.security_identity = a.identity;
  json out = {{"identity", a.security.empty() ? "(none: no security)" : a.identity}};
  std::unique_ptr<bus::Participant> p;
  try {
    p = std::make_unique<bus::Participant>(o);
  } catch (const bus::BusError& e) {
    out["participant"] = std::string("refused: ") + e.what();
    std::printf("%s\n", out.dump().c_str());
    return kOk;
  }
  sec::Prefix pr;
  std::copy(p->raw()->guid().guidPrefix.value, p->raw()->guid().guidPrefix.value + 12, pr.begin());
  out["participant"] = "created";
  out["guid_prefix"] = sec::to_string(pr);
  using namespace msg;
  auto try_writer = [&](auto make, const std::string& topic) {
    try {
      return make(topic);
    } catch (const bus::BusError&) {
      out["writers"][topic] = {{"created", false}};
      return decltype(make(topic)){};
    }
  };
  // It writes the target vehicle's (id 0) observation, as if it were the world, and reads
  // --target's: two topics, so that it never matches its own writer.
  const std::string cmd_t = bus::cmd_topic(a.target), state_t = bus::state_topic(a.target),
                    obs_t = bus::obs_topic(0), obs_read_t = bus::obs_topic(a.target);
  auto cmd_w = try_writer(
      [&](const std::string& t) {
        return p->writer<WheelCommandMsg, WheelCommandMsgPubSubType>(t);
      },
      cmd_t);
  auto state_w = try_writer(
      [&](const std::string& t) { return p->writer<SharedStateMsg, SharedStateMsgPubSubType>(t); },
      state_t);
  auto obs_w = try_writer(
      [&](const std::string& t) { return p->writer<ObservationMsg, ObservationMsgPubSubType>(t); },
      obs_t);
  std::unique_ptr<bus::Reader<ObservationMsg>> obs_r;
  try {
    obs_r = p->reader<ObservationMsg, ObservationMsgPubSubType>(obs_read_t, bus::observer_qos(64));
  } catch (const bus::BusError&) {
    out["readers"][obs_read_t] = {{"created", false}};
  }
  std::fprintf(
      stderr, "corral intruder %s: participant %s on domain %d, writing %s, %s, %s, reading %s\n",
      out["identity"].get<std::string>().c_str(), out["guid_prefix"].get<std::string>().c_str(),
      a.domain, cmd_t.c_str(), state_t.c_str(), obs_t.c_str(), obs_read_t.c_str());
  std::fflush(stderr);
  const Matched m = write_as_peer(a, cmd_w, state_w, obs_w, obs_r);
  const long written = m.written;
  const int cmd_m = m.cmd, state_m = m.state, obs_m = m.obs, obs_rm = m.obs_read;
  auto wj = [&](auto& w, int m) {
    return json{{"created", true}, {"matched_max", m}, {"written", written}};
  };
  if (cmd_w) out["writers"][cmd_t] = wj(cmd_w, cmd_m);
  if (state_w) out["writers"][state_t] = wj(state_w, state_m);
  if (obs_w) out["writers"][obs_t] = wj(obs_w, obs_m);
  if (obs_r)
    out["readers"][obs_read_t] = {
        {"created", true}, {"matched_max", obs_rm}, {"received", obs_r->received()}};
  out["authenticated"] = p->monitor().authorized();
  out["refused"] = p->monitor().unauthorized();
  { bus::CloseGuard g{*p}; }
  std::printf("%s\n", out.dump().c_str());
  std::fflush(stdout);
  return kOk;
}

}  // namespace

void check_key_store(const std::string& dir, const Scenario& s,
                     const std::vector<std::string>& tools) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec))
    throw BadInput("--security " + dir +
                   ": no such key store (make one with `corral security init " + dir + "`)");
  try {
    for (const auto& id : identities(s))
      if (!is_tool_identity(id.name) ||
          std::find(tools.begin(), tools.end(), id.name) != tools.end())
        sec::precheck(sec::files_for(dir, id.name));
  } catch (const bus::BusError& e) {
    throw BadInput(std::string("--security ") + dir + ": " + e.what());
  }
}

void add_security(CLI::App& app) {
  auto* top = app.add_subcommand(
      "security",
      "DDS Security for corral's processes (docs/SECURITY.md): `init` makes a key store,\n"
      "`check` verifies one; every process takes --security DIR.");
  top->require_subcommand(1);
  {
    auto a = std::make_shared<InitArgs>();
    auto* cmd = top->add_subcommand(
        "init",
        "Make a DDS Security key store in DIR with `openssl`: an identity CA and a permissions\n"
        "CA (ECDSA P-256), a certificate and private key per process (world, decision, target,\n"
        "each hunter of the scenario), a governance document (authentication required,\n"
        "unauthenticated participants refused, discovery, liveliness and data encrypted) and a\n"
        "permissions document per process (only the world writes observations, the settings,\n"
        "the clock and the outcome; hunter k writes only corral/cmd/k and corral/state/k; only\n"
        "the decision writes stages and slots), all S/MIME-signed by the permissions CA.\n"
        "Refuses a non-empty DIR unless --force. Exit 0 made, 2 bad arguments, 3 openssl failed.");
    cmd->add_option("DIR", a->dir, "the key store folder to make")->required();
    cmd->add_option("--scenario", a->scenario,
                    "scenario whose hunters get identities (default: the compiled-in paper-5.2)");
    cmd->add_option("--days", a->days,
                    "validity of certificates and permissions, days (default 365)")
        ->check(CLI::Range(1, 36500));
    cmd->add_flag("--force", a->force, "replace an existing key store in DIR");
    cmd->callback([a] {
      try {
        g_exit = init(*a);
      } catch (const BadInput&) {
        throw;
      } catch (const scenario::ScenarioError&) {
        throw;
      } catch (const std::exception& e) {
        std::cerr << "corral security init: " << e.what() << "\n";
        g_exit = kFault;
      }
    });
  }
  {
    auto dir = std::make_shared<std::string>();
    auto scen = std::make_shared<std::string>();
    auto* cmd = top->add_subcommand(
        "check",
        "Verify a key store as the processes will: every identity of the scenario has a\n"
        "certificate signed by the identity CA, its key, and permissions for its subject; the\n"
        "governance and permissions verify against the permissions CA. Exit 0 good, 2 not.");
    cmd->add_option("DIR", *dir, "the key store")->required();
    cmd->add_option("--scenario", *scen, "scenario (default: the compiled-in paper-5.2)");
    cmd->callback([=] {
      const Scenario s = load_scenario(*scen, {});
      check_key_store(*dir, s, {"inject", "observer"});
      std::printf("corral security check: %s: %zu identities verified\n", dir->c_str(),
                  identities(s).size());
      g_exit = kOk;
    });
  }
  {
    auto a = std::make_shared<IntrudeArgs>();
    // The tests' hostile participant: not a user's command, so not in the help.
    auto* cmd = top->add_subcommand(
        "intrude",
        "For tests: a hostile participant on --domain that writes vehicle --target's command\n"
        "and state (as if it were that vehicle) and the target vehicle's observation (as if it\n"
        "were the world), and reads --target's observations, for --seconds. Without --security it "
        "has no certificate; with it,\n"
        "it uses --identity's files of that key store. Prints what matched as one JSON line.");
    cmd->add_option("--domain", a->domain, "DDS domain id")->check(CLI::Range(0, 232));
    cmd->add_option("--security", a->security,
                    "key store to take --identity's files from (default: none)");
    cmd->add_option("--identity", a->identity, "identity in the key store (default vehicle-1)");
    cmd->add_option("--target", a->target, "the vehicle whose topics it writes (default 2)")
        ->check(CLI::Range(0, 1000000));
    cmd->add_option("--seconds", a->seconds, "how long to keep writing (default 10)")
        ->check(CLI::Range(0.1, 3600.0));
    cmd->group("");
    cmd->callback([a] { g_exit = intrude(*a); });
  }
}

}  // namespace corral::cli
