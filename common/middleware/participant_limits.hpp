#pragma once
// How many participants a program keeps (ParticipantOptions::max_participants, dds.hpp), without
// Fast DDS's headers: hov_launch sizes --max-participants from the stack file with these.

namespace hov::mw {

/// The range of ParticipantOptions::max_participants: two participants at least, and at most as
/// many as Fast DDS 2.9's handshake history holds messages for (100, SecurityManager.cpp) less room
/// for resends, so a full set of unauthenticated proxies cannot fill it.
inline constexpr int kMinParticipants = 2;
inline constexpr int kMaxParticipants = 90;
/// Participant ids tried at each peer address (Fast DDS maxInitialPeersRange): room for every
/// process of a stack and its tools on one host.
inline constexpr int kPeersPerHost = 32;
/// The bound of a secured participant not given one, per host of its deployment (itself and each
/// --peer): room for a stack of about ten processes and its tools. Fast DDS 2.9.1 sends each
/// handshake message to every participant it has not authenticated yet, so what a flood of forged
/// announcements makes a participant send grows with the square of the places left free for
/// them (docs/DEPLOYMENT.md, "Announcement floods"): keep the bound tight.
inline constexpr int kSecuredParticipantsPerHost = 16;
/// How often a participant with a bound on participants announces itself as a new sample (see
/// Participant::reannounce_periodically in dds.hpp), in seconds: a quarter of Fast DDS's default
/// lease (20 s), so a participant refused while a receiver was full is read again within this
/// period once the receiver has room.
inline constexpr int kReannouncePeriodSeconds = 5;

}  // namespace hov::mw
