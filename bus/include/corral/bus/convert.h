// SPDX-License-Identifier: Apache-2.0
/// @file convert.h
/// Translators between IDL samples and core types (the only place both meet, like
/// Drake's acrobot_lcm.h). Doubles cross bit for bit: CDR carries IEEE-754 as is.
#pragma once

#include "corral.h"
#include "corral/agents/hunter.h"
#include "corral/common/messages.h"
#include "corral/decision/decision.h"

namespace corral::bus {

void to_msg(const Observation& o, msg::ObservationMsg& m);
void from_msg(const msg::ObservationMsg& m, Observation& o);

void to_msg(const WheelCommand& c, msg::WheelCommandMsg& m);
WheelCommand from_msg(const msg::WheelCommandMsg& m);

void to_msg(const SharedState& s, msg::SharedStateMsg& m);
SharedState from_msg(const msg::SharedStateMsg& m);

void to_msg(const decision::DecisionOutput& d, msg::DecisionMsg& m);
/// The decision output as hunters and the world use it: stage, strengths, memberships,
/// slots (each slot's direction recomputed by decision::slot_direction).
decision::DecisionOutput from_msg(const msg::DecisionMsg& m);
/// What hunter `id` takes of a decision output: its stage and its own slot (the
/// direction from decision::slot_direction, as the decision computed it).
agents::Steering to_steering(const msg::DecisionMsg& m, int id);

}  // namespace corral::bus
