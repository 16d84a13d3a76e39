#include "controller/cli/resume_flags.hpp"

#include <algorithm>

#include "controller/cli/uses.hpp"

namespace gaitcoach::cli {

FlagSpec resume_flag(const std::string& work) {
  return {"resume", "",
          "go on with a run into the same --out that was killed: run only the " + work +
              " its journal (OUT/.resume/) lacks, then write the output as an uninterrupted run "
              "would; refused when a flag differs from the killed run's",
          ""};
}

nlohmann::json journal_config(const Args& args, const std::vector<std::string>& ignored) {
  nlohmann::json config = nlohmann::json::object();
  for (const auto& [name, values] : args.settings()) {
    if (name == "resume" || values.empty()) continue;
    if (std::find(ignored.begin(), ignored.end(), name) != ignored.end()) continue;
    config["--" + name] =
        values.size() == 1 ? nlohmann::json(values.front()) : nlohmann::json(values);
  }
  return config;
}

std::unique_ptr<RunJournal> open_journal(const Args& args, const std::filesystem::path& out,
                                         const std::string& run_time,
                                         const std::vector<std::string>& ignored) {
  return std::make_unique<RunJournal>(out, args.command(), journal_config(args, ignored), run_time,
                                      args.has("resume"));
}

}  // namespace gaitcoach::cli
