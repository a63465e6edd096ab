// SPDX-License-Identifier: Apache-2.0
/// @file cdr.h
/// A sample as the bytes that go on the wire: serialized through the fastddsgen
/// PubSubType, so the bytes are the DDS payload exactly, the 4-byte encapsulation header
/// (00 01 00 00: plain CDR, little endian) included, as rosbag2 stores a message.
#pragma once

#include <fastdds/rtps/common/SerializedPayload.h>

#include <cstdint>
#include <stdexcept>
#include <vector>

namespace corral::ros2 {

/// Serializes `msg` with PubSubType (e.g. geometry_msgs::msg::dds_::Twist_PubSubType)
/// into `out` (replaced). @throws std::runtime_error if the type's serializer fails.
template <class PubSubType>
void to_cdr(const typename PubSubType::type& msg, std::vector<std::uint8_t>& out) {
  // The PubSubType's serialize takes a non-const pointer but does not modify the sample.
  static thread_local PubSubType pst;
  void* data = const_cast<typename PubSubType::type*>(&msg);
  const std::uint32_t size = pst.getSerializedSizeProvider(data)();
  eprosima::fastrtps::rtps::SerializedPayload_t payload(size);
  if (!pst.serialize(data, &payload))
    throw std::runtime_error(std::string("cannot serialize a ") + pst.getName());
  out.assign(payload.data, payload.data + payload.length);
}

template <class PubSubType>
std::vector<std::uint8_t> to_cdr(const typename PubSubType::type& msg) {
  std::vector<std::uint8_t> out;
  to_cdr<PubSubType>(msg, out);
  return out;
}

}  // namespace corral::ros2
