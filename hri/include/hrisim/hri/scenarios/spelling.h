// Suggestions for misspelt names (scenario keys, links, commands, scenario names).
#pragma once

#include <string>
#include <vector>

namespace hrisim::hri {

/// Edit distance (insertions, deletions, substitutions and swaps of neighbours) between a and b,
/// ignoring case.
int EditDistance(const std::string& a, const std::string& b);

/// The candidate closest to `word` by EditDistance when it is at most max(1, size / 3) edits away
/// and no other candidate is as close, else "".
std::string ClosestName(const std::string& word, const std::vector<std::string>& candidates);

/// " (did you mean 'NAME'?)" for ClosestName, or "" when there is none.
std::string DidYouMean(const std::string& word, const std::vector<std::string>& candidates);

}  // namespace hrisim::hri
