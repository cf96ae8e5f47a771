#include "model/conditional_model.hpp"

#include <limits>
#include <nlohmann/json.hpp>

#include "innik/core/file_error.hpp"

namespace innik::detail {
namespace {

std::string layer(int block, int net, int l, const char* part) {
  return "cond.block" + std::to_string(block) + ".net" + std::to_string(net) + ".layer" +
         std::to_string(l) + "." + part;
}
std::string perm(int k) { return "cond.perm" + std::to_string(k); }

const Mlp& subnet(const ConditionalCouplingLayout& b, int j) { return j == 1 ? b.net1 : b.net2; }

}  // namespace

void add_conditional(TensorFile* file, const ConditionalInn<float>& net) {
  const Vec<float>& p = net.params();
  if (!p.allFinite()) throw std::invalid_argument("conditional: parameters must be finite");
  for (std::size_t k = 0; k < net.layout().size(); ++k) {
    for (const int j : {1, 2}) {
      const auto& layers = subnet(net.layout()[k], j).layers();
      for (std::size_t l = 0; l < layers.size(); ++l) {
        const DenseLayout& d = layers[l];
        const int b = static_cast<int>(k), ll = static_cast<int>(l);
        file->tensors[layer(b, j, ll, "weight")] =
            make_tensor(p.data() + d.w_offset, {d.in, d.out});
        file->tensors[layer(b, j, ll, "bias")] = make_tensor(p.data() + d.b_offset, {d.out});
      }
    }
  }
  for (std::size_t k = 0; k < net.permutations().size(); ++k) {
    const auto& q = net.permutations()[k];
    const std::vector<std::int64_t> v(q.begin(), q.end());
    file->tensors[perm(static_cast<int>(k))] = make_tensor(v.data(), {net.dim()});
  }
  file->tensors["cond.mean"] = make_tensor(net.cond_mean().data(), {net.cond_dim()});
  file->tensors["cond.std"] = make_tensor(net.cond_std().data(), {net.cond_dim()});
  const ConditionalInnConfig& c = net.config();
  file->metadata["conditional"] = nlohmann::json{
      {"dof", c.dof},
      {"dim", c.dim},
      {"cond_dim", c.cond_dim},
      {"softflow", c.softflow},
      {"blocks", c.blocks},
      {"hidden", c.hidden},
      {"hidden_layers", c.hidden_layers},
      {"clamp", c.clamp},
      {"pad_std", c.pad_std},
      {"seed", c.seed}}.dump();
}

ConditionalInnConfig read_conditional_config(const TensorFile& file, int dof,
                                             const std::string& path) {
  const std::string& text = file.metadata.at("conditional");
  ConditionalInnConfig c;
  try {
    const auto j = nlohmann::json::parse(text);
    if (!j.is_object()) throw FileError(path, "metadata \"conditional\" is not a JSON object");
    auto integer = [&](const char* key) {
      const auto& v = j.at(key);
      if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() > 1 << 20) {
        throw FileError(path, std::string("metadata \"conditional\": \"") + key +
                                  "\" is not an integer in [0, 2^20]");
      }
      return static_cast<int>(v.get<std::int64_t>());
    };
    c.dof = integer("dof");
    c.dim = integer("dim");
    c.cond_dim = integer("cond_dim");
    c.blocks = integer("blocks");
    c.hidden = integer("hidden");
    c.hidden_layers = integer("hidden_layers");
    if (!j.at("softflow").is_boolean() || !j.at("clamp").is_number() ||
        !j.at("pad_std").is_number() || !j.at("seed").is_number_unsigned()) {
      throw FileError(path,
                      "metadata \"conditional\": softflow, clamp, pad_std or seed "
                      "has the wrong type");
    }
    c.softflow = j.at("softflow");
    c.clamp = j.at("clamp");
    c.pad_std = j.at("pad_std");
    c.seed = j.at("seed");
  } catch (const nlohmann::json::exception& e) {
    throw FileError(path, std::string("metadata \"conditional\": ") + e.what());
  }
  std::string why;
  if (!c.is_valid(&why)) throw FileError(path, "metadata \"conditional\": " + why);
  if (c.dof != dof) {
    throw FileError(path, "metadata \"conditional\": dof " + std::to_string(c.dof) +
                              " differs from the robot's " + std::to_string(dof));
  }
  return c;
}

