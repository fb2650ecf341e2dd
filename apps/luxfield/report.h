// The demo's HTML report: one self-contained page (inline style, no external resources) with
// its pictures beside it, and a script that checks on load that every image arrived and no
// error was raised, recording the outcome in <body data-report-check="..."> (read by the
// headless-Chromium test, scripts/check_report.sh).
#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

namespace luxfield::cli {

std::string htmlEscape(const std::string& s);

class Report {
 public:
  explicit Report(std::string title) : title_(std::move(title)) {}
  void section(const std::string& id, const std::string& title, const std::string& introHtml = "");
  void paragraph(const std::string& html);
  struct Picture {
    std::string file, caption;  // file relative to the report
  };
  // A row of pictures shown `width` CSS pixels wide each, with a caption under the row.
  void figure(const std::vector<Picture>& pictures, const std::string& caption, int width = 240);
  void table(const std::vector<std::string>& header,
             const std::vector<std::vector<std::string>>& rows, const std::string& caption = "");
  void write(const std::filesystem::path& file) const;  // atomic

 private:
  std::string title_, body_, toc_;
};

}  // namespace luxfield::cli
