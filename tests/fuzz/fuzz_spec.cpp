// libFuzzer target: the spec loader (see fuzz_entry.hpp). Run with scripts/fuzz.sh.
#include "fuzz_entry.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  rpbc::fuzz::spec_input(std::string_view(reinterpret_cast<const char*>(data), size));
  return 0;
}
