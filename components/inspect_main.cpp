// detour-inspect: the shell over supervisor/inspect_cli.* that gives --live the LCM bus.
#include "components/lcm_transport.hpp"
#include "supervisor/inspect_cli.hpp"

int main(int argc, char** argv) { return detour::supervisor::inspect_main(argc, argv, detour::open_lcm_transport); }
