#include "file_util.h"

#include <array>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>

namespace pv {

namespace fs = std::filesystem;

std::optional<std::string> read_file(const fs::path& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) return std::nullopt;
  // istream::read turns a failed read (EIO, or EISDIR for a folder, which
  // opens fine) into badbit; end of file only sets eofbit and failbit.
  std::string bytes;
  std::array<char, 1 << 16> chunk;
  do {
    f.read(chunk.data(), std::streamsize(chunk.size()));
    bytes.append(chunk.data(), size_t(f.gcount()));
  } while (f);
  if (f.bad()) return std::nullopt;
  return bytes;
}

ScratchDir::ScratchDir(const std::string& prefix) {
  std::error_code ec;
  const fs::path temp = fs::temp_directory_path(ec);
  if (ec) throw ScratchDirError("cannot create a temporary folder: no temp directory (TMPDIR): " + ec.message());
  std::string pattern = (temp / (prefix + "-XXXXXX")).string();
  if (!mkdtemp(pattern.data())) {
    const int err = errno;
    throw ScratchDirError("cannot create a temporary folder in " + temp.string() + ": " + std::strerror(err));
  }
  path_ = pattern;
}

ScratchDir::~ScratchDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

}  // namespace pv
