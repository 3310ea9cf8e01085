#pragma once
// The command-line options by which every program joins the DDS network, the same in every node
// and tool (so the launcher can pass them to any component):
//   --profiles XML              Fast DDS XML profiles (default $FASTRTPS_DEFAULT_PROFILES_FILE, else deploy/qos/hov_profiles.xml)
//   --participant-profile NAME  participant profile in that file (default hov_participant: UDPv4 only)
//   --interface ADDR            restrict UDPv4 to this local IPv4 address (repeatable): the allow-list
//   --discovery-server IP:PORT  use these Discovery Servers instead of multicast (repeatable, id order)
//   --security DIR              DDS Security identity directory (hov_pki init SECDIR → SECDIR/identities/NAME)
//   --peer ADDR                 discovery by unicast to this host's address (always unicast with --security)
//   --max-participants N        the most participants of the domain it keeps (default with --security 16 per host)
// The domain stays each program's own --domain option.
#include <CLI/CLI.hpp>

#include "middleware/dds.hpp"

namespace hov::mw {

/// Adds the options above to `app`, writing into `options` (its role and domain are left alone).
void add_participant_options(CLI::App& app, ParticipantOptions& options);

}  // namespace hov::mw
