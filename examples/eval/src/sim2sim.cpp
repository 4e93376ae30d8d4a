// sim2sim.cpp — the same evaluation in two physics engines, side by side (`unirelo eval --sim both`).
// Both runs draw identical start states (templates, reset seeds: the draws depend on the seeds only),
// which the table checks trial by trial before comparing outcomes.
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <vector>

#include "eval/eval.hpp"

namespace unirelo::eval {

namespace {

struct TrialRow {
  std::string key;        // policy|protocol|terrain|posture
  std::string start;      // seed|trial|template|reset_seed
  bool stood = false, fell = false, rtsr = false;
  double tts = NAN, ttf = NAN, asm_cm = NAN, cte = NAN;
};

double cell_number(const std::string& s, const std::string& path, int line, const std::string& column) {
  if (s.empty()) return NAN;
  try {
    std::size_t used = 0;
    const double v = std::stod(s, &used);
    if (used != s.size()) throw std::invalid_argument("trailing characters");
    return v;
  } catch (const std::exception&) {
    throw std::runtime_error(path + ":" + std::to_string(line) + ": column '" + column + "': not a number: '" + s + "'");
  }
}

std::vector<TrialRow> read_trials(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw std::runtime_error(path + ": cannot open (did the evaluation run?)");
  std::string line;
  if (!std::getline(f, line)) throw std::runtime_error(path + ": empty file");
  std::vector<std::string> cols;
  {
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cols.push_back(c);
  }
  std::map<std::string, std::size_t> at;
  for (std::size_t i = 0; i < cols.size(); ++i) at[cols[i]] = i;
  for (const char* need : {"policy", "protocol", "terrain", "posture", "seed", "trial", "template", "reset_seed", "stood",
                           "tts", "fell", "ttf", "asm_cm", "cte", "rtsr_success"})
    if (!at.count(need)) throw std::runtime_error(path + ":1: missing column '" + std::string(need) + "'");
  std::vector<TrialRow> rows;
  int n = 1;
  while (std::getline(f, line)) {
    ++n;
    if (line.empty()) continue;
    std::vector<std::string> v;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) v.push_back(c);
    if (!line.empty() && line.back() == ',') v.emplace_back();
    if (v.size() != cols.size())
      throw std::runtime_error(path + ":" + std::to_string(n) + ": " + std::to_string(v.size()) + " fields, header has " +
                               std::to_string(cols.size()));
    auto get = [&](const char* c) { return v[at[c]]; };
    TrialRow r;
    r.key = get("policy") + "|" + get("protocol") + "|" + get("terrain") + "|" + get("posture");
    r.start = get("seed") + "|" + get("trial") + "|" + get("template") + "|" + get("reset_seed");
    r.stood = get("stood") == "1";
    r.fell = get("fell") == "1";
    r.rtsr = get("rtsr_success") == "1";
    r.tts = cell_number(get("tts"), path, n, "tts");
    r.ttf = cell_number(get("ttf"), path, n, "ttf");
    r.asm_cm = cell_number(get("asm_cm"), path, n, "asm_cm");
    r.cte = cell_number(get("cte"), path, n, "cte");
    rows.push_back(r);
  }
  return rows;
}

struct Summary {
  int n = 0, stood = 0, fell = 0, rtsr = 0;
  double tts = 0, ttf = 0, asm_cm = 0, cte = 0;
  int n_tts = 0, n_ttf = 0, n_asm = 0, n_cte = 0;
};

void add(Summary& s, const TrialRow& r) {
  ++s.n;
  s.stood += r.stood;
  s.fell += r.fell;
  s.rtsr += r.rtsr;
  if (std::isfinite(r.tts)) s.tts += r.tts, ++s.n_tts;
  if (std::isfinite(r.ttf)) s.ttf += r.ttf, ++s.n_ttf;
  if (std::isfinite(r.asm_cm)) s.asm_cm += r.asm_cm, ++s.n_asm;
  if (std::isfinite(r.cte)) s.cte += r.cte, ++s.n_cte;
}

std::string mean(double sum, int n, int digits) {
  if (n == 0) return "—";
  std::ostringstream os;
  os << std::fixed << std::setprecision(digits) << sum / n;
  return os.str();
}
std::string pct(int k, int n) { return n == 0 ? "—" : mean(100.0 * k, n, 1); }

}  // namespace

