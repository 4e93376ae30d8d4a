// cli_checks.cpp — whole-list checks of the `unirelo` command line (cli_checks.hpp).
#include "trainer/cli_checks.hpp"

#include <map>
#include <stdexcept>

namespace trainer {

void refuse_repeated_overrides(const std::vector<std::string>& sets) {
  std::map<std::string, std::string> seen;  // key → the first "key=value"
  for (const auto& s : sets) {
    const auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0) continue;  // apply_override reports the malformed ones
    const std::string key = s.substr(0, eq);
    const auto [it, fresh] = seen.emplace(key, s);
    if (!fresh)
      throw std::invalid_argument("--set " + key + " is given twice (" + it->second + " and " + s +
                                  "); give each key once");
  }
}

}  // namespace trainer
