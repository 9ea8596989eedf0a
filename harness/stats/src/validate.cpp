#include "validate.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

namespace eqbench::stats::detail {

namespace {

void RequireFinite(std::string_view what, std::string_view name, std::span<const double> x) {
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(x[i])) {
      throw std::invalid_argument(std::string(what) + ": " + std::string(name) + "[" + std::to_string(i) + "] is " +
                                  (std::isnan(x[i]) ? "NaN" : "infinite"));
    }
  }
}

}  // namespace

void RequireSample(std::string_view what, std::span<const double> x, std::size_t min_size) {
  if (x.size() < min_size) {
    throw std::invalid_argument(std::string(what) + ": needs at least " + std::to_string(min_size) + " value" +
                                (min_size == 1 ? "" : "s") + ", got " + std::to_string(x.size()));
  }
  RequireFinite(what, "x", x);
}

void RequirePairs(std::string_view what, std::span<const double> a, std::span<const double> b, std::size_t min_pairs) {
  if (a.size() != b.size()) {
    throw std::invalid_argument(std::string(what) + ": the samples have different lengths (a has " +
                                std::to_string(a.size()) + " values, b has " + std::to_string(b.size()) +
                                "); paired data need one b per a");
  }
  if (a.size() < min_pairs) {
    throw std::invalid_argument(std::string(what) + ": needs at least " + std::to_string(min_pairs) + " pairs, got " +
                                std::to_string(a.size()));
  }
  RequireFinite(what, "a", a);
  RequireFinite(what, "b", b);
}

}  // namespace eqbench::stats::detail
