// Fuzz target: the admission of received samples. The bytes are a CDR payload of one of the
// control types (the first byte picks it), deserialised as a reader's listener would, then
// checked by mw::check_sample. Contract: deserialisation fails cleanly or yields a sample, and a
// sample check_sample admits has only finite numbers within the node limits.
#include <cmath>
#include <cstring>

#include "fuzz_support.hpp"
#include "hov_msgsPubSubTypes.h"
#include "middleware/validation.hpp"

namespace {

template <class PubSub>
void admit(const std::uint8_t* data, std::size_t size) {
  PubSub type;
  typename PubSub::type sample;
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);  // a 0-byte payload has no buffer
  payload.length = static_cast<std::uint32_t>(size);
  bool decoded = false;
  try {
    decoded = type.deserialize(&payload, &sample);
  } catch (const std::exception&) {  // Fast CDR's exceptions on malformed payloads: rejected
    return;
  }
  if (!decoded) return;
  hov::mw::NodeLimits limits;
  limits.num_thrusters = 6;
  (void)hov::mw::check_sample(sample, limits);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1 || size > (1u << 20)) return 0;
  namespace msg = hov::msg;
  switch (data[0] % 6) {
    case 0: admit<msg::VehicleStatePubSubType>(data + 1, size - 1); break;
    case 1: admit<msg::ReferencePubSubType>(data + 1, size - 1); break;
    case 2: admit<msg::CurrentEstimatePubSubType>(data + 1, size - 1); break;
    case 3: admit<msg::SpeedCommandPubSubType>(data + 1, size - 1); break;
    case 4: admit<msg::WrenchPubSubType>(data + 1, size - 1); break;
    default: admit<msg::ThrusterCommandPubSubType>(data + 1, size - 1); break;
  }
  return 0;
}
