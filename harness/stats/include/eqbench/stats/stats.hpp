// The statistics library (eqbench_stats): every header; no I/O. Definitions: docs/statistics.md.
#pragma once

#include "eqbench/stats/alternative.hpp"
#include "eqbench/stats/bootstrap.hpp"
#include "eqbench/stats/clustering.hpp"
#include "eqbench/stats/correlation.hpp"
#include "eqbench/stats/descriptive.hpp"
#include "eqbench/stats/divergence.hpp"
#include "eqbench/stats/effect_size.hpp"
#include "eqbench/stats/p_adjust.hpp"
#include "eqbench/stats/t_test.hpp"
#include "eqbench/stats/wilcoxon.hpp"
