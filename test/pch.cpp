// Compiles the tests' precompiled header (detour_test_pch in CMakeLists.txt); nothing of its own.
