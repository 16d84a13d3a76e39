#include "reports/report_page.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <sstream>

#include "reports/uses.hpp"
#include "robot/error.hpp"
#include "robot/io/atomic_write.hpp"

namespace gaitcoach::reports {
namespace {

std::string html_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

// A relative path as a URL: each segment percent-encoded where it is not a plain character.
std::string url_of(const std::filesystem::path& p) {
  std::string out;
  for (unsigned char c : p.generic_string()) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '/' || c == '~') {
      out += static_cast<char>(c);
    } else {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    }
  }
  return out;
}

std::string md_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') out += "\\";
    out += c;
  }
  return out;
}

std::string cm(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string anchor(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::isalnum(static_cast<unsigned char>(c))) {
      out += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    } else if (!out.empty() && out.back() != '-') {
      out += '-';
    }
  }
  while (!out.empty() && out.back() == '-') out.pop_back();
  return out.empty() ? "section" : out;
}

std::vector<std::string> sections_of(const ReportPage& page) {
  std::vector<std::string> sections;
  for (const auto& f : page.figures) {
    if (std::find(sections.begin(), sections.end(), f.section) == sections.end()) {
      sections.push_back(f.section);
    }
  }
  return sections;
}

std::string ratio(const std::optional<double>& r) {
  if (!r) return "-";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", *r);
  return buf;
}

// "312.0 to 455.5": a median's interval, in cm.
std::string median_range(const Interval& i) {
  return cm(i.low) + " to " + cm(i.high);
}

// "14 to 31 %": a share's interval.
std::string share_range(const Interval& i) {
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.0f to %.0f %%", 100.0 * i.low, 100.0 * i.high);
  return buf;
}

// "+12.5 (-3.0 to +40.0)": the difference of the medians and its bootstrap interval.
std::string difference(const BootstrapInterval& b) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "%+.1f (%+.1f to %+.1f)", b.estimate_cm, b.low_cm, b.high_cm);
  return buf;
}

// How the summary's intervals are made, and where a row's falls short of its level.
std::string intervals_note(const ReportPage& page) {
  std::string note =
      "Intervals at 95 %: the median's between two order statistics (distribution-free, from "
      "the binomial), the share finished Wilson's.";
  std::vector<std::string> short_rows;
  for (const auto& p : page.policies) {
    if (p.median.coverage < p.median.level) short_rows.push_back(p.label);
  }
  if (!short_rows.empty()) {
    std::string list;
    for (const auto& l : short_rows) list += (list.empty() ? "" : ", ") + l;
    note += " Too few trials for a 95 % interval of the median in " + list +
            ": the interval shown is the whole range.";
  }
  return note;
}

// What the paired table's reader needs to weigh it: how lopsided n pairs must be before the
// sign test calls them a difference at the 5 % level.
std::string comparisons_note(const ReportPage& page) {
  std::string note =
      "Each policy against the playback it changes (the advised walk against the open-loop "
      "cycle), trial by trial on the same seeds: a seed fixes the trial's world, so a pair is one "
      "robot on one floor under the two policies. Further / shorter: by at least " +
      cm(page.comparisons.front().result.tie_cm) +
      " cm, one step of the walk; closer pairs are tied. p: the exact sign test over the untied "
      "pairs and the exact McNemar test over the trials only one of the two finished, both "
      "two-sided. Median difference: the candidate's median less the baseline's, with a 95 % "
      "percentile bootstrap interval over the pairs (" +
      std::to_string(page.comparisons.front().median_difference.resamples) + " resamples).";
  std::vector<int> sizes;
  for (const auto& c : page.comparisons) {
    if (std::find(sizes.begin(), sizes.end(), c.result.pairs) == sizes.end()) {
      sizes.push_back(c.result.pairs);
    }
  }
  for (const int n : sizes) {
    for (int k = n; k >= 0; --k) {
      if (sign_test(k, n).p_two_sided >= 0.05) {
        note += k < n ? " If all " + std::to_string(n) + " pairs differ, p < 0.05 needs " +
                            std::to_string(k + 1) + " of them on one side."
                      : " With " + std::to_string(n) +
                            " pairs the sign test cannot reach p < 0.05 whatever they show.";
        break;
      }
    }
  }
  return note;
}

