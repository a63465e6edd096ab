// SPDX-License-Identifier: Apache-2.0
#include "corral/bus/tick_filter.h"

#include <cstdint>
#include <cstring>
#include <string>

namespace corral::bus {

using eprosima::fastrtps::types::ReturnCode_t;

namespace {

class TickFilter final : public eprosima::fastdds::dds::IContentFilter {
 public:
  explicit TickFilter(std::int64_t from) : from_(from) {}
  bool evaluate(const SerializedPayload& payload, const FilterSampleInfo&,
                const GUID_t&) const override {
    std::int64_t tick = 0;
    return payload_tick(payload, tick) && tick >= from_;
  }
  std::int64_t from_;
};

}  // namespace

bool payload_tick(const eprosima::fastrtps::rtps::SerializedPayload_t& payload,
                  std::int64_t& tick) {
  // CDR: a 4-byte encapsulation header (byte 1: 0 big endian, 1 little endian), then the
  // struct; an int64 first member sits at offset 0 of the body, already aligned.
  if (payload.length < 12 || payload.data == nullptr) return false;
  const bool little = (payload.data[1] & 1) != 0;
  std::uint64_t u = 0;
  for (int i = 0; i < 8; ++i) {
    const std::uint64_t b = payload.data[4 + i];
    u |= little ? (b << (8 * i)) : (b << (8 * (7 - i)));
  }
  std::memcpy(&tick, &u, sizeof tick);
  return true;
}

ReturnCode_t TickFilterFactory::create_content_filter(
    const char*, const char*, const eprosima::fastdds::dds::TopicDataType*,
    const char* filter_expression, const ParameterSeq& filter_parameters,
    eprosima::fastdds::dds::IContentFilter*& filter_instance) {
  if (filter_expression == nullptr || std::string(filter_expression) != kTickFilterExpression ||
      filter_parameters.length() != 1)
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  std::int64_t from = 0;
  try {
    from = std::stoll(filter_parameters[0]);
  } catch (...) {
    return ReturnCode_t::RETCODE_BAD_PARAMETER;
  }
  // Parameters may change (set_expression_parameters): a new instance replaces the old.
  // Every instance this factory hands out is a TickFilter (IContentFilter has no virtual
  // destructor: deleting through it would be undefined).
  delete static_cast<TickFilter*>(filter_instance);
  filter_instance = new TickFilter(from);
  return ReturnCode_t::RETCODE_OK;
}

ReturnCode_t TickFilterFactory::delete_content_filter(const char*,
                                                      eprosima::fastdds::dds::IContentFilter* f) {
  delete static_cast<TickFilter*>(f);
  return ReturnCode_t::RETCODE_OK;
}

}  // namespace corral::bus
