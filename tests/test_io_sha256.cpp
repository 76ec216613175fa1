#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "io/sha256.hpp"
#include "spec/error.hpp"

namespace fs = std::filesystem;
using rpbc::io::sha256_file_hex;
using rpbc::io::sha256_hex;

TEST_CASE("io: sha256 of known vectors", "[io]") {
  CHECK(sha256_hex("abc") == "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(sha256_hex("") == "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
}

TEST_CASE("io: sha256 of a file matches sha256 of its content", "[io]") {
  const fs::path p = fs::temp_directory_path() / ("rpbc_test_io_sha_" + std::to_string(::getpid()));
  std::string content;
  for (int i = 0; i < 100000; ++i) content += static_cast<char>(i * 7);  // spans read chunks
  std::ofstream(p, std::ios::binary) << content;
  const std::string file_hash = sha256_file_hex(p);
  fs::remove(p);
  CHECK(file_hash == sha256_hex(content));
  CHECK_THROWS_AS(sha256_file_hex(p), rpbc::UserError);
}
