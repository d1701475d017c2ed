// Catch2 v2 main for the test executables.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
