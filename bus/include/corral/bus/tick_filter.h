// SPDX-License-Identifier: Apache-2.0
/// @file tick_filter.h
/// corral's content filter "CORRAL_TICK": passes a sample whose first member, the
/// int64 `tick_k` of every corral message, is >= the filter's parameter %0. It reads
/// the 8 bytes straight from the CDR payload, so it needs no TypeObject (fastddsgen's
/// -typeobject code registers the types again in every message constructor, which cost
/// three quarters of a process's CPU) and it can run on the writer side.
#pragma once

#include <fastdds/dds/topic/IContentFilter.hpp>
#include <fastdds/dds/topic/IContentFilterFactory.hpp>

namespace corral::bus {

inline constexpr const char* kTickFilterClass = "CORRAL_TICK";
/// The expression a corral tick filter is created with (%0: the first tick passed).
inline constexpr const char* kTickFilterExpression = "tick_k >= %0";

class TickFilterFactory final : public eprosima::fastdds::dds::IContentFilterFactory {
 public:
  ReturnCode_t create_content_filter(
      const char* filter_class_name, const char* type_name,
      const eprosima::fastdds::dds::TopicDataType* data_type, const char* filter_expression,
      const ParameterSeq& filter_parameters,
      eprosima::fastdds::dds::IContentFilter*& filter_instance) override;
  ReturnCode_t delete_content_filter(
      const char* filter_class_name,
      eprosima::fastdds::dds::IContentFilter* filter_instance) override;
};

/// The first tick_k of a serialized corral message, or false when it is too short.
bool payload_tick(const eprosima::fastrtps::rtps::SerializedPayload_t& payload, std::int64_t& tick);

}  // namespace corral::bus
