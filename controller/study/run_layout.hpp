#pragma once

#include <filesystem>
#include <string>

#include "controller/uses.hpp"

namespace gaitcoach::controller {

// Every path of a pipeline run folder (docs/pipeline.md), named once: the pipeline writes where
// these say, and the run report reads from the same places.
//   summary.json, gaitcoach.db, walks/<engine>/, cycles/<name>/, advice/advice.json,
//   demos/<name>/, policies/<engine>/, tuning/<label>/tune.json, evaluations/<label>/
//   (evaluation.json, trials/)
struct RunLayout {
  std::filesystem::path root;

  std::filesystem::path summary() const { return root / "summary.json"; }
  std::filesystem::path history_db() const { return root / "gaitcoach.db"; }
  std::filesystem::path walks(const std::string& engine) const { return root / "walks" / engine; }
  std::filesystem::path cycles() const { return root / "cycles"; }
  std::filesystem::path cycle(const std::string& name) const { return cycles() / name; }
  std::filesystem::path advice_dir() const { return root / "advice"; }
  std::filesystem::path advice() const { return advice_dir() / "advice.json"; }
  std::filesystem::path demos(const std::string& name) const { return root / "demos" / name; }
  std::filesystem::path policy(const std::string& engine) const {
    return root / "policies" / engine;
  }
  // What tune chose, and on which trials: tuning/<label>/tune.json.
  std::filesystem::path tuning(const std::string& label) const { return root / "tuning" / label; }
  std::filesystem::path evaluation(const std::string& label) const {
    return root / evaluation_relative(label);
  }
  // A policy's evaluation folder relative to the run, as summary.json's "evaluation" gives it.
  static std::string evaluation_relative(const std::string& label) {
    return "evaluations/" + label;
  }
};

}  // namespace gaitcoach::controller
