// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/domain_lock.h"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdlib>
#include <cstring>

namespace corral::bus {

namespace {

constexpr int kWorldByte = 100000;  // world bytes follow the domains' (domains < 100000)

bool lock_byte(int fd, long at, bool exclusive) {
  struct flock l {};
  l.l_type = exclusive ? F_WRLCK : F_RDLCK;
  l.l_whence = SEEK_SET;
  l.l_start = at;
  l.l_len = 1;
  return ::fcntl(fd, F_OFD_SETLK, &l) == 0;
}

int open_lock_file() {
  const int fd = ::open(DomainLock::path().c_str(), O_CREAT | O_RDWR | O_CLOEXEC, 0666);
  if (fd < 0)
    throw BusError(
        "cannot open the domain lock file " + DomainLock::path() + ": " + std::strerror(errno),
        false);
  return fd;
}

}  // namespace

std::string DomainLock::path() {
  const char* tmp = std::getenv("TMPDIR");
  return std::string(tmp && *tmp ? tmp : "/tmp") + "/corral-domains.lock";
}

bool DomainLock::claimed_by_run(int d) {
  const char* v = std::getenv(kDomainClaimEnv);
  return v && std::string(v) == std::to_string(d);
}

DomainLock DomainLock::take(int d, DomainUse use) {
  DomainLock l;
  if (use == DomainUse::observer || claimed_by_run(d)) return l;
  l.fd_ = open_lock_file();
  l.domain_ = d;
  const std::string name = "domain " + std::to_string(d);
  if (!lock_byte(l.fd_, d, use == DomainUse::run))
    throw BusError(name +
                       " is in use by another corral run on this host (a `corral launch`, a test "
                       "or a replay holds it, or processes started by hand): choose another "
                       "--domain, or leave --domain out to get a free one",
                   true);
  if (use == DomainUse::world && !lock_byte(l.fd_, kWorldByte + d, true))
    throw BusError(name +
                       " already has a corral world (or replay) on this host: one world per "
                       "domain; choose another --domain",
                   true);
  return l;
}

DomainLock DomainLock::pick(int first, int last) {
  for (int d = first; d <= last; ++d) {
    if (claimed_by_run(d)) continue;
    DomainLock l;
    l.fd_ = open_lock_file();
    l.domain_ = d;
    if (lock_byte(l.fd_, d, true)) return l;
  }
  throw BusError("no free DDS domain id in [" + std::to_string(first) + ", " +
                     std::to_string(last) + "]: every one is in use on this host",
                 true);
}

DomainLock& DomainLock::operator=(DomainLock&& o) noexcept {
  if (this != &o) {
    if (fd_ >= 0) ::close(fd_);
    fd_ = o.fd_;
    domain_ = o.domain_;
    o.fd_ = -1;
  }
  return *this;
}

DomainLock::~DomainLock() {
  if (fd_ >= 0) ::close(fd_);
}

int max_domain_id(const dds::DomainParticipantQos& qos, int participants) {
  const auto& p = qos.wire_protocol().port;
  const long top_offset = std::max({p.offsetd0, p.offsetd1, p.offsetd2, p.offsetd3});
  const long room = 65535L - p.portBase - top_offset -
                    static_cast<long>(p.participantIDGain) * (participants - 1);
  return room < 0 ? -1 : static_cast<int>(room / p.domainIDGain);
}

}  // namespace corral::bus
