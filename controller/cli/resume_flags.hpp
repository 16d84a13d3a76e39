#pragma once

#include <memory>
#include <string>
#include <vector>

#include "controller/cli/args.hpp"
#include "controller/cli/uses.hpp"
#include "robot/io/run_journal.hpp"

namespace gaitcoach::cli {

// --resume, for a command whose run keeps a journal in its --out folder
// (robot/io/run_journal.hpp); `work` names what it keeps, e.g. "trials".
FlagSpec resume_flag(const std::string& work);

// The journal of the run in `out`, as --resume asks (a new one without it). The
// configuration it keeps and compares is every flag as it stands ("--NAME": the value, or the
// values of a repeatable flag; flags given no value and having no default left out), but
// --resume and the flags in `ignored`, which change nothing in the output (e.g. --threads).
// The configuration open_journal keeps: every flag as it stands but --resume and `ignored`.
nlohmann::json journal_config(const Args& args, const std::vector<std::string>& ignored);

std::unique_ptr<RunJournal> open_journal(const Args& args, const std::filesystem::path& out,
                                         const std::string& run_time,
                                         const std::vector<std::string>& ignored);

}  // namespace gaitcoach::cli
