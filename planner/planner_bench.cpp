// Planner benchmark: detour RRT* against OMPL RRTstar on the same worlds (being written).
int main() { return 0; }
