// SPDX-License-Identifier: Apache-2.0
/// @file security.h
/// DDS Security for corral's participants (docs/SECURITY.md): the key store layout that
/// `corral security init` writes, the Fast DDS properties that turn the builtin plugins
/// on, the checks that make "security asked for but not enabled" a start-up error, and
/// the per-sender sample counters the tests read.
///
/// Why so many checks: Fast DDS 2.9 ignores an unknown or misspelled `dds.sec.*`
/// property and runs the participant *without* the plugin, silently. corral therefore
///  1. before the participant exists: checks every `dds.sec.*` name and plugin value it
///     will pass, and opens, parses and verifies every file with OpenSSL (the
///     certificate against the identity CA, the key against the certificate, the
///     governance and permissions S/MIME signatures against the permissions CA, the
///     permissions' subject against the certificate);
///  2. right after: tries to create a writer on a topic no permissions document grants
///     (`corral/security/canary`); it must be refused, else access control is off;
///  3. once it has matched its counterparts: at least one remote participant must have
///     been authenticated (DomainParticipantListener::onParticipantAuthentication),
///     else authentication is off.
/// Each failure is a BusError with bad_input (exit 2).
#pragma once

#include <array>
#include <atomic>
#include <cstdint>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>
#include <map>
#include <mutex>
#include <set>
#include <string>
#include <vector>

namespace corral::bus {

namespace sec {

/// The builtin plugins and the property names of Fast DDS 2.9 (Fast DDS docs,
/// "Security" > auth / access / crypto plugins).
inline constexpr const char* kAuthPlugin = "dds.sec.auth.plugin";
inline constexpr const char* kAuthPki = "builtin.PKI-DH";
inline constexpr const char* kAuthPrefix = "dds.sec.auth.builtin.PKI-DH.";
inline constexpr const char* kAccessPlugin = "dds.sec.access.plugin";
inline constexpr const char* kAccessPerm = "builtin.Access-Permissions";
inline constexpr const char* kAccessPrefix = "dds.sec.access.builtin.Access-Permissions.";
inline constexpr const char* kCryptoPlugin = "dds.sec.crypto.plugin";
inline constexpr const char* kCryptoAes = "builtin.AES-GCM-GMAC";
/// A topic that no corral permissions document grants (the access-control self-check).
inline constexpr const char* kCanaryTopic = "corral/security/canary";

/// Where a key store keeps an identity's files (written by `corral security init`):
///   DIR/identity_ca.pem  DIR/permissions_ca.pem  DIR/governance.p7s
///   DIR/NAME/cert.pem    DIR/NAME/key.pem        DIR/NAME/permissions.p7s
struct Files {
  std::string identity_ca, permissions_ca, governance, cert, key, permissions;
};
Files files_for(const std::string& dir, const std::string& identity);
/// @throws BusError (bad_input) when DIR is not a directory.
void check_store_dir(const std::string& dir);

/// The identity name of a process: world, decision, target, vehicle-N.
std::string identity_name(const std::string& role, int vid);

/// The certificate subject corral gives an identity ("CN=corral-vehicle-3,O=corral";
/// OpenSSL -subj form: "/O=corral/CN=corral-vehicle-3").
std::string subject_rfc2253(const std::string& identity);
std::string subject_openssl(const std::string& identity);

/// Opens, parses and verifies every file of `f` with OpenSSL (see the file comment).
/// @throws BusError (bad_input) naming the file and what is wrong.
void precheck(const Files& f);

/// The properties that turn the three builtin plugins on with `f`.
void add_properties(eprosima::fastdds::dds::DomainParticipantQos& q, const Files& f);

/// True when `q` carries any `dds.sec.*` property (security asked for, e.g. by a
/// --profile). Every such property must be one Fast DDS knows, with a known plugin
/// value, and the three plugins must all be named.
/// @throws BusError (bad_input) naming the unknown property or value.
/// With verify false, only says whether security is asked for.
bool check_properties(const eprosima::fastdds::dds::DomainParticipantQos& q, bool verify = true);

/// Sends the Fast DDS log (warnings and errors: governance parse errors, handshake
/// failures, refused entities) to stderr as plain lines "corral WHO: Fast DDS ...",
/// without the routine "No key material yet" of every handshake. Once per process.
void route_fastdds_log(const std::string& who);
/// True while the access-control self-check runs: its expected errors are not printed.
extern std::atomic<bool> g_canary;

/// The 12 bytes of a participant GUID prefix, as "01.0f.aa...." text.
using Prefix = std::array<std::uint8_t, 12>;
std::string to_string(const Prefix& p);

/// Per remote participant: samples taken from DDS (all readers of a process), and the
/// authentication events and discovered names. Thread-safe (listeners write, the main
/// loop reads).
class Monitor : public eprosima::fastdds::dds::DomainParticipantListener {
 public:
  explicit Monitor(std::string who) : who_(std::move(who)) {}
  void count_sample(const eprosima::fastdds::dds::InstanceHandle_t& publication);
  std::map<std::string, long> samples_by_sender() const;

  void on_participant_discovery(eprosima::fastdds::dds::DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override;
#if HAVE_SECURITY
  void onParticipantAuthentication(
      eprosima::fastdds::dds::DomainParticipant*,
      eprosima::fastrtps::rtps::ParticipantAuthenticationInfo&& info) override;
#endif
  int authorized() const {
    return authorized_.load();
  }
  int unauthorized() const {
    return unauthorized_.load();
  }
  /// Participant prefix -> name (as discovered; names are self-declared).
  std::map<std::string, std::string> names() const;
  void set_log(bool log) {
    log_ = log;
  }

 private:
  std::string who_;
  mutable std::mutex mu_;
  std::map<Prefix, long> samples_;
  std::map<std::string, std::string> names_;
  std::set<std::string> authorized_set_;
  std::atomic<int> authorized_{0};
  std::atomic<int> unauthorized_{0};
  bool log_ = false;
};

}  // namespace sec
}  // namespace corral::bus
