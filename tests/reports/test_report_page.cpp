#include "reports/report_page.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>

#include "reports/paired.hpp"
#include "reports/run_figures.hpp"
#include "robot/error.hpp"
#include "robot/io/staging_dir.hpp"
#include "tests/support/test_support.hpp"
#include "tests/support/uses.hpp"

namespace gaitcoach {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;
using ::testing::Not;

ReportPolicyRow row(const std::string& label, const std::string& policy) {
  ReportPolicyRow r;
  r.label = label;
  r.policy = policy;
  r.engine = "zmp";
  r.summary.trials = 3;
  r.summary.median_cm = 120.0;
  r.summary.finished = 1;
  r.median = median_interval({100.0, 120.0, 140.0});
  r.finished = proportion_interval(1, 3);
  r.paper = paper_result(policy);
  return r;
}

// A page over two real figures written into `dir`.
ReportPage page_with_figures(const fs::path& dir) {
  ReportPage page;
  page.run_dir = "/runs/x";
  page.version = "0.1.0";
  page.commit = "abc123";
  page.policies = {row("zmp-open-loop", "open-loop"), row("advised", "advised")};
  AdviceRoundPoint r0{0, "", 0.0, "", 100.0, true};
  AdviceRoundPoint r1{1, "ScaleSwing", 0.8, "", 150.0, true};
  FigureData a = advice_rounds_figure({r0, r1}, "Advice rounds");
  write_figure(a, dir / "advice_rounds.png");
  TorsoPath p{0, 7, true, {0.0, 1.0}, {0.0, 50.0}, {0.0, 2.0}};
  FigureData b = torso_path_figure("open-loop", {p}, 200.0, "Torso path");
  write_figure(b, dir / "torso_path.png");
  page.figures = {
      {"Beyond", "Advice", "advice_rounds.png", "rounds <b>&</b>", {{"CSV", "advice_rounds.csv"}}},
      {"Beyond", "Paths", "torso_path.png", "paths", {{"CSV", "torso_path.csv"}}}};
  return page;
}

std::set<std::string> image_sources(const std::string& html) {
  std::set<std::string> out;
  const std::regex img("<img src=\"([^\"]+)\"");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), img); it != std::sregex_iterator();
       ++it) {
    out.insert((*it)[1]);
  }
  return out;
}

std::set<std::string> pngs_in(const fs::path& dir) {
  std::set<std::string> out;
  for (const auto& e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".png") out.insert(e.path().filename().string());
  }
  return out;
}

TEST(ReportPage, ListsEveryFigureFileThatExistsAndNoOther) {
  const fs::path dir = testing::temp_dir("report-page");
  const ReportPage page = page_with_figures(dir);
  write_report_page(dir, page);
  const std::string html = testing::read_file(dir / "index.html");
  EXPECT_EQ(image_sources(html), pngs_in(dir));
  const std::string md = testing::read_file(dir / "summary.md");
  for (const auto& png : pngs_in(dir)) EXPECT_THAT(md, HasSubstr("](" + png + ")"));
  EXPECT_THAT(html, HasSubstr("href=\"advice_rounds.csv\""));
}

TEST(ReportPage, OpensFromDiskWithoutScriptsOrNetwork) {
  const fs::path dir = testing::temp_dir("report-page-offline");
  write_report_page(dir, page_with_figures(dir));
  const std::string html = testing::read_file(dir / "index.html");
  EXPECT_THAT(html, Not(HasSubstr("<script")));
  EXPECT_THAT(html, Not(HasSubstr("http://")));
  EXPECT_THAT(html, Not(HasSubstr("https://")));
  EXPECT_THAT(html, Not(HasSubstr("src=\"/")));                     // relative links only
  EXPECT_THAT(html, HasSubstr("rounds &lt;b&gt;&amp;&lt;/b&gt;"));  // captions are escaped
}

TEST(ReportPage, SummaryTableHasOurNumbersAndThePapersBeside) {
  const fs::path dir = testing::temp_dir("report-page-table");
  write_report_page(dir, page_with_figures(dir));
  const std::string md = testing::read_file(dir / "summary.md");
  EXPECT_THAT(md,
              HasSubstr("| zmp-open-loop (open-loop) | zmp | - | 3 | 120.0 | 100.0 to 140.0 |"));
  // The share finished with its Wilson interval, and the reader told that three trials give no
  // 95 % interval of the median.
  const Interval share = proportion_interval(1, 3);
  char finished[64];
  std::snprintf(finished, sizeof finished, "| 1/3 | %.0f to %.0f %% |", 100.0 * share.low,
                100.0 * share.high);
  EXPECT_THAT(md, HasSubstr(finished));
  EXPECT_THAT(md, HasSubstr("Too few trials for a 95 % interval of the median in zmp-open-loop, "
                            "advised: the interval shown is the whole range."));
  EXPECT_THAT(md, HasSubstr("max 327 cm"));
  EXPECT_THAT(md, HasSubstr("course end once"));
  EXPECT_THAT(md, HasSubstr("abc123"));
  EXPECT_THAT(paper_result("hand-tuned"), HasSubstr("689"));
  EXPECT_THAT(paper_result("sensor-joint"), HasSubstr("956"));
  EXPECT_THAT(paper_result("closed-loop"), HasSubstr("several times"));
  EXPECT_EQ(paper_result("something-new"), "");
}

