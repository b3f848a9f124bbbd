#include "studio_app/live_window/wrap_words.h"

#include <algorithm>
#include <sstream>
#include <vector>

namespace hullcap::app {

std::string WrapWords(const std::string& text, std::size_t width, int max_lines) {
  width = std::max<std::size_t>(width, 4);
  max_lines = std::max(max_lines, 1);
  std::vector<std::string> lines;
  std::istringstream words(text);
  std::string word, line;
  while (words >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > width) {
      lines.push_back(line);
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  if (!line.empty()) lines.push_back(line);
  if (int(lines.size()) > max_lines) {
    lines.resize(std::size_t(max_lines));
    std::string& last = lines.back();
    // Whole words dropped to make room for the dots; a single word too long is cut.
    while (last.size() + 3 > width) {
      const std::size_t space = last.rfind(' ');
      if (space == std::string::npos) {
        last.resize(width - 3);
        break;
      }
      last.resize(space);
    }
    last += "...";
  }
  std::string out;
  for (const std::string& l : lines) out += (out.empty() ? "" : "\n") + l;
  return out;
}

}  // namespace hullcap::app
