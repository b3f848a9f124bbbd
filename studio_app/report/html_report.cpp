#include "studio_app/report/html_report.h"

#include "common/atomic_file.h"

#include <sstream>

namespace hullcap::report {

std::string HtmlEscape(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string RenderHtml(const HtmlPage& page) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html><head><meta charset=\"utf-8\"><title>" << HtmlEscape(page.title) << "</title>\n"
    << "<style>body{font-family:sans-serif;margin:2em;max-width:1400px}table{border-collapse:collapse;margin:1em 0}"
       "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}th{background:#eee}"
       "figure{display:inline-block;margin:0.5em}img{max-width:640px;border:1px solid #ccc}</style></head><body>\n";
  h << "<h1>" << HtmlEscape(page.title) << "</h1>\n";
  for (const HtmlSection& s : page.sections) {
    h << "<h2>" << HtmlEscape(s.title) << "</h2>\n";
    for (const std::string& p : s.paragraphs) h << "<p>" << HtmlEscape(p) << "</p>\n";
    for (const HtmlTable& t : s.tables) {
      h << "<table>";
      if (!t.caption.empty()) h << "<caption>" << HtmlEscape(t.caption) << "</caption>";
      h << "<tr>";
      for (const std::string& c : t.header) h << "<th>" << HtmlEscape(c) << "</th>";
      h << "</tr>\n";
      for (const auto& row : t.rows) {
        h << "<tr>";
        for (const std::string& c : row) h << "<td>" << HtmlEscape(c) << "</td>";
        h << "</tr>\n";
      }
      h << "</table>\n";
    }
    for (const auto& img : s.images)
      h << "<figure><a href=\"" << HtmlEscape(img.first) << "\"><img src=\"" << HtmlEscape(img.first)
        << "\"></a><figcaption>" << HtmlEscape(img.second) << "</figcaption></figure>\n";
  }
  h << "</body></html>\n";
  return h.str();
}

void WriteHtml(const HtmlPage& page, const std::string& path) { WriteFileAtomically(path, RenderHtml(page)); }

}  // namespace hullcap::report
