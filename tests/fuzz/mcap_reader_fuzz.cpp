// Fuzz target: the MCAP reader (common/record/mcap_reader.hpp) on arbitrary bytes. Contract:
// McapError (naming the file and offset) or a clean read; lengths bounded by the file.
#include "fuzz_support.hpp"
#include "record/mcap_reader.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const hov::fuzz::InputFile file(data, size, ".mcap");
  try {
    hov::record::McapReader reader(file.path().string());
    std::size_t bytes = 0;
    reader.read([&](const hov::record::McapMessage& m) {
      bytes += m.size;
      (void)reader.channels().at(m.channel_id);  // every message's channel was declared before it
    });
  } catch (const hov::record::McapError&) {
  } catch (const std::exception& e) {
    hov::fuzz::unexpected("McapReader", e);
  }
  return 0;
}
