// The JSON pointer helpers behind every error's pointer and every "inside that block" rule.
#include <catch2/catch.hpp>

#include "spec/json_pointer_util.hpp"

using namespace rpbc::spec;

TEST_CASE("spec: pointer tokens are escaped and joined as RFC 6901 says", "[spec]") {
  CHECK(escape_pointer_token("a/b~c") == "a~1b~0c");
  CHECK(pointer_append("/x", "k/~") == "/x/k~1~0");
  CHECK(pointer_append("", std::size_t{3}) == "/3");
  CHECK(pointer_from_tokens({}).empty());
  CHECK(pointer_from_tokens({"a", "b/c"}) == "/a/b~1c");
}

TEST_CASE("spec: a pointer lies within itself and its ancestors by whole tokens", "[spec]") {
  CHECK(pointer_within("/a", "/a"));
  CHECK(pointer_within("/a/b", "/a"));
  CHECK(pointer_within("/a/b/c", "/a/b"));
  CHECK(pointer_within("/a", ""));  // everything is within the whole document
  CHECK_FALSE(pointer_within("/ab", "/a"));
  CHECK_FALSE(pointer_within("/a", "/a/b"));
  CHECK_FALSE(pointer_within("/b/a", "/a"));
}