std::string sim2sim_table(const std::string& trials_a, const std::string& name_a, const std::string& trials_b,
                          const std::string& name_b) {
  const auto a = read_trials(trials_a), b = read_trials(trials_b);
  if (a.size() != b.size())
    throw std::runtime_error("sim2sim: " + trials_a + " has " + std::to_string(a.size()) + " trials, " + trials_b + " has " +
                             std::to_string(b.size()));
  std::map<std::string, std::pair<Summary, Summary>> cells;
  std::vector<std::string> order;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].key != b[i].key || a[i].start != b[i].start)
      throw std::runtime_error("sim2sim: trial " + std::to_string(i + 1) + " started differently (" + a[i].key + " " +
                               a[i].start + " vs " + b[i].key + " " + b[i].start + ")");
    if (!cells.count(a[i].key)) order.push_back(a[i].key);
    add(cells[a[i].key].first, a[i]);
    add(cells[a[i].key].second, b[i]);
  }
  std::ostringstream os;
  os << "| policy | protocol | terrain | posture | trials | SR % " << name_a << " | SR % " << name_b << " | TTS s " << name_a
     << " | TTS s " << name_b << " | secondary falls % " << name_a << " | secondary falls % " << name_b << " | TTF s "
     << name_a << " | TTF s " << name_b << " | RTSR % " << name_a << " | RTSR % " << name_b << " | ASM cm " << name_a
     << " | ASM cm " << name_b << " | CTE " << name_a << " | CTE " << name_b << " |\n|"
     << std::string("---|").c_str();
  for (int k = 0; k < 18; ++k) os << "---|";
  os << "\n";
  for (const auto& key : order) {
    const auto& [x, y] = cells.at(key);
    std::string f = key;
    for (auto& c : f)
      if (c == '|') c = '\t';
    std::stringstream ks(f);
    std::string pol, proto, ter, pos;
    std::getline(ks, pol, '\t');
    std::getline(ks, proto, '\t');
    std::getline(ks, ter, '\t');
    std::getline(ks, pos, '\t');
    const bool b_proto = proto != "zero";
    os << "| " << pol << " | " << proto << " | " << ter << " | " << pos << " | " << x.n << " | " << pct(x.stood, x.n) << " | "
       << pct(y.stood, y.n) << " | " << mean(x.tts, x.n_tts, 2) << " | " << mean(y.tts, y.n_tts, 2) << " | "
       << pct(x.fell, x.n) << " | " << pct(y.fell, y.n) << " | " << mean(x.ttf, x.n_ttf, 2) << " | "
       << mean(y.ttf, y.n_ttf, 2) << " | " << (b_proto ? pct(x.rtsr, x.n) : "—") << " | "
       << (b_proto ? pct(y.rtsr, y.n) : "—") << " | " << mean(x.asm_cm, x.n_asm, 1) << " | " << mean(y.asm_cm, y.n_asm, 1)
       << " | " << mean(x.cte, x.n_cte, 3) << " | " << mean(y.cte, y.n_cte, 3) << " |\n";
  }
  return os.str();
}

int run_sim2sim(const EvalOptions& options) {
  namespace fs = std::filesystem;
  const fs::path dir(options.out_dir);
  for (const char* sim : {"bullet", "mujoco"}) {
    EvalOptions o = options;
    o.sim = sim;
    o.out_dir = (dir / sim).string();
    std::cerr << "[eval] sim2sim: the evaluation in " << sim << " -> " << o.out_dir << "\n";
    if (const int rc = run_eval(o); rc != 0) return rc;
  }
  try {
    const std::string table = sim2sim_table((dir / "bullet" / "trials.csv").string(), "Bullet",
                                            (dir / "mujoco" / "trials.csv").string(), "MuJoCo");
    std::ofstream f(dir / "sim2sim.md");
    f << "# Sim2sim: the same policies and start states in Bullet and MuJoCo\n\n"
      << options.seeds << " seeds × " << options.trials << " trials per posture–terrain combination, horizon "
      << options.horizon_s << " s, base seed " << options.base_seed << ", domain randomization "
      << (options.domain_randomization ? "on" : "off") << ". Per-run reports: bullet/report.md, mujoco/report.md.\n\n"
      << table;
    if (!f) throw std::runtime_error("cannot write " + (dir / "sim2sim.md").string());
    std::cout << table;
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "unirelo eval: error: " << e.what() << "\n";
    return 2;
  }
}

}  // namespace unirelo::eval
