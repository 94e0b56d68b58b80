// How detour's processes stop: SIGINT and SIGTERM call a handler that asks the loop to end.
#pragma once

namespace detour {

// SIGINT and SIGTERM call handler (sigaction, so a blocking call returns EINTR); SIGPIPE is ignored
// (a closed pipe is an error return, not a death). For the components' runtime and the supervisor.
// Defined in runtime.cpp (detour_runtime).
void install_stop_signals(void (*handler)(int));

}  // namespace detour
