// The app's file helpers: read_file returns a file's bytes exactly; a
// ScratchDir is a fresh folder of its own, gone with its contents afterwards.
#include "file_util.h"
#include "test_util.h"

#include <gtest/gtest.h>

#include <cstdlib>
#include <fstream>
#include <optional>
#include <string>

namespace pv {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

void write_bytes(const fs::path& p, const std::string& bytes) {
  std::ofstream f(p, std::ios::binary);
  f.write(bytes.data(), std::streamsize(bytes.size()));
}

TEST(FileUtil, ReadFileRoundTripsBytesWithNulAndCrlf) {
  TempDir dir;
  using namespace std::string_literals;
  const std::string small = "line one\r\nnul:\0:\r\nlone cr\rhigh \xff\xfe\x80\0"s;
  ASSERT_EQ(small.size(), 35u);
  write_bytes(dir.path() / "small.bin", small);
  EXPECT_EQ(read_file(dir.path() / "small.bin"), small);

  // Longer than one 64 KiB read, every byte value, not periodic at the chunk
  // size: a chunk lost, doubled or reordered shows.
  std::string big(200'003, '\0');
  for (size_t i = 0; i < big.size(); ++i) big[i] = char((i * 7 + i / 251) % 256);
  write_bytes(dir.path() / "big.bin", big);
  const std::optional<std::string> back = read_file(dir.path() / "big.bin");
  ASSERT_TRUE(back.has_value());
  EXPECT_EQ(back->size(), big.size());
  EXPECT_TRUE(*back == big);

  write_bytes(dir.path() / "empty", "");
  EXPECT_EQ(read_file(dir.path() / "empty"), std::string());
}

TEST(FileUtil, ReadFileOfMissingFileOrFolderIsNothing) {
  TempDir dir;
  EXPECT_EQ(read_file(dir.path() / "missing.txt"), std::nullopt);
  EXPECT_EQ(read_file(dir.path() / "no-such-folder" / "x.txt"), std::nullopt);
  EXPECT_EQ(read_file(dir.path()), std::nullopt);  // a folder opens, but reading it fails
}

TEST(FileUtil, ScratchDirExistsWhileAliveAndGoesWithItsContents) {
  fs::path kept;
  {
    const ScratchDir scratch("pathview-test-scratch");
    kept = scratch.path();
    EXPECT_TRUE(fs::is_directory(kept));
    EXPECT_EQ(kept.parent_path(), fs::temp_directory_path());
    const std::string name = kept.filename().string();
    EXPECT_EQ(name.rfind("pathview-test-scratch-", 0), 0u) << name;
    EXPECT_EQ(name.size(), std::string("pathview-test-scratch-XXXXXX").size()) << name;
    EXPECT_TRUE(fs::is_empty(kept));
    fs::create_directories(kept / "sub" / "deeper");
    write_bytes(kept / "a.txt", "a");
    write_bytes(kept / "sub" / "deeper" / "b.txt", "b");
    EXPECT_EQ(read_file(kept / "sub" / "deeper" / "b.txt"), "b");
  }
  EXPECT_FALSE(fs::exists(kept)) << kept;
}

TEST(FileUtil, TwoScratchDirsDiffer) {
  const ScratchDir a("pathview-test-scratch"), b("pathview-test-scratch");
  EXPECT_NE(a.path(), b.path());
  EXPECT_TRUE(fs::is_directory(a.path()));
  EXPECT_TRUE(fs::is_directory(b.path()));
}

TEST(FileUtil, ScratchDirThatCannotBeMadeThrows) {
  // mkdtemp fails: the prefix names a folder that does not exist.
  try {
    const ScratchDir scratch("no-such-folder-for-pathview/x");
    FAIL() << "made " << scratch.path();
  } catch (const ScratchDirError& e) {
    EXPECT_EQ(std::string(e.what()).rfind("cannot create a temporary folder in ", 0), 0u) << e.what();
    EXPECT_NE(std::string(e.what()).find("No such file or directory"), std::string::npos) << e.what();
  }
  // No temp directory: TMPDIR names a file.
  TempDir dir;
  write_bytes(dir.path() / "not-a-folder", "x");
  const char* old = std::getenv("TMPDIR");
  const std::optional<std::string> saved = old ? std::optional<std::string>(old) : std::nullopt;
  ::setenv("TMPDIR", (dir.path() / "not-a-folder").c_str(), 1);
  EXPECT_THROW(ScratchDir("pathview-test-scratch"), ScratchDirError);
  if (saved) ::setenv("TMPDIR", saved->c_str(), 1);
  else ::unsetenv("TMPDIR");
}

}  // namespace
}  // namespace pv
