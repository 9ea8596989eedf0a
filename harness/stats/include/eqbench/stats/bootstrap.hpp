// Bootstrap confidence intervals (percentile and BCa) of a statistic of one sample.
//
// Resampling draws indices with eqbench::sdk::Rng (std::mt19937_64, whose output sequence the C++
// standard fixes, and its own unbiased bounded-integer mapping, Rng::UniformInt: rejection of the
// 2^64 mod n lowest draws, then modulo), so an interval depends only on the data, the statistic,
// the options and the seed, never on the standard library.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <string_view>

namespace eqbench::stats {

enum class BootstrapMethod {
  kPercentile,  // the alpha/2 and 1 - alpha/2 quantiles of the replicates
  kBca,         // bias-corrected and accelerated (Efron 1987): z0 from the replicates, a from the jackknife
};

// "percentile", "bca".
std::string_view ToString(BootstrapMethod method);

struct BootstrapOptions {
  BootstrapMethod method = BootstrapMethod::kBca;
  std::size_t resamples = 10000;  // B replicates (at least 100)
  double confidence = 0.95;       // two-sided level in (0, 1)
  std::uint64_t seed = 0;
};

struct Interval {
  double estimate = 0.0;  // the statistic of the sample itself
  double low = 0.0;
  double high = 0.0;
  double confidence = 0.95;
  BootstrapMethod method = BootstrapMethod::kBca;  // the method that produced low/high
  std::size_t resamples = 0;
  // BCa is undefined when no replicate (or every replicate) lies below the estimate, or when
  // the acceleration makes 1 - a z non-positive; the percentile interval is returned then, and
  // `message` says so.
  std::string message;
};

// Quantiles of the replicates are taken with linear interpolation between order statistics
// (numpy's default, R type 7). Throws std::invalid_argument for fewer than 2 values, a value that
// is not finite, resamples < 100, or a confidence outside (0, 1); the statistic must return a
// finite number for every resample (else std::invalid_argument).
Interval BootstrapCi(std::span<const double> x, const std::function<double(std::span<const double>)>& statistic,
                     const BootstrapOptions& options);

}  // namespace eqbench::stats
