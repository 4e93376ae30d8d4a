// run_log.cpp — the run directory's text files: train_log.csv (header, rows, truncation on
// resume), the config changes a resume records in resumes.txt (see trainer/app.hpp) and the
// evaluations of summary.json.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <stdexcept>

#include "run_log.hpp"
#include "trainer/app.hpp"

namespace trainer {

namespace {

/// Iteration in the first field of a log row, or -1 if it is not a plain non-negative integer.
long log_row_iteration(const std::string& line) {
  const auto comma = line.find(',');
  const std::string f = line.substr(0, comma);
  if (f.empty() || f.size() > 12 || f.find_first_not_of("0123456789") != std::string::npos) return -1;
  return std::stol(f);
}

/// The comma-separated fields of one CSV line.
std::vector<std::string> split_fields(const std::string& line) {
  std::vector<std::string> f;
  std::size_t p = 0;
  for (;;) {
    const auto c = line.find(',', p);
    f.push_back(line.substr(p, c == std::string::npos ? std::string::npos : c - p));
    if (c == std::string::npos) return f;
    p = c + 1;
  }
}

}  // namespace

double truncate_log_to_iteration(const std::string& csv_path, int iteration, const std::vector<std::string>& columns) {
  std::ifstream in(csv_path, std::ios::binary);
  if (!in) return 0;
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  in.close();
  const auto split = split_fields;
  std::string header_now;
  for (std::size_t i = 0; i < columns.size(); ++i) header_now += (i ? "," : "") + columns[i];
  // A resume whose configuration adds or drops log columns (e.g. a new start label) rewrites the log
  // under the new header: each old row keeps its values by column name, new columns stay empty.
  std::vector<long> source_of;  // new column -> old column index, -1 = absent; empty = same header
  std::size_t wall_col = 0;
  bool have_wall = false;
  for (std::size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == "wall_s") {
      wall_col = i;
      have_wall = true;
    }
  std::string kept;
  double wall = 0;
  std::size_t pos = 0;
  bool header = true;
  while (pos < text.size()) {
    const auto nl = text.find('\n', pos);
    if (nl == std::string::npos) break;  // an unterminated last row was cut by a kill: dropped
    const std::string line = text.substr(pos, nl - pos);
    pos = nl + 1;
    if (header) {
      header = false;
      if (!columns.empty() && line != header_now) {
        const auto old = split(line);
        for (const auto& c : columns) {
          const auto it = std::find(old.begin(), old.end(), c);
          source_of.push_back(it == old.end() ? -1 : static_cast<long>(it - old.begin()));
        }
        kept += header_now + "\n";
      } else {
        kept += line + "\n";
      }
      continue;
    }
    const long it = log_row_iteration(line);
    if (it < 0 || it > iteration) continue;  // after the checkpoint (rerun now) or not a row
    std::vector<std::string> fields = split(line);
    if (!source_of.empty()) {
      std::vector<std::string> mapped;
      for (const long k : source_of)
        mapped.push_back(k >= 0 && static_cast<std::size_t>(k) < fields.size() ? fields[static_cast<std::size_t>(k)] : "");
      fields = std::move(mapped);
      for (std::size_t i = 0; i < fields.size(); ++i) kept += (i ? "," : "") + fields[i];
      kept += "\n";
    } else {
      kept += line + "\n";
    }
    if (have_wall && wall_col < fields.size()) {
      const std::string& f = fields[wall_col];
      char* end = nullptr;
      const double w = std::strtod(f.c_str(), &end);
      if (!f.empty() && end == f.c_str() + f.size() && std::isfinite(w) && w >= 0) wall = w;
    }
  }
  if (kept != text) {
    const std::string tmp = csv_path + ".tmp";
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      out << kept;
      out.close();
      if (!out) throw std::runtime_error(tmp + ": write failed");
    }
    std::filesystem::rename(tmp, csv_path);
  }
  return wall;
}

