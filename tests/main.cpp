// Catch2's main for the mapg test suite; every other file here tests one component.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