const char* kStyle = R"(body{font-family:-apple-system,"Segoe UI",Helvetica,Arial,sans-serif;
max-width:1120px;margin:24px auto;padding:0 16px;color:#222;line-height:1.45}
h1{font-size:1.7em;margin-bottom:.2em}h2{margin-top:1.8em;border-bottom:1px solid #ddd;
padding-bottom:.2em}h3{margin-bottom:.3em}table{border-collapse:collapse;margin:.6em 0}
th,td{border:1px solid #ccc;padding:4px 9px;text-align:right}th{background:#f2f2f2}
td.l,th.l{text-align:left}figure{margin:1.2em 0 2em 0}figure img{max-width:100%;height:auto;
border:1px solid #e3e3e3}figcaption{margin-top:.4em;color:#333}.meta{color:#555}
.links a{margin-right:1em}nav ul{columns:2}code{background:#f4f4f4;padding:0 3px})";

}  // namespace

std::string paper_result(const std::string& policy) {
  if (policy == "open-loop") return "AAMAS paper, 20 runs: max 327 cm";
  if (policy == "hand-tuned") return "AAMAS paper, 20 runs: max 689 cm";
  if (policy == "sensor-joint") return "AAMAS paper (learned policy), 20 runs: max 956 cm";
  if (policy == "advised") return "RoboCup paper, 10 runs: reached the 1130 cm course end once";
  if (policy == "closed-loop") {
    return "RoboCup paper, 10 runs: reached the 1130 cm course end several times";
  }
  return "";
}

std::vector<std::filesystem::path> referenced_files(const ReportPage& page) {
  std::vector<std::filesystem::path> files;
  for (const auto& f : page.figures) {
    files.push_back(f.png);
    for (const auto& l : f.links) files.push_back(l.file);
  }
  return files;
}

std::string report_html(const ReportPage& page) {
  std::ostringstream h;
  h << "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
    << "<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n"
    << "<title>" << html_escape(page.title) << "</title>\n<style>" << kStyle << "</style>\n"
    << "</head>\n<body>\n<h1>" << html_escape(page.title) << "</h1>\n";
  h << "<p class=\"meta\">Run <code>" << html_escape(page.run_dir) << "</code>. Drawn by gaitcoach "
    << html_escape(page.version) << " (commit <code>" << html_escape(page.commit)
    << "</code>).</p>\n";

  const auto sections = sections_of(page);
  h << "<nav><ul>\n<li><a href=\"#summary\">Distance before falling: summary</a></li>\n";
  for (const auto& s : sections) {
    h << "<li><a href=\"#" << anchor(s) << "\">" << html_escape(s) << "</a></li>\n";
  }
  h << "<li><a href=\"#configuration\">Configuration</a></li>\n</ul></nav>\n";

  h << "<h2 id=\"summary\">Distance before falling: summary</h2>\n<table>\n<tr>"
    << "<th class=\"l\">policy</th><th class=\"l\">engine</th><th class=\"l\">trained on</th>"
    << "<th>trials</th><th>median (cm)</th><th>95 % interval (cm)</th><th>q1 (cm)</th>"
    << "<th>q3 (cm)</th><th>min (cm)</th><th>max (cm)</th><th>finished</th>"
    << "<th>95 % interval</th><th class=\"l\">the paper</th></tr>\n";
  for (const auto& p : page.policies) {
    const DistanceSummary& s = p.summary;
    h << "<tr><td class=\"l\">" << html_escape(p.label)
      << (p.label != p.policy ? " <span class=\"meta\">(" + html_escape(p.policy) + ")</span>" : "")
      << "</td><td class=\"l\">" << html_escape(p.engine.empty() ? "-" : p.engine)
      << "</td><td class=\"l\">" << html_escape(p.trained_on.empty() ? "-" : p.trained_on)
      << "</td><td>" << s.trials << "</td><td>" << cm(s.median_cm) << "</td><td>"
      << median_range(p.median) << "</td><td>" << cm(s.q1_cm) << "</td><td>" << cm(s.q3_cm)
      << "</td><td>" << cm(s.min_cm) << "</td><td>" << cm(s.max_cm) << "</td><td>" << s.finished
      << "/" << s.trials << "</td><td>" << share_range(p.finished) << "</td><td class=\"l\">"
      << html_escape(p.paper.empty() ? "-" : p.paper) << "</td></tr>\n";
  }
  h << "</table>\n";
  if (page.course_cm > 0.0) {
    h << "<p class=\"meta\">Course: " << cm(page.course_cm)
      << " cm; a trial that reaches it counts as finished, with the course length as its "
         "distance. Quartiles by linear interpolation (type 7). "
      << html_escape(intervals_note(page))
      << " The papers' results are from the real Nao on a 1130 cm field.</p>\n";
  }
  if (!page.comparisons.empty()) {
    h << "<h3 id=\"paired\">Trial by trial on the same seeds</h3>\n<table>\n<tr>"
      << "<th class=\"l\">policy</th><th class=\"l\">against</th><th>pairs</th>"
      << "<th>median (cm)</th><th>ratio</th><th>median difference (cm), 95 %</th>"
      << "<th>further</th><th>shorter</th><th>tied</th>"
      << "<th>sign test p</th><th>finished</th><th>McNemar p</th></tr>\n";
    for (const auto& c : page.comparisons) {
      const PairedComparison& r = c.result;
      h << "<tr><td class=\"l\">" << html_escape(c.candidate) << "</td><td class=\"l\">"
        << html_escape(c.baseline) << "</td><td>" << r.pairs << "</td><td>"
        << cm(r.median_baseline_cm) << " &rarr; " << cm(r.median_candidate_cm) << "</td><td>"
        << ratio(r.median_ratio) << "</td><td>" << difference(c.median_difference) << "</td><td>"
        << r.further << "</td><td>" << r.shorter << "</td><td>" << r.tied << "</td><td>"
        << html_escape(format_p(r.distance.p_two_sided)) << "</td><td>" << r.finished_baseline
        << " &rarr; " << r.finished_candidate << "</td><td>"
        << html_escape(format_p(r.finishing.p_two_sided)) << "</td></tr>\n";
    }
    h << "</table>\n<p class=\"meta\">" << html_escape(comparisons_note(page)) << "</p>\n";
  }

  for (const auto& s : sections) {
    h << "<h2 id=\"" << anchor(s) << "\">" << html_escape(s) << "</h2>\n";
    for (const auto& f : page.figures) {
      if (f.section != s) continue;
      h << "<figure>\n<h3>" << html_escape(f.title) << "</h3>\n<a href=\"" << url_of(f.png)
        << "\"><img src=\"" << url_of(f.png) << "\" alt=\"" << html_escape(f.title)
        << "\"></a>\n<figcaption>" << html_escape(f.caption);
      if (!f.links.empty()) {
        h << "<br><span class=\"links\">";
        for (const auto& l : f.links) {
          h << "<a href=\"" << url_of(l.file) << "\">" << html_escape(l.text) << "</a>";
        }
        h << "</span>";
      }
      h << "</figcaption>\n</figure>\n";
    }
  }

  h << "<h2 id=\"configuration\">Configuration</h2>\n<table>\n";
  for (const auto& [k, v] : page.configuration) {
    h << "<tr><th class=\"l\">" << html_escape(k) << "</th><td class=\"l\">" << html_escape(v)
      << "</td></tr>\n";
  }
  h << "<tr><th class=\"l\">report drawn by</th><td class=\"l\">gaitcoach "
    << html_escape(page.version) << ", commit " << html_escape(page.commit) << "</td></tr>\n"
    << "</table>\n";
  if (!page.notes.empty()) {
    h << "<h3>Left out of this report</h3>\n<ul>\n";
    for (const auto& n : page.notes) h << "<li>" << html_escape(n) << "</li>\n";
    h << "</ul>\n";
  }
  h << "</body>\n</html>\n";
  return h.str();
}

std::string report_markdown(const ReportPage& page) {
  std::ostringstream md;
  md << "# " << page.title << "\n\n"
     << "Run `" << page.run_dir << "`. Drawn by gaitcoach " << page.version << " (commit "
     << page.commit << ").\n\n";
  md << "## Distance before falling\n\n"
     << "| policy | engine | trained on | trials | median (cm) | 95 % interval (cm) | q1 (cm) | "
        "q3 (cm) | min (cm) | max (cm) | finished | 95 % interval | the paper |\n"
     << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const auto& p : page.policies) {
    const DistanceSummary& s = p.summary;
    md << "| " << md_escape(p.label)
       << (p.label != p.policy ? " (" + md_escape(p.policy) + ")" : "") << " | "
       << md_escape(p.engine.empty() ? "-" : p.engine) << " | "
       << md_escape(p.trained_on.empty() ? "-" : p.trained_on) << " | " << s.trials << " | "
       << cm(s.median_cm) << " | " << median_range(p.median) << " | " << cm(s.q1_cm) << " | "
       << cm(s.q3_cm) << " | " << cm(s.min_cm) << " | " << cm(s.max_cm) << " | " << s.finished
       << "/" << s.trials << " | " << share_range(p.finished) << " | "
       << md_escape(p.paper.empty() ? "-" : p.paper) << " |\n";
  }
  if (page.course_cm > 0.0) md << "\nCourse: " << cm(page.course_cm) << " cm.\n";
  md << "\n" << intervals_note(page) << "\n";
  if (!page.comparisons.empty()) {
    md << "\n### Trial by trial on the same seeds\n\n"
       << "| policy | against | pairs | median (cm) | ratio | median difference (cm), 95 % "
       << "| further | shorter | tied | sign test p | finished | McNemar p |\n"
       << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const auto& c : page.comparisons) {
      const PairedComparison& r = c.result;
      md << "| " << md_escape(c.candidate) << " | " << md_escape(c.baseline) << " | " << r.pairs
         << " | " << cm(r.median_baseline_cm) << " -> " << cm(r.median_candidate_cm) << " | "
         << ratio(r.median_ratio) << " | " << difference(c.median_difference) << " | " << r.further
         << " | " << r.shorter << " | " << r.tied << " | " << format_p(r.distance.p_two_sided)
         << " | " << r.finished_baseline << " -> " << r.finished_candidate << " | "
         << format_p(r.finishing.p_two_sided) << " |\n";
    }
    md << "\n" << comparisons_note(page) << "\n";
  }
  for (const auto& s : sections_of(page)) {
    md << "\n## " << s << "\n";
    for (const auto& f : page.figures) {
      if (f.section != s) continue;
      md << "\n### " << f.title << "\n\n![" << f.title << "](" << url_of(f.png) << ")\n\n"
         << f.caption << "\n";
      if (!f.links.empty()) {
        md << "\n";
        for (const auto& l : f.links) md << "[" << l.text << "](" << url_of(l.file) << ") ";
        md << "\n";
      }
    }
  }
  md << "\n## Configuration\n\n| | |\n|---|---|\n";
  for (const auto& [k, v] : page.configuration)
    md << "| " << md_escape(k) << " | " << md_escape(v) << " |\n";
  md << "| report drawn by | gaitcoach " << page.version << ", commit " << page.commit << " |\n";
  if (!page.notes.empty()) {
    md << "\n### Left out of this report\n\n";
    for (const auto& n : page.notes) md << "- " << n << "\n";
  }
  return md.str();
}

void write_report_page(const std::filesystem::path& dir, const ReportPage& page) {
  if (page.policies.empty()) throw InputError("report page: no policies to report");
  for (const auto& f : referenced_files(page)) {
    if (f.empty() || f.is_absolute()) {
      throw InputError("report page: '" + f.string() + "' is not a path inside the report");
    }
    if (!std::filesystem::is_regular_file(dir / f)) {
      throw InputError("report page: '" + (dir / f).string() +
                       "' does not exist; the page would show a broken link");
    }
  }
  write_file_atomic(dir / "index.html", report_html(page));
  write_file_atomic(dir / "summary.md", report_markdown(page));
}

}  // namespace gaitcoach::reports
