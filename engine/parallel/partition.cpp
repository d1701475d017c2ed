#include "engine/parallel/partition.h"

#include <algorithm>
#include <cmath>

namespace decm {

void Partition::split(int threads, const std::int32_t* pi, std::int64_t P, std::int64_t N, const std::int32_t* cand,
                      std::int64_t n_cand) {
  const auto team = static_cast<std::size_t>(std::max(1, threads));
  if (share_.size() != team) {
    share_.assign(team, 1.0 / static_cast<double>(team));
    block_start_.assign(team + 1, -1);
  }
  pairs_ = P;
  const std::int64_t blocks = (P + kBlock - 1) / kBlock;
  // A boundary moves only when the share wants it a whole block away: rounded, it would
  // flip between two neighbouring blocks every few steps, handing a block's elements and
  // their cache lines to the other core each time.
  double acc = 0;
  block_start_[0] = 0;
  for (std::size_t t = 0; t + 1 < team; ++t) {
    acc += share_[t];
    const double want = acc * static_cast<double>(blocks);
    std::int64_t& at = block_start_[t + 1];
    if (at < 0 || !(std::abs(want - static_cast<double>(at)) < 1.0)) at = std::llround(want);
    at = std::clamp<std::int64_t>(at, block_start_[t], blocks);
  }
  block_start_[team] = blocks;
  elem_start_.assign(team + 1, N);
  cand_start_.assign(team + 1, n_cand);
  for (std::size_t t = 0; t < team; ++t) {
    const std::int64_t p = block_start_[t] * kBlock;
    const auto ti = static_cast<std::int64_t>(t), nt = static_cast<std::int64_t>(team);
    elem_start_[t] = P == 0 ? N * ti / nt : t == 0 ? 0 : p < P ? std::max<std::int64_t>(elem_start_[t - 1], pi[p]) : N;
    cand_start_[t] = std::lower_bound(cand, cand + n_cand, static_cast<std::int32_t>(elem_start_[t])) - cand;
  }
}

Range Partition::pairs(int t) const {
  const auto u = static_cast<std::size_t>(t);
  return {std::min(pairs_, block_start_[u] * kBlock), std::min(pairs_, block_start_[u + 1] * kBlock)};
}
Range Partition::elements(int t) const {
  const auto u = static_cast<std::size_t>(t);
  return {elem_start_[u], elem_start_[u + 1]};
}
Range Partition::candidates(int t) const {
  const auto u = static_cast<std::size_t>(t);
  return {cand_start_[u], cand_start_[u + 1]};
}

void Partition::rebalance(const std::vector<double>& busy_s) {
  const std::size_t team = share_.size();
  if (busy_s.size() < team) return;
  double total_rate = 0;
  for (std::size_t t = 0; t < team; ++t) {
    if (!(busy_s[t] > 0)) return;
    total_rate += share_[t] / busy_s[t];
  }
  double sum = 0;
  for (std::size_t t = 0; t < team; ++t) {
    const double target = share_[t] / busy_s[t] / total_rate;
    share_[t] = std::clamp(share_[t] + 0.1 * (target - share_[t]), 0.25 / static_cast<double>(team),
                           4.0 / static_cast<double>(team));
    sum += share_[t];
  }
  for (double& s : share_) s /= sum;
}

}  // namespace decm
