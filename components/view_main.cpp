// detour-view: the shell over supervisor/view.* that gives the bridge the LCM bus.
#include "components/lcm_transport.hpp"
#include "supervisor/view.hpp"

int main(int argc, char** argv) { return detour::supervisor::view_main(argc, argv, detour::open_lcm_transport); }
