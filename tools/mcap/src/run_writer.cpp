// SPDX-License-Identifier: Apache-2.0
#include "corral/mcap/run_writer.h"

#include <utility>

#include "corral/ros2/msgdefs.h"

namespace corral::mcap {

RunWriter::RunWriter(const std::string& path, ros2::ViewParams params, std::uint64_t start_wall_ns,
                     WriterOptions options)
    : w_(path, std::move(options)), enc_(std::move(params)), start_ns_(start_wall_ns) {
  for (const auto& t : enc_.topics())
    view_channels_.push_back(add_topic(t.spec.name, t.spec.type, "ros2msg",
                                       ros2::ros2msg_definition(t.spec.type), t.spec.qos));
}

std::uint16_t RunWriter::add_topic(const std::string& topic, const std::string& schema_name,
                                   const std::string& schema_encoding,
                                   const std::string& schema_text, const ros2::Qos& qos) {
  auto it = schemas_.find(schema_name);
  if (it == schemas_.end())
    it = schemas_.emplace(schema_name, w_.add_schema(schema_name, schema_encoding, schema_text))
             .first;
  return w_.add_channel(it->second, topic, "cdr",
                        {{"offered_qos_profiles", ros2::offered_qos_profiles_yaml(qos)}});
}

std::uint64_t RunWriter::log_time_ns(std::int64_t tick) const {
  return start_ns_ + static_cast<std::uint64_t>(ros2::sim_time_ns(tick, enc_.params().dt_ns));
}

void RunWriter::write_tick(const ros2::TickView& t) {
  enc_.encode(t, scratch_);
  const std::uint64_t at = log_time_ns(t.tick);
  for (const auto& m : scratch_) w_.write(view_channels_[m.topic], at, at, m.cdr);
}

void RunWriter::write(std::uint16_t channel, std::int64_t tick,
                      const std::vector<std::uint8_t>& cdr) {
  const std::uint64_t at = log_time_ns(tick);
  w_.write(channel, at, at, cdr);
}

}  // namespace corral::mcap
