#include "middleware/participant_cli.hpp"

namespace hov::mw {

void add_participant_options(CLI::App& app, ParticipantOptions& o) {
  app.add_option("--profiles", o.profiles_file, "Fast DDS XML QoS profiles");
  app.add_option("--participant-profile", o.profile,
                 "Participant profile of that file (hov_participant: UDPv4 only; hov_participant_shm: shared memory)");
  app.add_option("--interface", o.interfaces, "Use only this local IPv4 address for UDP (repeatable): the allow-list")
      ->type_name("ADDR")
      ->allow_extra_args(false);
  app.add_option("--discovery-server", o.discovery_servers,
                 "Discovery Server IP:PORT instead of multicast discovery (repeatable; the order gives the server ids "
                 "0, 1, ... of fast-discovery-server -i)")
      ->type_name("IP:PORT")
      ->allow_extra_args(false);
  app.add_option("--security", o.security_dir,
                 "DDS Security identity directory (authentication, encryption, access control), made by hov_pki")
      ->type_name("DIR");
  app.add_option("--peer", o.peers,
                 "Another host's IPv4 address: discovery by unicast to these peers instead of multicast (repeatable; "
                 "always unicast with --security, and hov_launch then passes every host of the stack)")
      ->type_name("ADDR")
      ->allow_extra_args(false);
  app.add_option("--max-participants", o.max_participants,
                 "The most participants of the domain this one keeps, itself included: announcements beyond "
                 "are dropped (default with --security " + std::to_string(kSecuredParticipantsPerHost) +
                 " per host; hov_launch sizes it from the stack file)")
      ->type_name("N")
      ->check(CLI::Range(kMinParticipants, kMaxParticipants));
}

}  // namespace hov::mw
