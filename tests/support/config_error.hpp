#pragma once
// The message of the ConfigError a call throws, or "no error": for tests of file/key/line errors.
#include <string>

#include "core/config.hpp"

namespace hov::test {

template <class Load>
std::string config_error_of(Load&& load) {
  try {
    load();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace hov::test