std::vector<std::tuple<std::string, DType, std::vector<std::int64_t>>> conditional_tensors(
    const ConditionalInnConfig& c) {
  std::vector<std::tuple<std::string, DType, std::vector<std::int64_t>>> out;
  const int d1 = c.dim / 2, d2 = c.dim - d1;
  auto add_net = [&](int k, int j, int in, int o) {
    int prev = in;
    for (int l = 0; l <= c.hidden_layers; ++l) {
      const int next = l == c.hidden_layers ? o : c.hidden;
      out.emplace_back(layer(k, j, l, "weight"), DType::F32, std::vector<std::int64_t>{prev, next});
      out.emplace_back(layer(k, j, l, "bias"), DType::F32, std::vector<std::int64_t>{next});
      prev = next;
    }
  };
  for (int k = 0; k < c.blocks; ++k) {
    add_net(k, 1, d1 + c.cond_dim, 2 * d2);
    add_net(k, 2, d2 + c.cond_dim, 2 * d1);
  }
  for (int k = 0; k + 1 < c.blocks; ++k) {
    out.emplace_back(perm(k), DType::I64, std::vector<std::int64_t>{c.dim});
  }
  out.emplace_back("cond.mean", DType::F64, std::vector<std::int64_t>{c.cond_dim});
  out.emplace_back("cond.std", DType::F64, std::vector<std::int64_t>{c.cond_dim});
  return out;
}

std::shared_ptr<const ConditionalInn<float>> read_conditional(const TensorFile& file,
                                                              const ConditionalInnConfig& c,
                                                              const std::string& path) {
  auto net = std::make_shared<ConditionalInn<float>>(c);
  float* p = net->params().data();
  for (std::size_t k = 0; k < net->layout().size(); ++k) {
    for (const int j : {1, 2}) {
      const auto& layers = subnet(net->layout()[k], j).layers();
      for (std::size_t l = 0; l < layers.size(); ++l) {
        const DenseLayout& d = layers[l];
        const int b = static_cast<int>(k), ll = static_cast<int>(l);
        const auto w = read_f32(file, layer(b, j, ll, "weight"), {d.in, d.out}, path);
        const auto bias = read_f32(file, layer(b, j, ll, "bias"), {d.out}, path);
        std::copy(w.begin(), w.end(), p + d.w_offset);
        std::copy(bias.begin(), bias.end(), p + d.b_offset);
      }
    }
  }
  std::vector<std::vector<int>> perms;
  for (int k = 0; k + 1 < c.blocks; ++k) {
    const auto raw = read_i64(file, perm(k), {c.dim}, path);
    std::vector<int> q(c.dim);
    for (int i = 0; i < c.dim; ++i) {
      if (raw[i] < 0 || raw[i] >= c.dim) {
        throw FileError(path, "tensor \"" + perm(k) + "\" is not a permutation");
      }
      q[i] = static_cast<int>(raw[i]);
    }
    perms.push_back(std::move(q));
  }
  const auto mean = read_f64(file, "cond.mean", {c.cond_dim}, path);
  const auto std = read_f64(file, "cond.std", {c.cond_dim}, path);
  try {
    net->set_permutations(std::move(perms));
    net->set_normalization(Eigen::Map<const Eigen::VectorXd>(mean.data(), c.cond_dim),
                           Eigen::Map<const Eigen::VectorXd>(std.data(), c.cond_dim));
  } catch (const std::invalid_argument& e) {
    throw FileError(path, std::string("conditional: ") + e.what());
  }
  return net;
}

}  // namespace innik::detail
