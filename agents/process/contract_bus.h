// SPDX-License-Identifier: Apache-2.0
/// @file contract_bus.h
/// The contract net's packets over DDS (topic corral/contract/<id>): translators between
/// agents::ContractPacket and msg::ContractMsg, bit for bit.
#pragma once

#include <string>

#include "corral.h"
#include "corral/agents/contract.h"

namespace corral::bus {

inline std::string contract_topic(int id) {
  return "corral/contract/" + std::to_string(id);
}

inline void to_msg(const agents::ContractPacket& p, msg::ContractMsg& m) {
  m.tick_k(p.tick);
  m.vid(p.from);
  m.items().clear();
  for (const agents::ContractItem& it : p.items) {
    msg::ContractItemMsg im;
    im.kind(it.kind);
    im.auction_tick(it.auction_tick);
    im.announcer(it.announcer);
    im.bidder(it.bidder);
    im.target().x(it.target.x());
    im.target().y(it.target.y());
    im.theta0(it.theta0_rad);
    im.ids().assign(it.ids.begin(), it.ids.end());
    im.values().assign(it.values.begin(), it.values.end());
    m.items().push_back(std::move(im));
  }
}

inline agents::ContractPacket from_msg(const msg::ContractMsg& m) {
  agents::ContractPacket p;
  p.tick = m.tick_k();
  p.from = m.vid();
  for (const msg::ContractItemMsg& im : m.items()) {
    agents::ContractItem it;
    it.kind = im.kind();
    it.auction_tick = im.auction_tick();
    it.announcer = im.announcer();
    it.bidder = im.bidder();
    it.target = Vec2(im.target().x(), im.target().y());
    it.theta0_rad = im.theta0();
    it.ids.assign(im.ids().begin(), im.ids().end());
    it.values.assign(im.values().begin(), im.values().end());
    p.items.push_back(std::move(it));
  }
  return p;
}

}  // namespace corral::bus
