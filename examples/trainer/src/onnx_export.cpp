// onnx_export.cpp — ActorWeights → ONNX ModelProto (see onnx_export.hpp).
#include "onnx_export.hpp"

#include <filesystem>
#include <fstream>
#include <stdexcept>

#ifdef UNIRELO_HAS_ONNX
#include <onnx/checker.h>
#include <onnx/onnx_pb.h>
#endif

namespace trainer {

#ifndef UNIRELO_HAS_ONNX

bool onnx_export_available() noexcept { return false; }
void write_onnx_actor(const ActorWeights&, const std::string& path) {
  throw std::runtime_error(path + ": this build has no ONNX support (install libonnx-dev and reconfigure)");
}

#else

bool onnx_export_available() noexcept { return true; }

namespace {

void check_shapes(const ActorWeights& a) {
  if (a.obs_dim <= 0 || a.action_dim <= 0 || a.layers.empty())
    throw std::runtime_error("ONNX export: empty actor (obs " + std::to_string(a.obs_dim) + ", actions " +
                             std::to_string(a.action_dim) + ", " + std::to_string(a.layers.size()) + " layers)");
  if (a.obs_mean.size() != static_cast<std::size_t>(a.obs_dim) || a.obs_denom.size() != a.obs_mean.size())
    throw std::runtime_error("ONNX export: normalizer has " + std::to_string(a.obs_mean.size()) + "/" +
                             std::to_string(a.obs_denom.size()) + " entries for " + std::to_string(a.obs_dim) + " observations");
  int prev = a.obs_dim;
  for (std::size_t l = 0; l < a.layers.size(); ++l) {
    const auto& L = a.layers[l];
    if (L.in != prev || L.W.size() != static_cast<std::size_t>(L.out) * static_cast<std::size_t>(L.in) ||
        L.b.size() != static_cast<std::size_t>(L.out))
      throw std::runtime_error("ONNX export: layer " + std::to_string(l) + " shape " + std::to_string(L.out) + "x" +
                               std::to_string(L.in) + " does not follow " + std::to_string(prev));
    prev = L.out;
  }
  if (prev != a.action_dim)
    throw std::runtime_error("ONNX export: output size " + std::to_string(prev) + " != action dim " + std::to_string(a.action_dim));
}

void add_tensor(onnx::GraphProto& g, const std::string& name, const std::vector<std::int64_t>& dims, const float* data,
                std::size_t n) {
  onnx::TensorProto* t = g.add_initializer();
  t->set_name(name);
  t->set_data_type(onnx::TensorProto::FLOAT);
  for (auto d : dims) t->add_dims(d);
  t->mutable_float_data()->Reserve(static_cast<int>(n));
  for (std::size_t i = 0; i < n; ++i) t->add_float_data(data[i]);
}

onnx::NodeProto* add_node(onnx::GraphProto& g, const std::string& op, const std::vector<std::string>& in,
                          const std::string& out) {
  onnx::NodeProto* n = g.add_node();
  n->set_op_type(op);
  n->set_name(out);
  for (const auto& s : in) n->add_input(s);
  n->add_output(out);
  return n;
}

void set_io(onnx::ValueInfoProto* v, const std::string& name, int features) {
  v->set_name(name);
  auto* tt = v->mutable_type()->mutable_tensor_type();
  tt->set_elem_type(onnx::TensorProto::FLOAT);
  auto* shape = tt->mutable_shape();
  shape->add_dim()->set_dim_param("batch");
  shape->add_dim()->set_dim_value(features);
}

}  // namespace

void write_onnx_actor(const ActorWeights& a, const std::string& path) {
  check_shapes(a);
  onnx::ModelProto model;
  model.set_ir_version(7);  // ONNX 1.7+: read by every current runtime
  model.set_producer_name("unirelo");
  model.set_producer_version("1");
  model.set_doc_string("UniReLo G1 actor: normalizer folded in, ELU MLP; q_target = default + action_scale * actions");
  auto* opset = model.add_opset_import();
  opset->set_domain("");
  opset->set_version(kOnnxOpset);
  onnx::GraphProto& g = *model.mutable_graph();
  g.set_name("unirelo_actor");
  set_io(g.add_input(), kOnnxInput, a.obs_dim);
  set_io(g.add_output(), kOnnxOutput, a.action_dim);

  const auto O = static_cast<std::int64_t>(a.obs_dim);
  add_tensor(g, "obs_mean", {O}, a.obs_mean.data(), a.obs_mean.size());
  add_tensor(g, "obs_denom", {O}, a.obs_denom.data(), a.obs_denom.size());
  const float lo = static_cast<float>(-a.obs_clip), hi = static_cast<float>(a.obs_clip);
  add_tensor(g, "obs_clip_lo", {}, &lo, 1);
  add_tensor(g, "obs_clip_hi", {}, &hi, 1);
  add_node(g, "Sub", {kOnnxInput, "obs_mean"}, "centred");
  add_node(g, "Div", {"centred", "obs_denom"}, "scaled");
  std::string x = "normalized";
  add_node(g, "Clip", {"scaled", "obs_clip_lo", "obs_clip_hi"}, x);
  for (std::size_t l = 0; l < a.layers.size(); ++l) {
    const auto& L = a.layers[l];
    const std::string w = "w" + std::to_string(l), b = "b" + std::to_string(l);
    add_tensor(g, w, {L.out, L.in}, L.W.data(), L.W.size());
    add_tensor(g, b, {L.out}, L.b.data(), L.b.size());
    const bool last = l + 1 == a.layers.size();
    const std::string y = last ? std::string(kOnnxOutput) : "linear" + std::to_string(l);
    onnx::NodeProto* gemm = add_node(g, "Gemm", {x, w, b}, y);
    auto* tb = gemm->add_attribute();  // y = x Wᵀ + b
    tb->set_name("transB");
    tb->set_type(onnx::AttributeProto::INT);
    tb->set_i(1);
    x = y;
    if (last) break;
    const std::string e = "elu" + std::to_string(l);
    onnx::NodeProto* elu = add_node(g, "Elu", {x}, e);
    auto* al = elu->add_attribute();
    al->set_name("alpha");
    al->set_type(onnx::AttributeProto::FLOAT);
    al->set_f(1.0f);
    x = e;
  }
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": ONNX checker rejected the model: " + e.what());
  }
  std::string bytes;
  if (!model.SerializeToString(&bytes)) throw std::runtime_error(path + ": ONNX serialization failed");
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    f.close();
    if (!f) throw std::runtime_error(tmp + ": write failed");
  }
  std::filesystem::rename(tmp, path);
}

#endif

}  // namespace trainer
