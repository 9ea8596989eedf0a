// Kullback-Leibler divergence between two histograms on the same bins.
#pragma once

#include <span>

namespace eqbench::stats {

// D(P || Q) = sum_i p_i ln(p_i / q_i) in nats, after normalizing both histograms to sum 1 (so raw
// counts work). Zero handling: every bin first gets `epsilon` added in both histograms (additive
// smoothing; default 0, none); then a bin with p_i = 0 contributes 0, and a bin with p_i > 0 and
// q_i = 0 makes the divergence +infinity. Throws std::invalid_argument when the lengths differ,
// are 0, a count is negative or not finite, epsilon < 0, or a histogram sums to 0.
double KlDivergence(std::span<const double> p_hist, std::span<const double> q_hist, double epsilon = 0.0);

}  // namespace eqbench::stats
