// "Did you mean ...?": the nearest of the valid words to a misspelt one. Internal to config/.
#pragma once

#include <string>
#include <vector>

namespace alignd::config::detail {

// Optimal string alignment distance (Levenshtein plus adjacent transpositions), so that
// "serach" is one edit from "search".
std::size_t edit_distance(const std::string& a, const std::string& b);

// The candidate nearest to `word`, if it is close enough to be a plausible typo (at most a
// third of the word's length, and at least 1 edit allowed); else empty.
std::string nearest(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace alignd::config::detail
