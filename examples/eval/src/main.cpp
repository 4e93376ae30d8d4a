// unirelo_eval — standalone evaluator: Protocol A (Table II) and B (Table III), figure CSVs.
#include <CLI/CLI.hpp>

#include "eval/eval.hpp"

int main(int argc, char** argv) {
  CLI::App app{"UniReLo evaluator: zero-command get-up-to-stand (Table II) and continuous-command "
               "recovery-to-tracking (Table III) on the G1 simulation"};
  unirelo::eval::EvalOptions options;
  unirelo::eval::add_eval_cli_options(app, options);
  CLI11_PARSE(app, argc, argv);
  return unirelo::eval::run_eval(options);
}