std::string config_changes(const TrainConfig& before, const TrainConfig& after) {
  auto lines = [](const std::string& yaml) {
    std::map<std::string, std::string> m;
    std::istringstream is(yaml);
    for (std::string l; std::getline(is, l);) {
      if (l.empty() || l[0] == '#') continue;
      const auto colon = l.find(": ");
      if (colon != std::string::npos) m[l.substr(0, colon)] = l.substr(colon + 2);
    }
    return m;
  };
  const auto a = lines(to_yaml(before)), b = lines(to_yaml(after));
  std::string out;
  for (const auto& [key, v] : b) {
    const auto it = a.find(key);
    const std::string old = it == a.end() ? "(absent)" : it->second;
    if (old != v) out += (out.empty() ? "" : " | ") + key + ": " + old + " -> " + v;
  }
  for (const auto& [key, v] : a)  // a line the new config no longer has (a schedule replaced by [])
    if (b.count(key) == 0) out += (out.empty() ? "" : " | ") + key + ": " + v + " -> (absent)";
  return out;
}

TrainLog::TrainLog(const std::string& path, bool fresh, const std::vector<std::string>& columns) : out_(path, fresh ? std::ios::trunc : std::ios::app) {
  if (!out_) throw std::runtime_error(path + ": cannot open for writing");
  if (!fresh) return;
  for (std::size_t i = 0; i < columns.size(); ++i) out_ << (i ? "," : "") << columns[i];
  out_ << "\n";
}

void TrainLog::write(const std::vector<double>& row) {
  for (std::size_t i = 0; i < row.size(); ++i) {
    if (i) out_ << ",";
    if (std::isfinite(row[i])) {
      char buf[40];
      std::snprintf(buf, sizeof buf, "%.9g", row[i]);
      out_ << buf;
    }
  }
  out_ << "\n";
  out_.flush();
}

namespace {
double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}
}  // namespace

void ParallelStats::sample(const Comm& c, double iteration_s, double sps, std::uint64_t gradient_calls) {
  iter_s.push_back(iteration_s);
  steps_per_s.push_back(sps);
  double b = 0, n = 0;
  for (int k = 0; k < Comm::kChannels; ++k) {
    const auto& s = c.stats(k);
    comm_s[k].push_back(s.seconds - last[k].seconds);
    b += static_cast<double>(s.bytes - last[k].bytes);
    n += static_cast<double>(s.calls - last[k].calls);
    last[k] = s;
  }
  bytes.push_back(b);
  calls.push_back(n);
  other_calls.push_back(n - static_cast<double>(gradient_calls - last_gradient_calls));
  last_gradient_calls = gradient_calls;
}

nlohmann::json ParallelStats::json(const Comm& c, const TrainConfig& cfg) const {
  // the first iteration (warm-up: allocation, first checkpoint) is left out when there are more
  auto tail = [](const std::vector<double>& v) { return v.size() > 1 ? std::vector<double>(v.begin() + 1, v.end()) : v; };
  const double it = median(tail(iter_s)), c0 = median(tail(comm_s[0])), c1 = median(tail(comm_s[1]));
  const auto other = tail(other_calls);
  return {{"ranks", c.size()},
          {"communicator", c.name()},
          {"envs_per_rank", cfg.env.num_envs / c.size()},
          {"iterations_measured", static_cast<int>(tail(iter_s).size())},
          {"median_iteration_s", it},
          {"median_env_steps_per_s", median(tail(steps_per_s))},
          {"median_comm_s_rollout_and_ppo", c0},
          {"median_comm_s_discriminators", c1},
          {"comm_share_rollout_and_ppo", it > 0 ? c0 / it : NAN},
          {"median_bytes_per_iteration", median(tail(bytes))},
          {"median_collectives_per_iteration", median(tail(calls))},
          {"median_collectives_per_iteration_outside_gradients", median(other)},
          {"max_collectives_per_iteration_outside_gradients",
           other.empty() ? NAN : *std::max_element(other.begin(), other.end())},
          {"note", "per rank; comm seconds include waiting for the slowest rank; the discriminator channel "
                   "overlaps the PPO update (its own thread); outside gradients: the once-per-iteration merges "
                   "(normalizer, outcomes, log row) and the checks at checkpoints and stages"}};
}

