// .npy reading and writing, and atomic file writes.
#include "tools/output/npy.hpp"

#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <string>

#include <spdlog/spdlog.h>

#include "evigrid/atomic_file.hpp"

namespace evigrid::output {

namespace {

std::string header_for(const char* descr, const std::vector<std::size_t>& shape) {
  std::string dims;
  for (std::size_t i = 0; i < shape.size(); ++i) dims += (i ? ", " : "") + std::to_string(shape[i]);
  if (shape.size() == 1) dims += ",";
  std::string dict = std::string("{'descr': '") + descr + "', 'fortran_order': False, 'shape': (" + dims + "), }";
  // Magic (6) + version (2) + header length (2) + dict, padded with spaces to a multiple of 64,
  // ending in '\n' (the format's rule).
  std::size_t total = 10 + dict.size() + 1;
  const std::size_t padded = (total + 63) / 64 * 64;
  dict.append(padded - total, ' ');
  dict.push_back('\n');
  std::string out("\x93NUMPY\x01\x00", 8);
  const auto len = static_cast<std::uint16_t>(dict.size());
  out.push_back(static_cast<char>(len & 0xFF));
  out.push_back(static_cast<char>(len >> 8));
  return out + dict;
}

std::size_t count(const std::vector<std::size_t>& shape) {
  std::size_t n = 1;
  for (std::size_t d : shape) n *= d;
  return n;
}

template <class T>
void write_any(const std::filesystem::path& file, std::span<const T> data, const std::vector<std::size_t>& shape,
               const char* descr) {
  if (count(shape) != data.size()) {
    throw std::runtime_error(file.string() + ": shape does not match the data size");
  }
  std::string bytes = header_for(descr, shape);
  const std::size_t head = bytes.size();
  bytes.resize(head + data.size_bytes());
  if (!data.empty()) std::memcpy(bytes.data() + head, data.data(), data.size_bytes());
  write_file_atomic(file, std::span<const char>(bytes.data(), bytes.size()));
}

}  // namespace

void write_file_atomic(const std::filesystem::path& file, std::span<const char> bytes) {
  const std::string warning = evigrid::write_file_atomic(file, std::as_bytes(bytes), true);
  if (!warning.empty()) spdlog::warn("{}", warning);
}

void write_npy(const std::filesystem::path& file, std::span<const float> data, const std::vector<std::size_t>& shape) {
  static_assert(sizeof(float) == 4);
  write_any(file, data, shape, "<f4");
}

void write_npy(const std::filesystem::path& file, std::span<const std::uint8_t> data,
               const std::vector<std::size_t>& shape) {
  write_any(file, data, shape, "|u1");
}

NpyArray read_npy(const std::filesystem::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw std::runtime_error(file.string() + ": cannot open");
  auto bad = [&](const std::string& what) { return std::runtime_error(file.string() + ": not a readable .npy: " + what); };
  char magic[10];
  if (!in.read(magic, 10) || std::memcmp(magic, "\x93NUMPY", 6) != 0) throw bad("bad magic (byte 0)");
  const int major = static_cast<unsigned char>(magic[6]);
  std::size_t header_len = 0;
  std::size_t data_offset = 0;
  if (major == 1) {
    header_len = static_cast<unsigned char>(magic[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(magic[9])) << 8);
    data_offset = 10 + header_len;
  } else if (major == 2 || major == 3) {
    char more[2];
    if (!in.read(more, 2)) throw bad("truncated header (byte 10)");
    header_len = static_cast<unsigned char>(magic[8]) | (static_cast<std::size_t>(static_cast<unsigned char>(magic[9])) << 8) |
                 (static_cast<std::size_t>(static_cast<unsigned char>(more[0])) << 16) |
                 (static_cast<std::size_t>(static_cast<unsigned char>(more[1])) << 24);
    data_offset = 12 + header_len;
  } else {
    throw bad("unsupported version " + std::to_string(major) + " (byte 6)");
  }
  std::string header(header_len, '\0');
  if (!in.read(header.data(), static_cast<std::streamsize>(header_len))) throw bad("truncated header");
  const bool is_f4 = header.find("'descr': '<f4'") != std::string::npos;
  const bool is_u1 = header.find("'descr': '|u1'") != std::string::npos;
  if (!is_f4 && !is_u1) throw bad("only '<f4' and '|u1' are supported");
  if (header.find("'fortran_order': False") == std::string::npos) throw bad("Fortran order is not supported");
  const auto open = header.find("'shape': (");
  const auto close = header.find(')', open);
  if (open == std::string::npos || close == std::string::npos) throw bad("no shape");
  NpyArray arr;
  std::stringstream dims(header.substr(open + 10, close - open - 10));
  std::string tok;
  while (std::getline(dims, tok, ',')) {
    if (tok.find_first_not_of(" ") == std::string::npos) continue;
    arr.shape.push_back(static_cast<std::size_t>(std::stoull(tok)));
  }
  const std::size_t n = count(arr.shape);
  const std::size_t elem = is_f4 ? 4 : 1;
  const auto size = std::filesystem::file_size(file);
  if (size != data_offset + n * elem) {
    throw bad("file has " + std::to_string(size) + " bytes, the header promises " +
              std::to_string(data_offset + n * elem) + " (truncated or padded)");
  }
  arr.data.resize(n);
  if (is_f4) {
    in.read(reinterpret_cast<char*>(arr.data.data()), static_cast<std::streamsize>(n * 4));
  } else {
    std::vector<std::uint8_t> raw(n);
    in.read(reinterpret_cast<char*>(raw.data()), static_cast<std::streamsize>(n));
    for (std::size_t i = 0; i < n; ++i) arr.data[i] = raw[i];
  }
  if (!in) throw bad("read failed");
  return arr;
}

}  // namespace evigrid::output
