/* SPDX-License-Identifier: MIT */
#pragma once
// What --matrix adds around the runs: where and when they ran (commit, date, machine) and
// the tables printed at the end, with the acceptance criteria checked on them.

#include <nlohmann/json.hpp>
#include <string>

namespace ctsamples {

// `git describe --always --dirty` of the source tree this program was built from, or
// "unknown" when that is not a git checkout or git is missing.
std::string sourceCommit();
std::string utcNow();                         // ISO 8601, seconds
nlohmann::ordered_json machineDescription();  // {"cpu": model name, "cores": n}

// Scene x system, each metric the mean over the seeds run (inside-geometry frames summed).
std::string matrixTable(const nlohmann::ordered_json& runs);
// The "done when" criteria for cinetrack, each met or missed with its numbers.
std::string criteriaReport(const nlohmann::ordered_json& runs);

}  // namespace ctsamples