namespace {

nlohmann::json by_start_json(const EvalSummary& e) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [label, c] : e.by_start)
    j[label] = {{"episodes", c.first}, {"successes", c.second},
                {"success_rate", c.first > 0 ? static_cast<double>(c.second) / c.first : 0.0}};
  return j;
}

}  // namespace

nlohmann::json eval_json(const EvalSummary& e) {
  // Success per start kind: the get-up rate (fallen starts) is the headline; "success_rate" stays
  // the share of all starts (standing ones included) for readers of older summaries.
  int fallen = 0, fallen_ok = 0, standing = 0, standing_ok = 0;
  for (const auto& [label, c] : e.by_start) {
    (label == "standing" ? standing : fallen) += c.first;
    (label == "standing" ? standing_ok : fallen_ok) += c.second;
  }
  auto rate = [](int ok, int n) { return n > 0 ? nlohmann::json(static_cast<double>(ok) / n) : nlohmann::json(); };
  return {{"getup_success_rate", rate(fallen_ok, fallen)},
          {"success_by_start_kind",
           {{"fallen", {{"episodes", fallen}, {"successes", fallen_ok}, {"success_rate", rate(fallen_ok, fallen)}}},
            {"standing", {{"episodes", standing}, {"successes", standing_ok}, {"success_rate", rate(standing_ok, standing)}}}}},
          {"episodes", e.episodes},          {"mean_return", e.mean_return},
          {"mean_step_reward", e.mean_step_reward}, {"mean_alpha", e.mean_alpha},
          {"success_rate", e.success_rate},  {"mean_return_without_style", e.mean_return_without_style},
          {"standing_episodes", e.standing_episodes},
          {"standing_upright_s", std::isfinite(e.standing_upright_s) ? nlohmann::json(e.standing_upright_s) : nlohmann::json()},
          {"fallen_success_rate", std::isfinite(e.fallen_success_rate) ? nlohmann::json(e.fallen_success_rate) : nlohmann::json()},
          {"success_by_start", by_start_json(e)}};
}

const std::vector<std::string>& amp_separation_columns() {
  static const std::vector<std::string> c{"iteration", "env_steps", "branch",  "rank",    "feature",  "name",
                                          "auc",       "separation", "ref_mean", "ref_std", "pol_mean", "pol_std"};
  return c;
}

void append_amp_separation(const std::string& path, int iteration, std::int64_t env_steps,
                           const std::vector<Trainer::BranchSeparation>& report, const TrainEnv& env, int top) {
  const bool fresh = !std::filesystem::exists(path);
  std::ofstream out(path, std::ios::app);
  if (!out) throw std::runtime_error(path + ": cannot open for appending");
  if (fresh) {
    const auto& c = amp_separation_columns();
    for (std::size_t i = 0; i < c.size(); ++i) out << (i ? "," : "") << c[i];
    out << "\n";
  }
  char buf[256];
  for (const auto& b : report) {
    const int n = std::min<int>(top, static_cast<int>(b.features.size()));
    for (int k = 0; k < n; ++k) {
      const auto& f = b.features[static_cast<std::size_t>(k)];
      std::snprintf(buf, sizeof buf, ",%.4f,%.4f,%.5g,%.5g,%.5g,%.5g", f.auc, f.separation(), f.ref_mean, f.ref_std,
                    f.pol_mean, f.pol_std);
      out << iteration << ',' << env_steps << ',' << b.branch << ',' << (k + 1) << ',' << f.feature << ','
          << env.amp_feature_name(f.feature) << buf << "\n";
    }
  }
  out.flush();
  if (!out) throw std::runtime_error(path + ": write failed");
}

}  // namespace trainer
