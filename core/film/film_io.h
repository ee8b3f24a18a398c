// Film <-> partial-film file, and the merge of the films of one render's
// shards. A partial film is a multi-channel OpenEXR image:
//   R, G, B                    the film's mean image (any EXR viewer shows it);
//   pv.<sum>.sum.{R,G,B,W}     each Kahan sum's running sum, float
//   pv.<sum>.c.{R,G,B,W}       and its compensation, float,
//                              for <sum> = half0, half1 (sum wL, sum w of the
//                              even / odd sample indices) and moments
//                              (sum wL^2, sum w^2): the film's bits, all of them;
//   pv.count                   the sample count, uint;
// and two header attributes: pathview.film_version (int) and
// pathview.metadata (a JSON string the caller writes: settings, scene, shard).
#pragma once

#include "film/film.h"
#include "film/image_io.h"

#include <string>
#include <vector>

namespace pv {

inline constexpr int kPartialFilmVersion = 1;

struct PartialFilm {
  Film film;
  std::string metadata;  // as given to write_partial_film
};

// Writes atomically (temporary file + rename); throws ImageError.
void write_partial_film(const std::string& path, const Film& film, const std::string& metadata);

// Throws ImageError naming the file: unreadable, truncated, not a partial
// film, or another format version.
PartialFilm read_partial_film(const std::string& path);

// The film of the union of disjoint sample sets: per pixel each Kahan sum's
// value (sum - c) added in double in the order given, then rounded once to
// float (compensation 0), and the counts added. One film comes back as it
// is, bit for bit. The films must have one size (else std::invalid_argument).
//
// Why not bit-identical to one render of all samples: that render's float
// Kahan sum depends on the order of its terms, which interleaves the shards.
// Instead every sum is within a few float ulps of the exact sum of its terms
// (all non-negative): Kahan's bound 2u + O(n u^2) (u = 2^-24) for the one
// render's sums and each shard's, plus one rounding each of sum - c and of the
// double total. The merged sums then differ from the one render's by at most
// about 8u = 2^-21 relatively (tests/test_shards.cpp checks this bound).
Film merge_films(const std::vector<const Film*>& films);

}  // namespace pv
