// tables.hpp (eval-internal) — Table II / Table III layouts (Markdown and CSV) from over-seed stats.
#pragma once

#include <string>
#include <vector>

#include "unirelo/metrics.hpp"

namespace unirelo::eval {

using Stats = unirelo::SummaryStats<double>;

/// Table II: rows = methods, column groups = terrains, each SR [%], TTS [s], TTF [s] (mean ± std).
struct Table2 {
  std::vector<std::string> terrains;           ///< terrain keys ("flat", "gravel", "slope10", "slope15").
  std::vector<std::string> rows;               ///< method / policy labels.
  std::vector<std::vector<Stats>> cells;       ///< [row][terrain].
};

/// Table III: row groups = postures, rows = variants, column groups = terrains, each RTSR [%],
/// ASM [cm], CTE [-].
struct Table3 {
  std::vector<std::string> terrains;
  std::vector<std::string> postures;           ///< "prone", "supine", "side" (row groups).
  std::vector<std::string> rows;
  std::vector<std::vector<std::vector<Stats>>> cells;  ///< [posture][row][terrain].
};

/// "Flat", "Gravel", "Slope 10°", "Slope 15°" (anything else verbatim).
[[nodiscard]] std::string terrain_title(const std::string& key);

[[nodiscard]] std::string table2_markdown(const Table2& t);
[[nodiscard]] std::string table2_csv(const Table2& t);
[[nodiscard]] std::string table3_markdown(const Table3& t);
[[nodiscard]] std::string table3_csv(const Table3& t);
/// LaTeX (booktabs) in the paper's layout: \multicolumn terrain groups, cells $m_{\pm s}$, "N/A".
[[nodiscard]] std::string table2_latex(const Table2& t);
[[nodiscard]] std::string table3_latex(const Table3& t);

}  // namespace unirelo::eval
