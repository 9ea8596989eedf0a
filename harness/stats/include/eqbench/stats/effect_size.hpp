// Standardized effect sizes of paired samples (d = a - b). Both throw std::invalid_argument when
// the lengths differ, n < 2 or a value is not finite. A zero standardizer gives +-infinity, or NaN
// when the mean difference is 0 too.
#pragma once

#include <span>

namespace eqbench::stats {

// Cohen's d_z = mean(d) / sd(d), sd with ddof 1 (= t / sqrt(n) of the paired t-test).
double CohensDz(std::span<const double> a, std::span<const double> b);

// Cohen's d_av = mean(d) / ((sd(a) + sd(b)) / 2), sds with ddof 1 (Lakens 2013, eq. 10): the
// "average SD" standardizer, for comparison with papers that report a "Cohen's d" on paired data.
// (pingouin's paired cohen_d uses sqrt((sd(a)^2 + sd(b)^2) / 2) instead.)
double CohensDav(std::span<const double> a, std::span<const double> b);

}  // namespace eqbench::stats
