// The Catch2 runner: the one translation unit that holds Catch2's implementation.
#define CATCH_CONFIG_MAIN
#include <catch2/catch.hpp>
