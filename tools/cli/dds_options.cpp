// SPDX-License-Identifier: Apache-2.0
#include "dds_options.h"

namespace corral::cli {

void add_dds_options(CLI::App* cmd, bus::BusOptions& o, const DdsOptionSet& set) {
  cmd->add_option("--domain", o.domain, "DDS domain id, 0..231 (default 0)")
      ->check(CLI::Range(0, 231));
  cmd->add_option("--profile", o.profile,
                  "Fast DDS XML profiles file whose default participant profile is used\n"
                  "(shipped ones: deploy/dds/; default: UDP on the loopback only)")
      ->check(CLI::ExistingFile);
  cmd->add_option(
      "--discovery-server", o.discovery_server,
      "HOST:PORT of a Fast DDS discovery server (`fastdds discovery -i 0 -l HOST -p PORT`)");
  if (set.role_identity || !set.identity.empty()) {
    const std::string who =
        set.role_identity ? "this process's identity" : "identity `" + set.identity + "`";
    cmd->add_option(
        "--security", o.security,
        "DDS Security key store made by `corral security init DIR`: turns on the builtin\n"
        "PKI-DH, Access-Permissions and AES-GCM-GMAC plugins with " +
            who +
            "\n"
            "(docs/SECURITY.md); security asked for and not active is an error (exit 2)");
    if (!set.role_identity) o.security_identity = set.identity;
  }
  if (set.lease)
    cmd->add_option(
           "--lease", o.lease_s,
           "this participant's DDS lease (s): how soon the others notice it died (default 0.6;\n"
           "`corral launch` passes 3 in lockstep, where the world's own bookkeeping decides)")
        ->check(CLI::Range(0.2, 600.0));
}

}  // namespace corral::cli
