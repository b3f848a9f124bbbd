// Text for the live window's status line: a sentence broken at spaces into lines of at most `width`
// characters, so an operator reads a flagged frame's whole reason under the 3D view.
#pragma once

#include <cstddef>
#include <string>

namespace hullcap::app {

// Lines joined by '\n'. A word longer than `width` gets a line of its own; beyond `max_lines` lines
// the last one ends in "..." (max_lines >= 1, width >= 4).
std::string WrapWords(const std::string& text, std::size_t width, int max_lines);

}  // namespace hullcap::app
