#include "middleware/dds.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <cstdlib>
#include <ctime>
#include <filesystem>

#if defined(__SANITIZE_ADDRESS__)
// Debian's libfastrtps 2.9.1 deletes an RTPSReader with a mismatched size inside the library
// (~RTPSReader, allocated as StatisticsReaderImpl), which AddressSanitizer reports as
// new-delete-type-mismatch. That one check is off in every program that links the middleware;
// all other ASan and UBSan checks stay on.
extern "C" const char* __asan_default_options() { return "new_delete_type_mismatch=0"; }
#endif

namespace hov::mw {

using namespace eprosima::fastdds::dds;

std::int64_t wall_time_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

std::string default_profiles_file() {
  if (const char* env = std::getenv("FASTRTPS_DEFAULT_PROFILES_FILE"); env != nullptr && *env != '\0') return env;
  return HOV_DEFAULT_PROFILES_FILE;
}

Participant::Participant(int domain, const std::string& profiles_file, const std::string& participant_profile,
                         DomainParticipantListener* listener)
    : domain_(domain) {
  if (!std::filesystem::is_regular_file(profiles_file)) {
    throw MiddlewareError(profiles_file + ": QoS profiles file not found");
  }
  auto* factory = DomainParticipantFactory::get_instance();
  if (factory->load_XML_profiles_file(profiles_file) != ReturnCode_t::RETCODE_OK) {
    throw MiddlewareError(profiles_file + ": cannot parse the QoS profiles (see the XMLPARSER errors above)");
  }
  participant_ = listener == nullptr
                     ? factory->create_participant_with_profile(domain, participant_profile)
                     : factory->create_participant_with_profile(domain, participant_profile, listener, StatusMask::none());
  if (participant_ == nullptr) {
    throw MiddlewareError(profiles_file + ": cannot create a participant on domain " + std::to_string(domain) +
                          " with profile '" + participant_profile + "'");
  }
  publisher_ = participant_->create_publisher(PUBLISHER_QOS_DEFAULT);
  subscriber_ = participant_->create_subscriber(SUBSCRIBER_QOS_DEFAULT);
  if (publisher_ == nullptr || subscriber_ == nullptr) throw MiddlewareError("cannot create publisher/subscriber");
}

Participant::~Participant() {
  if (participant_ != nullptr) {
    participant_->delete_contained_entities();
    DomainParticipantFactory::get_instance()->delete_participant(participant_);
  }
}

}  // namespace hov::mw
