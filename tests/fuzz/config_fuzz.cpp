// Fuzz target: the YAML readers (scenario, vehicle model, thruster geometry, reference, current,
// study file) on arbitrary text. The first byte picks the reader; the text is parsed as if it were
// a file in deploy/scenarios (relative paths resolve to the real vehicle files). Contract: hov::ConfigError
// naming the file, key and line, or a valid configuration.
#include "allocation/thruster_geometry.hpp"
#include "core/config.hpp"
#include "environment/ocean_current.hpp"
#include "fuzz_support.hpp"
#include "reference/reference.hpp"
#include "sim/scenario.hpp"
#include "study/study.hpp"
#include "vehicle/hydrodynamics.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 1) return 0;
  const std::string text(reinterpret_cast<const char*>(data + 1), size - 1);
  const std::string origin = std::string(HOV_SOURCE_DIR) + "/deploy/scenarios/fuzz.yaml";
  try {
    const hov::ConfigNode node = hov::ConfigNode::load_string(text, origin);
    switch (data[0] % 6) {
      case 0: hov::sim::Scenario::from_yaml(node); break;
      case 1: hov::vehicle::VehicleParams::from_yaml(node); break;
      case 2: hov::alloc::ThrusterConfiguration::from_yaml(node); break;
      case 3: hov::ref::ReferenceParams::from_yaml(node); break;
      case 4: hov::study::Study::from_yaml(node); break;
      default: hov::env::OceanCurrentParams::from_yaml(node); break;
    }
  } catch (const hov::ConfigError&) {
  } catch (const std::exception& e) {
    hov::fuzz::unexpected("config", e);
  }
  return 0;
}
