#include "render/shard.h"

#include <charconv>

namespace pv {

namespace {
// A whole decimal number filling `text`, or nothing.
std::optional<uint64_t> parse_count(std::string_view text) {
  uint64_t v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size()) return std::nullopt;
  return v;
}
}  // namespace

ShardParse parse_shard(const std::string& text) {
  const size_t slash = text.find('/');
  const auto k = slash == std::string::npos ? std::nullopt : parse_count(std::string_view(text).substr(0, slash));
  const auto m = slash == std::string::npos ? std::nullopt : parse_count(std::string_view(text).substr(slash + 1));
  if (!k || !m) return {std::nullopt, "expected K/M (shard K of M, 0 <= K < M), got '" + text + "'"};
  // M samples apart must still fit the 32-bit sample index.
  constexpr uint64_t kMaxShards = 1u << 20;
  if (*m < 1 || *m > kMaxShards)
    return {std::nullopt, "the shard count M must be between 1 and " + std::to_string(kMaxShards) + ", got '" + text + "'"};
  if (*k >= *m) return {std::nullopt, "the shard index K must be below M (0 <= K < M), got '" + text + "'"};
  return {ShardSpec{uint32_t(*k), uint32_t(*m)}, {}};
}

}  // namespace pv
