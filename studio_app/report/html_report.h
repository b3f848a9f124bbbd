// A static HTML page that links a report's pictures and tables: no scripts, opens anywhere.
#pragma once

#include <string>
#include <utility>
#include <vector>

namespace hullcap::report {

struct HtmlTable {
  std::string caption;
  std::vector<std::string> header;
  std::vector<std::vector<std::string>> rows;
};

struct HtmlSection {
  std::string title;
  std::vector<std::string> paragraphs;
  std::vector<HtmlTable> tables;
  std::vector<std::pair<std::string, std::string>> images;  // (relative path, caption)
};

struct HtmlPage {
  std::string title;
  std::vector<HtmlSection> sections;
};

std::string HtmlEscape(const std::string& text);
std::string RenderHtml(const HtmlPage& page);
// Writes the page atomically; throws InputError naming the file on failure.
void WriteHtml(const HtmlPage& page, const std::string& path);

}  // namespace hullcap::report
