// Small file helpers of the app: a whole file read into a string, and a
// scratch folder that is removed with everything in it.
#pragma once

#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace pv {

// The file's bytes exactly as stored (binary: NUL and CRLF kept), or nothing
// if it cannot be opened or read (missing, no permission, a folder).
std::optional<std::string> read_file(const std::filesystem::path& path);

// A scratch folder could not be made; what() is one line.
class ScratchDirError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A fresh folder under the system temp dir, named PREFIX-XXXXXX (mkdtemp, so
// two at once never clash), removed with everything in it on destruction.
// Throws ScratchDirError.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& prefix);
  ~ScratchDir();
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

}  // namespace pv
