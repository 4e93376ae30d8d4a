// onnx_actor.cpp — ActorWeights ↔ ONNX ModelProto (see onnx_actor/onnx_actor.hpp).
#include "onnx_actor/onnx_actor.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <map>
#include <fstream>
#include <stdexcept>

#ifdef UNIRELO_HAS_ONNX
#include <onnx/checker.h>
#include <onnx/onnx_pb.h>
#endif

namespace onnx_actor {

#ifndef UNIRELO_HAS_ONNX

bool onnx_export_available() noexcept { return false; }
void write_onnx_actor(const ActorWeights&, const std::string& path) {
  throw std::runtime_error(path + ": this build has no ONNX support (install libonnx-dev and reconfigure)");
}
ActorWeights read_onnx_actor(const std::string& path) {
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

namespace {

std::vector<float> tensor_values(const onnx::TensorProto& t, const std::string& path) {
  if (t.data_type() != onnx::TensorProto::FLOAT)
    throw std::runtime_error(path + ": initializer '" + t.name() + "' is not float32");
  std::size_t n = 1;
  for (auto d : t.dims()) {
    if (d < 0 || d > (1 << 24)) throw std::runtime_error(path + ": initializer '" + t.name() + "' has dimension " + std::to_string(d));
    n *= static_cast<std::size_t>(d);
  }
  std::vector<float> v;
  if (t.float_data_size() > 0) {
    v.assign(t.float_data().begin(), t.float_data().end());
  } else if (t.has_raw_data()) {
    const std::string& raw = t.raw_data();
    if (raw.size() != n * sizeof(float))
      throw std::runtime_error(path + ": initializer '" + t.name() + "' holds " + std::to_string(raw.size()) + " bytes for " +
                               std::to_string(n) + " floats");
    v.resize(n);
    std::memcpy(v.data(), raw.data(), raw.size());
  }
  if (v.size() != n)
    throw std::runtime_error(path + ": initializer '" + t.name() + "' holds " + std::to_string(v.size()) + " values, its shape " +
                             std::to_string(n));
  for (float x : v)
    if (!std::isfinite(x)) throw std::runtime_error(path + ": initializer '" + t.name() + "' holds a non-finite value");
  return v;
}

}  // namespace

ActorWeights read_onnx_actor(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw std::runtime_error(path + ": cannot open");
  onnx::ModelProto model;
  if (!model.ParseFromIstream(&f)) throw std::runtime_error(path + ": not an ONNX model (protobuf parse failed)");
  try {
    onnx::checker::check_model(model);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": ONNX checker rejected the model: " + e.what());
  }
  const onnx::GraphProto& g = model.graph();
  std::map<std::string, const onnx::TensorProto*> init;
  for (const auto& t : g.initializer()) init[t.name()] = &t;
  auto need = [&](const std::string& name) -> std::vector<float> {
    const auto it = init.find(name);
    if (it == init.end()) throw std::runtime_error(path + ": missing initializer '" + name + "'");
    return tensor_values(*it->second, path);
  };
  auto fail_node = [&](int k, const std::string& want) {
    const std::string have = k < g.node_size() ? g.node(k).op_type() : std::string("(end of graph)");
    throw std::runtime_error(path + ": node " + std::to_string(k) + " is " + have + ", expected " + want +
                             " (only unirelo's exported actor graph is read)");
  };
  if (g.input_size() != 1 || g.input(0).name() != kOnnxInput || g.output_size() != 1 || g.output(0).name() != kOnnxOutput)
    throw std::runtime_error(path + ": expected one input '" + std::string(kOnnxInput) + "' and one output '" + kOnnxOutput + "'");
  const char* head[] = {"Sub", "Div", "Clip"};
  for (int k = 0; k < 3; ++k)
    if (g.node_size() <= k || g.node(k).op_type() != head[k]) fail_node(k, head[k]);
  ActorWeights a;
  a.obs_mean = need(g.node(0).input(1));
  a.obs_denom = need(g.node(1).input(1));
  if (g.node(2).input_size() != 3) fail_node(2, "Clip(x, lo, hi)");
  const auto lo = need(g.node(2).input(1)), hi = need(g.node(2).input(2));
  if (lo.size() != 1 || hi.size() != 1 || lo[0] != -hi[0]) throw std::runtime_error(path + ": Clip bounds are not ±c");
  a.obs_clip = hi[0];
  a.obs_dim = static_cast<int>(a.obs_mean.size());
  int prev = a.obs_dim;
  for (int k = 3; k < g.node_size(); k += 2) {
    const auto& n = g.node(k);
    if (n.op_type() != "Gemm" || n.input_size() != 3) fail_node(k, "Gemm(x, W, b)");
    bool trans_b = false;
    for (const auto& at : n.attribute()) {
      if (at.name() == "transB") trans_b = at.i() == 1;
      else if ((at.name() == "alpha" || at.name() == "beta") && at.f() != 1.0f) fail_node(k, "Gemm with alpha = beta = 1");
      else if (at.name() == "transA" && at.i() != 0) fail_node(k, "Gemm with transA = 0");
    }
    if (!trans_b) fail_node(k, "Gemm with transB = 1");
    ActorWeights::Layer L;
    L.W = need(n.input(1));
    L.b = need(n.input(2));
    L.in = prev;
    L.out = static_cast<int>(L.b.size());
    if (L.W.size() != static_cast<std::size_t>(L.out) * static_cast<std::size_t>(L.in))
      throw std::runtime_error(path + ": layer " + std::to_string(a.layers.size()) + " weights do not fit " +
                               std::to_string(L.out) + "x" + std::to_string(L.in));
    prev = L.out;
    a.layers.push_back(std::move(L));
    if (k + 1 >= g.node_size()) break;
    const auto& e = g.node(k + 1);
    if (e.op_type() != "Elu") fail_node(k + 1, "Elu");
    for (const auto& at : e.attribute())
      if (at.name() == "alpha" && at.f() != 1.0f) fail_node(k + 1, "Elu with alpha = 1");
  }
  if (a.layers.empty()) fail_node(3, "Gemm");
  if (g.node(g.node_size() - 1).op_type() != "Gemm" || g.node(g.node_size() - 1).output(0) != kOnnxOutput)
    fail_node(g.node_size() - 1, "a final Gemm writing 'actions'");
  a.action_dim = prev;
  if (a.obs_denom.size() != a.obs_mean.size()) throw std::runtime_error(path + ": normalizer sizes differ");
  return a;
}

#endif

}  // namespace onnx_actor
