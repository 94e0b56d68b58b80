// detour-inspect's command line (supervisor/inspect_cli.cpp): log statistics, dumps, CSV, the MCAP
// export, flight problems, and --live, which listens on a bus opened by open_transport. The program's
// main (components/inspect_main.cpp) passes LCM's; this library links no LCM.
#pragma once

#include "components/transport.hpp"

namespace detour::supervisor {

// Returns the exit code: 0 fine, 1 bad or damaged input, 2 bad command line.
int inspect_main(int argc, char** argv, const TransportFactory& open_transport);

}  // namespace detour::supervisor
