#pragma once
// hov_launch --dry-run: what a run would start, as text (the launcher prints it on stdout; the
// --check of the project's programs, which needs them, stays in main.cpp):
//   # stack NAME (FILE): domain D, mode M, vehicle_id V, log_level L
//   # host NAME: DESCRIPTION                          (every host, when the file has `hosts`)
//   # COMPONENT on HOST                               (when the file has `hosts`)
//   # COMPONENT: restart ..., ends_stack, finish wait
//   THE COMMAND, shell-quoted, with its ip netns / ssh wrapper
// and "# COMPONENT: not started (...)" for a component that is not selected.
#include <string>

#include "stack.hpp"

namespace hov::launch {

/// "restart never", "restart on-failure, max_restarts 3, restart_delay 1 s, ends_stack", ...
std::string describe_policy(const ComponentSpec& component);

/// The dry run's text (every line ends with '\n'); `only`: --only was given (a component that is
/// not selected is "not in --only" rather than "enabled: false").
std::string dry_run_text(const Stack& stack, bool only);

}  // namespace hov::launch