TEST(ReportPage, PairedComparisonsAreTabledWithTheirTestsWhenGiven) {
  const fs::path dir = testing::temp_dir("report-page-paired");
  ReportPage page = page_with_figures(dir);
  write_report_page(dir, page);
  EXPECT_THAT(testing::read_file(dir / "summary.md"), Not(HasSubstr("same seeds")));
  EXPECT_THAT(testing::read_file(dir / "index.html"), Not(HasSubstr("same seeds")));

  std::vector<TrialResult> open_loop;
  std::vector<TrialResult> advised;
  for (int i = 0; i < 10; ++i) {
    TrialResult a;
    a.seed = 1001 + i;
    a.distance_cm = 50.0 + i;
    a.fell = true;
    TrialResult b = a;
    b.distance_cm = i < 9 ? 1130.0 : 20.0;  // nine further, one shorter
    b.fell = i == 9;
    open_loop.push_back(a);
    advised.push_back(b);
  }
  const PairedComparison c = compare_paired(open_loop, advised, kDefaultTieCm, 1130.0);
  const BootstrapInterval b = bootstrap_median_difference(c, 2000);
  page.comparisons = {{"advised", "zmp-open-loop", c, b}};
  write_report_page(dir, page);
  const std::string md = testing::read_file(dir / "summary.md");
  EXPECT_THAT(
      md, HasSubstr("| advised | zmp-open-loop | 10 | " + std::string("54.5 -> 1130.0") + " | "));
  char difference[96];
  std::snprintf(difference, sizeof difference, "| %+.1f (%+.1f to %+.1f) | 9 | 1 | 0 | ",
                b.estimate_cm, b.low_cm, b.high_cm);
  EXPECT_THAT(md, HasSubstr(difference + format_p(c.distance.p_two_sided) + " | 0 -> 9 | " +
                            format_p(c.finishing.p_two_sided) + " |"));
  EXPECT_THAT(md, HasSubstr("bootstrap interval over the pairs (2000 resamples)"));
  // The reader is told how lopsided ten pairs must be: the smallest k with p < 0.05.
  int needed = 10;
  while (needed > 0 && sign_test(needed - 1, 10).p_two_sided < 0.05) --needed;
  EXPECT_THAT(md, HasSubstr("If all 10 pairs differ, p < 0.05 needs " + std::to_string(needed) +
                            " of them"));
  const std::string html = testing::read_file(dir / "index.html");
  EXPECT_THAT(html, HasSubstr("<td class=\"l\">advised</td><td class=\"l\">zmp-open-loop</td>"));
  EXPECT_THAT(html, HasSubstr("54.5 &rarr; 1130.0"));
}

TEST(ReportPage, AMissingFigureFileIsAnErrorAndNoPageIsWritten) {
  const fs::path dir = testing::temp_dir("report-page-missing");
  ReportPage page = page_with_figures(dir);
  page.figures.push_back({"Beyond", "Ghost", "ghost.png", "not drawn", {}});
  try {
    write_report_page(dir, page);
    FAIL() << "a page linking a missing file was written";
  } catch (const InputError& e) {
    EXPECT_THAT(e.what(), HasSubstr("ghost.png"));
  }
  EXPECT_FALSE(fs::exists(dir / "index.html"));
  EXPECT_FALSE(fs::exists(dir / "summary.md"));
}

TEST(StagingDir, NothingAppearsUntilCommitAndAFailureLeavesTheOldFolder) {
  const fs::path base = testing::temp_dir("staging");
  const fs::path out = base / "report";
  {
    StagingDir s(out);
    EXPECT_TRUE(fs::is_directory(s.path()));
    EXPECT_FALSE(fs::exists(out));
  }
  EXPECT_TRUE(fs::is_empty(base)) << "an abandoned staging directory is removed";
  {
    StagingDir s(out);
    std::ofstream(s.path() / "index.html") << "one";
    s.commit();
  }
  EXPECT_EQ(testing::read_file(out / "index.html"), "one");
  {
    StagingDir s(out);
    std::ofstream(s.path() / "index.html") << "two";
  }
  EXPECT_EQ(testing::read_file(out / "index.html"), "one") << "the old report survives";
  {
    StagingDir s(out);
    std::ofstream(s.path() / "index.html") << "three";
    s.commit();
  }
  EXPECT_EQ(testing::read_file(out / "index.html"), "three");
  EXPECT_EQ(std::distance(fs::directory_iterator(base), fs::directory_iterator{}), 1);
}

}  // namespace
}  // namespace gaitcoach
