// recipe.cpp — a run's stages (see recipe.hpp).
#include "recipe.hpp"

#include <stdexcept>
#include <vector>

#include "trainer/app.hpp"

namespace trainer {

std::string enter_stage(std::unique_ptr<Trainer>& tr, TrainConfig& current, const std::string& ckpt, Comm* comm,
                        bool writer) {
  TrainConfig next = config_at(current, tr->env_steps(), tr->schedule_clock());
  if (to_yaml(next) == to_yaml(current)) return {};
  const std::string changes = config_changes(current, next);
  const std::vector<std::string> columns = tr->log_columns();
  tr->verify_ranks_agree();
  if (writer) tr->save_checkpoint(ckpt);
  if (comm) (void)comm->broadcast(std::string(), 0);  // every rank waits for rank 0's file
  auto rebuilt = make_trainer(next, comm);
  rebuilt->load_checkpoint(ckpt);
  if (rebuilt->log_columns() != columns)
    throw std::runtime_error("schedule stage at " + std::to_string(tr->env_steps()) +
                             " env steps changes the log's columns (" + changes +
                             "); keep start.below_floor on the same side of 0 for the whole run");
  tr = std::move(rebuilt);
  current = std::move(next);
  return changes;
}

}  // namespace trainer
