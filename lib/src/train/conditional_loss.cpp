#include "innik/train/conditional_loss.hpp"

#include <atomic>
#include <stdexcept>
#include <string>

namespace innik {
namespace {

constexpr int kMaxChunks = 16;
constexpr Eigen::Index kMinChunkRows = 64;

// First row of chunk i of `chunks` over `rows` (also: first parameter of
// thread i's share of the gradient sum).
Eigen::Index chunk_start(Eigen::Index rows, int chunks, int i) { return rows * i / chunks; }

}  // namespace

int conditional_chunks(Eigen::Index batch) {
  int n = 1;
  while (n < kMaxChunks && batch / (2 * n) >= kMinChunkRows) n *= 2;
  return n;
}

template <typename T>
ConditionalLossParts conditional_nll(const ConditionalInn<T>& net, const ConstRowMatRef<T>& theta,
                                     const ConstRowMatRef<T>& cond, ConditionalLossWorkspace<T>& ws,
                                     T* grad) {
  const Eigen::Index B = theta.rows();
  if (B < 1) throw std::invalid_argument("theta: the batch is empty");
  if (cond.rows() != B) {
    throw std::invalid_argument("cond: expected " + std::to_string(B) + " rows (theta's), got " +
                                std::to_string(cond.rows()));
  }
  const int chunks = conditional_chunks(B);
  const int threads = ws.pool ? ws.pool->size() : 1;
  ws.scratch.resize(2 * static_cast<std::size_t>(threads));
  ws.latent_sums.resize(chunks);
  ws.log_det_sums.resize(chunks);
  if (grad) {
    ws.chunk_grads.resize(chunks - 1);
    for (Vec<T>& g : ws.chunk_grads) g.resize(net.num_params());
  }
  const Eigen::Index small = B / chunks;
  auto run_chunk = [&](int thread, int i) {
    const Eigen::Index r0 = chunk_start(B, chunks, i);
    const Eigen::Index rows = chunk_start(B, chunks, i + 1) - r0;
    auto& s = ws.scratch[2 * thread + (rows == small ? 0 : 1)];
    s.z.resize(rows, net.dim());
    s.log_det.resize(rows);
    net.forward(theta.middleRows(r0, rows), cond.middleRows(r0, rows), s.z, s.net,
                s.log_det.data());
    // Accumulated in double: float sums of 10^3 terms lose digits the
    // validation curve needs.
    ws.latent_sums[i] = 0.5 * s.z.template cast<double>().squaredNorm();
    ws.log_det_sums[i] = s.log_det.template cast<double>().sum();
    if (!grad) return;
    T* g = grad;
    if (i > 0) {
      ws.chunk_grads[i - 1].setZero();
      g = ws.chunk_grads[i - 1].data();
    }
    s.d_z = s.z / T(B);
    s.d_log_det.setConstant(rows, T(-1) / T(B));
    net.backward_forward(s.d_z, s.d_log_det.data(), s.net, g, nullptr, nullptr);
  };
  // Chunks are handed out as threads come free (a thread the shared machine
  // holds up leaves its share to the others); which thread runs a chunk
  // changes nothing but its scratch.
  std::atomic<int> next{0};
  auto lane = [&](int thread) {
    for (int i; (i = next.fetch_add(1, std::memory_order_relaxed)) < chunks;) run_chunk(thread, i);
  };
  // Each thread adds a fixed range of parameters, chunk by chunk in order:
  // every sum has the same terms in the same order for any thread count.
  auto reduce = [&](int thread) {
    const Eigen::Index n = net.num_params();
    const Eigen::Index j0 = chunk_start(n, threads, thread);
    Eigen::Map<Vec<T>> g(grad + j0, chunk_start(n, threads, thread + 1) - j0);
    for (const Vec<T>& c : ws.chunk_grads) g += c.segment(j0, g.size());
  };
  if (ws.pool) {
    ws.pool->run(lane);
    if (grad && chunks > 1) ws.pool->run(reduce);
  } else {
    lane(0);
    if (grad && chunks > 1) reduce(0);
  }
  double latent = 0, log_det = 0;
  for (int i = 0; i < chunks; ++i) {
    latent += ws.latent_sums[i];
    log_det += ws.log_det_sums[i];
  }
  ConditionalLossParts parts;
  parts.latent = latent / double(B);
  parts.log_det = log_det / double(B);
  parts.total = parts.latent - parts.log_det;
  return parts;
}

template ConditionalLossParts conditional_nll<float>(const ConditionalInn<float>&,
                                                     const ConstRowMatRef<float>&,
                                                     const ConstRowMatRef<float>&,
                                                     ConditionalLossWorkspace<float>&, float*);
template ConditionalLossParts conditional_nll<double>(const ConditionalInn<double>&,
                                                      const ConstRowMatRef<double>&,
                                                      const ConstRowMatRef<double>&,
                                                      ConditionalLossWorkspace<double>&, double*);

}  // namespace innik
