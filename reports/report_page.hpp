#pragma once

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "reports/paired.hpp"
#include "reports/results.hpp"
#include "reports/stats.hpp"
#include "reports/uses.hpp"

namespace gaitcoach::reports {

// The report page of a run as plain data, and the two documents made from it: index.html
// (self-contained: inline style, no scripts, nothing fetched, figures linked by relative path)
// and summary.md. Files are named relative to the report folder.

struct ReportPolicyRow {
  std::string label;   // "zmp-open-loop"
  std::string policy;  // "open-loop"
  std::string engine;
  std::string trained_on;
  DistanceSummary summary;
  std::string paper;  // the paper's result for this policy; empty where the paper gives none
  Interval median;    // 95 % distribution-free interval of the median distance (cm)
  Interval finished;  // 95 % Wilson interval of the share of trials that finished
};

// One policy against the playback it changes, trial by trial on the same seeds
// (reports/paired.hpp).
struct ReportComparison {
  std::string candidate;  // a policy row's label: "zmp-closed-loop"
  std::string baseline;   // "zmp-advised"
  PairedComparison result;
  // The percentile bootstrap interval of the difference of the medians, candidate - baseline.
  BootstrapInterval median_difference;
};

struct ReportLink {
  std::string text;  // "data (CSV)"
  std::filesystem::path file;
};

struct ReportFigure {
  std::string section;  // the heading it is listed under, in order of first appearance
  std::string title;
  std::filesystem::path png;
  std::string caption;            // what it shows, in a sentence or three
  std::vector<ReportLink> links;  // its CSV, a video
};

struct ReportPage {
  std::string title = "gaitcoach stability report";
  std::string run_dir;
  std::vector<std::pair<std::string, std::string>> configuration;  // shown as a table
  std::string version;  // of the binary that drew the report
  std::string commit;
  double course_cm = 0.0;
  std::vector<ReportPolicyRow> policies;
  std::vector<ReportComparison> comparisons;  // shown under the summary when not empty
  std::vector<ReportFigure> figures;
  std::vector<std::string> notes;  // what the report left out and why
};

// The papers' published results beside ours, by policy name (the AAMAS paper: open-loop,
// hand-tuned, the learned sensor-joint policy; the RoboCup paper: advised, closed-loop).
std::string paper_result(const std::string& policy);

std::string report_html(const ReportPage& page);
std::string report_markdown(const ReportPage& page);

// Every file the page names (figures and links), relative to the page.
std::vector<std::filesystem::path> referenced_files(const ReportPage& page);

// Writes DIR/index.html and DIR/summary.md after checking that every file the page refers to
// exists in DIR: a page never links a missing picture. Throws InputError naming the first
// missing file, or for a page without policies.
void write_report_page(const std::filesystem::path& dir, const ReportPage& page);

}  // namespace gaitcoach::reports
