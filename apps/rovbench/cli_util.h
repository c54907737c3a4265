// Parsing shared by the subcommands: comma-separated numbers and name=value lists, with messages
// that name the flag and the offending entry.
#pragma once

#include <set>
#include <string>
#include <vector>

#include "rovbench/model/types.h"

namespace rovbench::cli {

/// "1,2.5,-3" -> {1, 2.5, -3}; InputError "FLAG: 'x' is not a finite number (entry k of '...')".
std::vector<double> ParseNumbers(const std::string& text, const std::string& flag);

/// The same, required to have `n` entries (`what` says what they are, e.g. "thrusters").
VecX ParseVector(const std::string& text, const std::string& flag, int n, const std::string& what);

/// "u=0.1,psi=1.57" over the 12 state names x..r -> a 12-vector (unnamed entries 0); `named`
/// receives the names given. InputError for unknown or repeated names and non-finite values.
Vec12 ParseNamedStates(const std::string& text, const std::string& flag,
                       std::set<std::string>* named = nullptr);

/// "pid-p,mpc" -> {"pid-p", "mpc"} (blanks around each trimmed); InputError "FLAG: empty entry in
/// '...'" for an empty one.
std::vector<std::string> SplitNames(const std::string& text, const std::string& flag);

/// Each warning on stderr as "rovbench: warning: ...".
void PrintWarnings(const std::vector<std::string>& warnings);

}  // namespace rovbench::cli
