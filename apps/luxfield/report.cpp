#include "report.h"

#include <fmt/format.h>

#include "luxfield/util/fileio.h"

namespace luxfield::cli {

std::string htmlEscape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '&':
        o += "&amp;";
        break;
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '"':
        o += "&quot;";
        break;
      default:
        o += c;
    }
  }
  return o;
}

void Report::section(const std::string& id, const std::string& title,
                     const std::string& introHtml) {
  toc_ += fmt::format("<li><a href=\"#{}\">{}</a></li>\n", id, htmlEscape(title));
  body_ += fmt::format("<section id=\"{}\">\n<h2>{}</h2>\n", id, htmlEscape(title));
  if (!introHtml.empty()) body_ += "<p>" + introHtml + "</p>\n";
  body_ += "</section>\n";
}

void Report::paragraph(const std::string& html) { body_ += "<p>" + html + "</p>\n"; }

void Report::figure(const std::vector<Picture>& pictures, const std::string& caption, int width) {
  body_ += "<figure><div class=\"row\">\n";
  for (const Picture& p : pictures)
    body_ += fmt::format(
        "<div class=\"pic\"><a href=\"{0}\"><img src=\"{0}\" alt=\"{1}\" style=\"width:{2}px\"></a>"
        "<div class=\"sub\">{1}</div></div>\n",
        htmlEscape(p.file), htmlEscape(p.caption), width);
  body_ += "</div>";
  if (!caption.empty()) body_ += "<figcaption>" + caption + "</figcaption>";
  body_ += "</figure>\n";
}

void Report::table(const std::vector<std::string>& header,
                   const std::vector<std::vector<std::string>>& rows, const std::string& caption) {
  body_ += "<table>";
  if (!caption.empty()) body_ += "<caption>" + caption + "</caption>";
  body_ += "<tr>";
  for (const std::string& h : header) body_ += "<th>" + htmlEscape(h) + "</th>";
  body_ += "</tr>\n";
  for (const auto& r : rows) {
    body_ += "<tr>";
    for (const std::string& c : r) body_ += "<td>" + htmlEscape(c) + "</td>";
    body_ += "</tr>\n";
  }
  body_ += "</table>\n";
}

void Report::write(const std::filesystem::path& file) const {
  constexpr const char* kStyle = R"css(
body { font-family: "DejaVu Sans", sans-serif; max-width: 1200px; margin: 2em auto; padding: 0 1em; color: #222; line-height: 1.45; }
h1 { font-size: 1.8em; } h2 { border-bottom: 1px solid #ccc; padding-bottom: .2em; margin-top: 2em; }
figure { margin: 1em 0; } .row { display: flex; flex-wrap: wrap; gap: 10px; }
.pic { text-align: center; } .pic img { display: block; image-rendering: pixelated; background: #000; }
.sub { font-size: .85em; color: #555; max-width: 320px; } figcaption { font-size: .9em; color: #444; margin-top: .4em; }
table { border-collapse: collapse; margin: 1em 0; font-size: .92em; } caption { text-align: left; color: #444; padding-bottom: .3em; }
th, td { border: 1px solid #bbb; padding: .25em .6em; text-align: left; } th { background: #eee; }
nav ol { columns: 2; } code { background: #f3f3f3; padding: 0 .2em; }
)css";
  // Every image must have loaded (complete, with a size) and no script or resource error seen.
  constexpr const char* kCheck = R"js(
(function () {
  var errors = [];
  window.addEventListener('error', function (e) {
    errors.push(e.target && e.target.src ? 'resource ' + e.target.getAttribute('src') : 'script ' + e.message);
  }, true);
  window.addEventListener('load', function () {
    var missing = [];
    for (var i = 0; i < document.images.length; ++i) {
      var im = document.images[i];
      if (!(im.complete && im.naturalWidth > 0)) missing.push(im.getAttribute('src'));
    }
    var status = missing.length ? 'missing: ' + missing.join(', ') : (errors.length ? 'errors: ' + errors.join('; ') : 'ok');
    document.body.setAttribute('data-report-check', status);
    document.body.setAttribute('data-report-images', String(document.images.length));
  });
})();
)js";
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>" +
                     htmlEscape(title_) + "</title>\n<style>" + kStyle + "</style>\n<script>" +
                     kCheck + "</script>\n</head>\n<body>\n<h1>" + htmlEscape(title_) +
                     "</h1>\n<nav><ol>\n" + toc_ + "</ol></nav>\n" + body_ + "</body></html>\n";
  writeTextFileAtomic(file, html);
}

}  // namespace luxfield::cli
