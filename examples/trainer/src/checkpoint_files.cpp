// checkpoint_files.cpp — the checkpoint on disk: Trainer::save_checkpoint / load_checkpoint. A lean
// checkpoint (run.checkpoint_replay false) keeps the Adam moments in their own file beside it
// (<name>.optimizer.bin, stamped with the networks' checksum and the state), so the file that ships
// with a policy stays small; a full checkpoint keeps everything in one file.
#include <cstdio>
#include <filesystem>
#include <string>

#include "runner.hpp"

namespace trainer {

namespace {

bool is_optimizer_section(const std::string& name) {
  return name == "optimizer" || name.rfind("disc_optimizer", 0) == 0;
}

/// What ties an optimizer file to its checkpoint: the iteration and the checksum of the networks.
std::string optimizer_stamp(const Sections& s) {
  ByteWriter w;
  const std::string& nets = s.at("actor_critic");
  w.pod(fnv1a64(nets.data(), nets.size()));
  w.pod(fnv1a64(s.at("state").data(), s.at("state").size()));
  return w.take();
}

}  // namespace

std::string optimizer_file_path(const std::string& checkpoint_path) {
  std::filesystem::path p(checkpoint_path);
  const std::string stem = p.extension() == ".bin" ? p.stem().string() : p.filename().string();
  return (p.parent_path() / (stem + ".optimizer.bin")).string();
}

void Trainer::save_checkpoint(const std::string& path) const {
  Sections s = impl_->make_sections();
  if (!impl_->cfg.run.checkpoint_replay) {
    // Lean: the Adam moments (about as large as the networks, twice) go to their own file beside
    // the checkpoint, so the checkpoint that ships with a policy stays small.
    Sections opt;
    for (auto it = s.begin(); it != s.end();)
      if (is_optimizer_section(it->first)) {
        opt.insert(*it);
        it = s.erase(it);
      } else {
        ++it;
      }
    opt["for_checkpoint"] = optimizer_stamp(s);
    write_checkpoint_file(optimizer_file_path(path), opt);
  }
  write_checkpoint_file(path, s);
}

void Trainer::load_checkpoint(const std::string& path) {
  Sections s = read_checkpoint_file(path);
  if (s.count("optimizer") == 0 && s.count("actor_critic") && s.count("state")) {  // lean layout
    const std::string opt_path = optimizer_file_path(path);
    std::string why;
    if (std::filesystem::exists(opt_path)) {
      Sections opt = read_checkpoint_file(opt_path);
      if (section(opt, "for_checkpoint", opt_path) == optimizer_stamp(s)) {
        for (auto& [name, bytes] : opt)
          if (is_optimizer_section(name)) s[name] = std::move(bytes);
      } else {
        why = opt_path + " belongs to another save of the checkpoint";
      }
    } else {
      why = "there is no " + opt_path;
    }
    if (s.count("optimizer") == 0) {  // the freshly built optimizers' (empty) state
      s["optimizer"] = impl_->ppo->optimizer_bytes();
      Sections fresh;
      impl_->amp->save(fresh, false);
      for (auto& [name, bytes] : fresh)
        if (is_optimizer_section(name)) s[name] = std::move(bytes);
      if (impl_->rank == 0)
        std::fprintf(stderr, "[unirelo] note: %s: %s, so the Adam moments start from zero (the networks and "
                             "everything else are restored)\n", path.c_str(), why.c_str());
    }
  }
  impl_->load_sections(impl_->own_view(s, path), path);
}

}  // namespace trainer
