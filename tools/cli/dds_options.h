// SPDX-License-Identifier: Apache-2.0
/// @file dds_options.h
/// The DDS options every command that joins a domain takes, with one wording:
/// --domain, --profile, --discovery-server, --lease and (where the command has an
/// identity in a key store) --security.
#pragma once

#include <CLI/CLI.hpp>
#include <string>

#include "corral/bus/bus.h"

namespace corral::cli {

struct DdsOptionSet {
  /// The identity this command takes from a `corral security init` key store (e.g.
  /// "observer"); "" : the command has no --security (its identity is its role's).
  std::string identity;
  /// The role's identity is named by the role itself (world, decision, target, vehicle-N).
  bool role_identity = false;
  bool lease = true;
};

/// Adds the options to `cmd`, writing into `o`; sets o.security_identity when the set
/// names a fixed identity.
void add_dds_options(CLI::App* cmd, bus::BusOptions& o, const DdsOptionSet& set);

}  // namespace corral::cli
