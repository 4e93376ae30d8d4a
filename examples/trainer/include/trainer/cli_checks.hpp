// trainer/cli_checks.hpp — checks of the `unirelo` command line that no single option can make on
// its own (they look at the whole list a repeatable option collected).
#pragma once

#include <string>
#include <vector>

namespace trainer {

/// Refuses a `--set` list that gives one key twice ("the last one wins" would hide a typo in a
/// long command line). @throws std::invalid_argument naming the key and both settings.
void refuse_repeated_overrides(const std::vector<std::string>& sets);

}  // namespace trainer
