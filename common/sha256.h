#pragma once
// SHA-256 (FIPS 180-4), for provenance: the hash of an effective case, of the
// source data behind a fit. Not used for security.
#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>

namespace greenbody::io {

class Sha256 {
 public:
  Sha256& update(std::string_view data);
  // Lower-case hex of the digest. Finishes the hash: call once, update no more.
  std::string hex_digest();

 private:
  void compress(const unsigned char* block);
  std::array<std::uint32_t, 8> state_{0x6a09e667, 0xbb67ae85, 0x3c6ef372, 0xa54ff53a,
                                      0x510e527f, 0x9b05688c, 0x1f83d9ab, 0x5be0cd19};
  std::array<unsigned char, 64> block_{};
  std::size_t block_used_ = 0;
  std::uint64_t total_bytes_ = 0;
};

std::string sha256_hex(std::string_view data);
// Of a file's bytes; io::InputError naming the file if it cannot be read.
std::string sha256_of_file(const std::filesystem::path& file);

}  // namespace greenbody::io
