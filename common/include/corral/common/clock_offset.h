// SPDX-License-Identifier: Apache-2.0
/// @file clock_offset.h
/// The clock offset of another host against this one, NTP-style from request -> reply
/// round trips (docs/DEPLOY.md): each round trip gives the reply's stamp (the other
/// host's clock) against the midpoint of sending the request and receiving the reply
/// (this host's clock), within +- half the round trip; the round trip with the smallest
/// bound is kept. The world measures each vehicle's host from observation -> command.
#pragma once

#include <cstdint>

namespace corral {

class ClockOffset {
 public:
  /// One round trip, wall ns: request sent here, reply stamped there, reply received here.
  void add(std::int64_t sent_ns, std::int64_t stamped_ns, std::int64_t received_ns) {
    const double half_rt_ms = static_cast<double>(received_ns - sent_ns) * 0.5e-6;
    ++samples_;
    if (bound_ms_ < 0 || half_rt_ms < bound_ms_) {
      bound_ms_ = half_rt_ms;
      offset_ms_ = (static_cast<double>(stamped_ns - sent_ns) -
                    static_cast<double>(received_ns - sent_ns) * 0.5) *
                   1e-6;
    }
  }
  bool known() const { return bound_ms_ >= 0; }
  double offset_ms() const { return offset_ms_; }      ///< the other clock minus this one
  double uncertainty_ms() const { return bound_ms_; }  ///< half the best round trip
  long samples() const { return samples_; }

 private:
  double offset_ms_ = 0, bound_ms_ = -1;
  long samples_ = 0;
};

}  // namespace corral
