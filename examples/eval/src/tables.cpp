// tables.cpp — Markdown / CSV renderings of Tables II and III.
#include "tables.hpp"

#include <cctype>
#include <cstdio>
#include <sstream>

namespace unirelo::eval {
namespace {

// Decimals as in the paper: Table II two everywhere; Table III RTSR one, ASM and CTE two.
constexpr int kSrDigits = 2, kTimeDigits = 2, kRtsrDigits = 1, kAsmDigits = 2, kCteDigits = 2;

std::string csv_escape(const std::string& s) {
  if (s.find_first_of(",\"\n") == std::string::npos) return s;
  std::string out = "\"";
  for (char c : s) {
    if (c == '"') out += '"';
    out += c;
  }
  return out + "\"";
}

std::string number(double v, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f", digits, v);
  return buf;
}

// CSV: "mean,std" or "N/A," for an absent value.
std::string csv_pair(const unirelo::MeanStd<double>& m, int digits) {
  if (!m.mean) return "N/A,";
  return number(*m.mean, digits + 2) + "," + number(m.std, digits + 2);
}

std::string md_cell(const unirelo::MeanStd<double>& m, int digits) { return unirelo::format_mean_std(m, digits); }

std::string posture_group_title(int i, const std::string& p) {
  std::string name = p;
  if (!name.empty()) name[0] = static_cast<char>(std::toupper(static_cast<unsigned char>(name[0])));
  return "(" + std::to_string(i + 1) + ") " + name + " Initial Postures";
}

std::string tex_cell(const unirelo::MeanStd<double>& m, int digits) {
  if (!m.mean) return "N/A";
  return "$" + number(*m.mean, digits) + "_{\\pm" + number(m.std, digits) + "}$";
}

std::string tex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&' || c == '%' || c == '_' || c == '#' || c == '$') out += '\\';
    out += c;
  }
  return out;
}

std::string tex_terrain(const std::string& key) {
  if (key == "slope10") return "Slope $10^\\circ$";
  if (key == "slope15") return "Slope $15^\\circ$";
  return tex_escape(terrain_title(key));
}

// Shared header: first column title, terrain groups of three metric columns.
std::string tex_header(const char* first, const std::vector<std::string>& terrains, const char* m1,
                       const char* m2, const char* m3) {
  std::ostringstream os;
  const std::size_t n = terrains.size();
  os << "\\begin{tabular}{l" << std::string(3 * n, 'c') << "}\n\\toprule\n\\multirow{2}{*}{" << first << "}";
  for (const auto& k : terrains) os << "\n& \\multicolumn{3}{c}{" << tex_terrain(k) << "}";
  os << " \\\\\n";
  for (std::size_t i = 0; i < n; ++i) os << "\\cmidrule(lr){" << 2 + 3 * i << "-" << 4 + 3 * i << "}\n";
  for (std::size_t i = 0; i < n; ++i) os << "& " << m1 << " & " << m2 << " & " << m3 << (i + 1 < n ? "\n" : "");
  os << " \\\\\n\\midrule\n";
  return os.str();
}

}  // namespace

std::string table2_latex(const Table2& t) {
  std::ostringstream os;
  os << tex_header("Method", t.terrains, "SR$\\uparrow$", "TTS$\\downarrow$", "TTF$\\uparrow$");
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    os << tex_escape(t.rows[r]);
    for (std::size_t k = 0; k < t.terrains.size(); ++k) {
      const Stats& s = t.cells[r][k];
      os << "\n& " << tex_cell(s.sr_percent, kSrDigits) << " & " << tex_cell(s.tts, kTimeDigits) << " & "
         << tex_cell(s.ttf, kTimeDigits);
    }
    os << " \\\\\n";
  }
  os << "\\bottomrule\n\\end{tabular}\n";
  return os.str();
}

std::string table3_latex(const Table3& t) {
  std::ostringstream os;
  const std::size_t cols = 1 + 3 * t.terrains.size();
  os << tex_header("Variant", t.terrains, "RTSR$\\uparrow$", "ASM$\\uparrow$", "CTE$\\downarrow$");
  for (std::size_t p = 0; p < t.postures.size(); ++p) {
    if (p > 0) os << "\\midrule\n";
    os << "\\multicolumn{" << cols << "}{l}{\\textbf{" << tex_escape(posture_group_title(static_cast<int>(p), t.postures[p]))
       << "}} \\\\\n\\cmidrule{1-" << cols << "}\n";
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      os << tex_escape(t.rows[r]);
      for (std::size_t k = 0; k < t.terrains.size(); ++k) {
        const Stats& s = t.cells[p][r][k];
        os << "\n& " << tex_cell(s.rtsr_percent, kRtsrDigits) << " & " << tex_cell(s.asm_cm, kAsmDigits) << " & "
           << tex_cell(s.cte, kCteDigits);
      }
      os << " \\\\\n";
    }
  }
  os << "\\bottomrule\n\\end{tabular}\n";
  return os.str();
}

