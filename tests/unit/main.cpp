// The Catch2 entry point for the unit tests (one binary for all of tests/unit/).
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
