// SPDX-License-Identifier: Apache-2.0
/// @file domain_lock.h
/// Who uses a DDS domain on this host (docs/ARCHITECTURE.md "Domains"), so that two runs
/// never meet on one domain. One lock file for every domain (/tmp/corral-domains.lock, or
/// under $TMPDIR), one byte per domain and use, as open-file-description locks (released
/// however the process ends, and never a file per domain left behind):
/// - a run (`corral launch`, a test) holds its domain's byte exclusively, and tells the
///   processes it starts so (CORRAL_DOMAIN_CLAIMED=D in their environment): they take no
///   lock of their own for D;
/// - any other participant holds it shared: no launcher takes the domain, and none of them
///   starts on a domain a run holds;
/// - a world or a replay also holds the domain's world byte exclusively: a second one on the
///   same domain is refused;
/// - an observer (`corral record`, `view`, `inject`, a launch's probe) takes no lock: it
///   is started before a run it watches, and must not keep the run off its domain.
/// A run on another host is not seen here; `corral launch` probes its domain for one
/// (a world's scenario, a run's participants) before it starts (docs/CLI.md).
#pragma once

#include <string>

#include "corral/bus/bus.h"

namespace corral::bus {

enum class DomainUse { participant, world, run, observer };

/// The environment entry a run sets for the processes it starts.
inline constexpr const char* kDomainClaimEnv = "CORRAL_DOMAIN_CLAIMED";

class DomainLock {
 public:
  /// No lock (a process under a run that holds the domain).
  DomainLock() = default;
  /// Takes domain `d` for `use` (nothing when this process's run holds d already).
  /// @throws BusError (bad input) naming the domain and what holds it.
  static DomainLock take(int d, DomainUse use);
  /// A run's domain: the first in [first, last] that nothing on this host uses.
  /// @throws BusError (bad input) when every one is in use.
  static DomainLock pick(int first, int last);
  /// True when this process's environment says its run holds domain d.
  static bool claimed_by_run(int d);
  /// The lock file.
  static std::string path();

  DomainLock(DomainLock&& o) noexcept : fd_(o.fd_), domain_(o.domain_) { o.fd_ = -1; }
  DomainLock& operator=(DomainLock&& o) noexcept;
  DomainLock(const DomainLock&) = delete;
  DomainLock& operator=(const DomainLock&) = delete;
  ~DomainLock();

  int domain() const { return domain_; }
  bool held() const { return fd_ >= 0; }

 private:
  int fd_ = -1;
  int domain_ = -1;
};

/// The largest domain id whose ports fit below 65536 for the port parameters of `qos`
/// with `participants` participants per host (Fast DDS: 7400 + 250 d + 2 p + 11 at most).
int max_domain_id(const dds::DomainParticipantQos& qos, int participants);
/// The same for the compiled-in participant (UDP on the loopback, 120 participants): 231.
int max_domain_id();

}  // namespace corral::bus