std::string terrain_title(const std::string& key) {
  if (key == "flat") return "Flat";
  if (key == "gravel") return "Gravel";
  if (key == "slope10") return "Slope 10\xC2\xB0";
  if (key == "slope15") return "Slope 15\xC2\xB0";
  return key;
}

std::string table2_markdown(const Table2& t) {
  std::ostringstream os;
  os << "| Method |";
  for (const auto& k : t.terrains) {
    const std::string g = terrain_title(k);
    os << " " << g << " SR\xE2\x86\x91 | " << g << " TTS\xE2\x86\x93 | " << g << " TTF\xE2\x86\x91 |";
  }
  os << "\n|---|";
  for (std::size_t i = 0; i < t.terrains.size(); ++i) os << "---:|---:|---:|";
  os << "\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    os << "| " << t.rows[r] << " |";
    for (std::size_t k = 0; k < t.terrains.size(); ++k) {
      const Stats& s = t.cells[r][k];
      os << " " << md_cell(s.sr_percent, kSrDigits) << " | " << md_cell(s.tts, kTimeDigits) << " | "
         << md_cell(s.ttf, kTimeDigits) << " |";
    }
    os << "\n";
  }
  return os.str();
}

std::string table2_csv(const Table2& t) {
  std::ostringstream os;
  os << "method";
  for (const auto& k : t.terrains)
    for (const char* m : {"SR", "TTS", "TTF"}) os << "," << k << "_" << m << "_mean," << k << "_" << m << "_std";
  os << "\n";
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    os << csv_escape(t.rows[r]);
    for (std::size_t k = 0; k < t.terrains.size(); ++k) {
      const Stats& s = t.cells[r][k];
      os << "," << csv_pair(s.sr_percent, kSrDigits) << "," << csv_pair(s.tts, kTimeDigits) << ","
         << csv_pair(s.ttf, kTimeDigits);
    }
    os << "\n";
  }
  return os.str();
}

std::string table3_markdown(const Table3& t) {
  std::ostringstream os;
  os << "| Variant |";
  for (const auto& k : t.terrains) {
    const std::string g = terrain_title(k);
    os << " " << g << " RTSR\xE2\x86\x91 | " << g << " ASM\xE2\x86\x91 | " << g << " CTE\xE2\x86\x93 |";
  }
  os << "\n|---|";
  for (std::size_t i = 0; i < t.terrains.size(); ++i) os << "---:|---:|---:|";
  os << "\n";
  for (std::size_t p = 0; p < t.postures.size(); ++p) {
    os << "| **" << posture_group_title(static_cast<int>(p), t.postures[p]) << "** |";
    for (std::size_t i = 0; i < t.terrains.size(); ++i) os << " | | |";
    os << "\n";
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      os << "| " << t.rows[r] << " |";
      for (std::size_t k = 0; k < t.terrains.size(); ++k) {
        const Stats& s = t.cells[p][r][k];
        os << " " << md_cell(s.rtsr_percent, kRtsrDigits) << " | " << md_cell(s.asm_cm, kAsmDigits) << " | "
           << md_cell(s.cte, kCteDigits) << " |";
      }
      os << "\n";
    }
  }
  return os.str();
}

std::string table3_csv(const Table3& t) {
  std::ostringstream os;
  os << "posture,variant";
  for (const auto& k : t.terrains)
    for (const char* m : {"RTSR", "ASM", "CTE"}) os << "," << k << "_" << m << "_mean," << k << "_" << m << "_std";
  os << "\n";
  for (std::size_t p = 0; p < t.postures.size(); ++p) {
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      os << t.postures[p] << "," << csv_escape(t.rows[r]);
      for (std::size_t k = 0; k < t.terrains.size(); ++k) {
        const Stats& s = t.cells[p][r][k];
        os << "," << csv_pair(s.rtsr_percent, kRtsrDigits) << "," << csv_pair(s.asm_cm, kAsmDigits) << ","
           << csv_pair(s.cte, kCteDigits);
      }
      os << "\n";
    }
  }
  return os.str();
}

}  // namespace unirelo::eval
