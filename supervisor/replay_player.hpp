// `detour-supervisor replay RUN_DIR [--rerun mapper,planner,master] [--out DIR] [--speed X]`: plays a
// run's bus.lcmlog into this (private) namespace without the re-run components' recorded outputs,
// starts those components live on the recorded inputs, records a new log, writes its report and a
// diff against the original (supervisor/replay.hpp).
#pragma once

#include "components/transport.hpp"

namespace detour::supervisor {
// OPEN_TRANSPORT opens the replay's bus (the program passes open_lcm_transport).
int replay_main(int argc, char** argv, const TransportFactory& open_transport);
}
