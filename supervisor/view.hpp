// detour-view (supervisor/view.cpp): the live Foxglove WebSocket bridge of a bus opened by
// open_transport. The program's main (components/view_main.cpp) passes LCM's; this library links
// no LCM.
#pragma once

#include "components/transport.hpp"

namespace detour::supervisor {

// Returns the exit code: 0 stopped, 1 cannot listen / join / open the bus, 2 bad command line.
int view_main(int argc, char** argv, const TransportFactory& open_transport);

}  // namespace detour::supervisor
