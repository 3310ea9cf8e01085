#pragma once
// One topic of an MCAP recording: its schema (encoding omgidl: the text of idl/hov_msgs.idl, named
// like hov::msg::VehicleState) and channel (message encoding cdr), and samples serialized with the
// generated type: the bytes a DataWriter sends, 4-byte encapsulation header included. Used by
// hov_record (samples as received) and hov_scenario --mcap (samples of an in-process run).
#include <cstring>
#include <exception>
#include <limits>
#include <string>

#include "hov_msgsPubSubTypes.h"
#include "record/mcap_writer.hpp"

namespace hov::msg {
extern const char* const kIdlText;  ///< idl/hov_msgs.idl, embedded at build time
}

namespace hov::mw {

/// Decodes one recorded payload (4-byte encapsulation header included) into `sample`. Returns
/// nullptr, or why it does not decode (Fast CDR throws on some malformed payloads: the text of the
/// exception, kept in `error`).
template <class PubSub>
const char* decode_sample(const std::uint8_t* data, std::size_t size, typename PubSub::type& sample,
                          std::string& error) {
  if (size > std::numeric_limits<std::uint32_t>::max()) return "larger than a DDS sample can be";
  eprosima::fastrtps::rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  if (size > 0) std::memcpy(payload.data, data, size);  // a 0-byte payload has no buffer
  payload.length = static_cast<std::uint32_t>(size);
  PubSub type;
  try {
    if (!type.deserialize(&payload, &sample)) return "not a valid CDR sample of its type";
  } catch (const std::exception& e) {
    error = e.what();
    return error.c_str();
  }
  return nullptr;
}

template <class PubSub>
class McapTopic {
 public:
  using Sample = typename PubSub::type;
  McapTopic(record::McapWriter& writer, const std::string& topic) : writer_(writer) {
    const std::uint16_t schema = writer.add_schema(type_.getName(), "omgidl", msg::kIdlText);
    channel_ = writer.add_channel(schema, topic, "cdr");
  }
  /// False if the sample does not serialize (then nothing is written).
  bool write(const Sample& sample, std::uint64_t log_time, std::uint64_t publish_time) {
    const std::uint32_t size = type_.getSerializedSizeProvider(const_cast<Sample*>(&sample))();
    if (payload_.max_size < size) payload_.reserve(size);
    payload_.length = 0;
    payload_.pos = 0;
    if (!type_.serialize(const_cast<Sample*>(&sample), &payload_)) return false;
    writer_.write_message(channel_, sequence_++, log_time, publish_time, payload_.data, payload_.length);
    return true;
  }

 private:
  record::McapWriter& writer_;
  PubSub type_;
  eprosima::fastrtps::rtps::SerializedPayload_t payload_;
  std::uint16_t channel_ = 0;
  std::uint32_t sequence_ = 0;
};

}  // namespace hov::mw
