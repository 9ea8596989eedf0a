// Model-based equalization, what PyBERT-style link tools do, as the non-learning reference: estimate
// the channel from the window's own input/output pair, then set the equalizer from that model
// instead of searching. Zero forcing for the DFE, minimum residual ISI for the CTLE:
//   1. h = argmin ||d_o - offset - h * d_i||^2 + ridge ||h||^2 (pulse_response.cpp);
//   2. the symbol response g = (swing(d_i)/2) h * rect(UI): a decision b = +-1 adds b g(t);
//   3. CTLE (ctle-dfe4 only): with the CTLE c, q = c * g; minimize the residual ISI
//        sum over k in [-pre, -1] and [taps+1, post] of (q(t0 + k UI) / q(t0))^2,
//      t0 the peak of q, over (f_z, f_p, G_p) with Ceres (bounded, numeric derivatives, several
//      starts); the k = 1..taps post-cursors are the DFE's to cancel. The ratio does not see the DC
//      gain, and the eye area is absolute, so G_dc stays at its largest value (p_1 = 1);
//   4. DFE: w_i = q(t0 + i UI), the zero-forcing weights, mapped to normalized taps by the task's
//      equalizer model (clipped to the taps' ranges).
// It spends no objective evaluations: the whole answer comes from the model.
#include <ceres/ceres.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/plugin.hpp"
#include "pulse_response.hpp"

namespace eqbench::plugins {

// Hyperparameters (the paper has no model-based method: every default is ours).
struct ModelBasedConfig {
  model_based::EstimateOptions estimate;  // its defaults
  int precursors = 2;
  int postcursors = 10;
  std::size_t ctle_starts = 4;
};

const sdk::FieldTable<ModelBasedConfig>& ModelBasedFields() {
  using C = ModelBasedConfig;
  using E = model_based::EstimateOptions;
  constexpr sdk::OptionOrigin kOurs = sdk::OptionOrigin::kOurs;
  static const auto fields =
      sdk::FieldTable<C>()
          .Include(&C::estimate, sdk::FieldTable<E>()
                                     .Int(&E::lags_before, "lags_before", 0, 1000, kOurs,
                                          "impulse-response taps before the channel's delay (samples)")
                                     .Int(&E::lags_after, "lags_after", 16, 4000, kOurs,
                                          "impulse-response taps after the delay (samples): dispersion and reflections")
                                     .Int(&E::max_delay_samples, "max_delay", 1, 100'000, kOurs,
                                          "the channel's flight time is searched up to this many samples")
                                     .Double(&E::ridge, "ridge", 0.0, 1.0, kOurs,
                                             "Tikhonov weight of the least squares, relative to the input power"))
          .Int(&C::precursors, "precursors", 0, 8, kOurs, "pre-cursors counted as residual ISI by the CTLE fit")
          .Int(&C::postcursors, "postcursors", 5, 40, kOurs,
               "post-cursors counted (those beyond the DFE's taps are residual ISI)")
          .Int(&C::ctle_starts, "ctle_starts", 1, 16, kOurs,
               "starting points of the CTLE fit (the best result is kept)");
  return fields;
}

sdk::OptionsSchema ModelBasedSchema() { return ModelBasedFields().Schema(); }

namespace {

using model_based::Cursors;
using model_based::PeakIndex;

// The CTLE's three free parameters (f_z, f_p, G_p) in [0,1] with G_dc's p_1 = 1.
constexpr int kCtleFree = 3;
constexpr std::array<std::array<double, kCtleFree>, 16> kCtleStarts = {{
    {0.5, 0.5, 0.5},
    {0.2, 0.8, 0.9},
    {0.8, 0.2, 0.3},
    {0.5, 0.5, 1.0},
    {0.1, 0.1, 0.7},
    {0.9, 0.9, 0.7},
    {0.3, 0.6, 0.2},
    {0.7, 0.4, 0.8},
    {0.0, 0.5, 1.0},
    {1.0, 0.5, 1.0},
    {0.5, 0.0, 0.6},
    {0.5, 1.0, 0.6},
    {0.2, 0.2, 0.2},
    {0.8, 0.8, 0.4},
    {0.4, 0.3, 0.5},
    {0.6, 0.7, 0.5},
}};

std::array<double, 4> CtleParams01(const double* free) { return {1.0, free[0], free[1], free[2]}; }

// The pulse after the front end, its peak, and the cursors around it.
struct ShapedPulse {
  std::vector<double> pulse;
  double peak = 0.0;
};

class PulseShaper {
 public:
  PulseShaper(sdk::EqualizerModel& model, const std::vector<double>& pulse)
      : model_(model), pulse_in_(pulse.begin(), pulse.end()), out_(pulse.size()) {}

  ShapedPulse Shape(std::span<const double> front_end01) {
    model_.ApplyFrontEnd(front_end01, pulse_in_, out_);
    ShapedPulse shaped{.pulse = std::vector<double>(out_.begin(), out_.end())};
    shaped.peak = PeakIndex(shaped.pulse);
    return shaped;
  }

 private:
  sdk::EqualizerModel& model_;
  std::vector<float> pulse_in_;
  std::vector<float> out_;
};

// Residual ISI of the shaped pulse relative to its main cursor, as Ceres residuals.
struct ResidualIsi {
  PulseShaper* shaper;
  double ui_samples;
  int precursors, taps, postcursors;

  int residuals() const { return precursors + (postcursors - taps); }

  bool operator()(const double* free, double* residual) const {
    // Central differences at a bound step out of the box: the CTLE is taken at the bound there.
    std::array<double, kCtleFree> inside{};
    for (int i = 0; i < kCtleFree; ++i) inside[i] = std::clamp(free[i], 0.0, 1.0);
    const std::array<double, 4> params = CtleParams01(inside.data());
    const ShapedPulse shaped = shaper->Shape(params);
    const std::vector<double> c = Cursors(shaped.pulse, shaped.peak, ui_samples, -precursors, postcursors);
    const double main = c[static_cast<std::size_t>(precursors)];
    if (!(main > 0.0)) return false;
    int r = 0;
    for (int k = -precursors; k <= postcursors; ++k) {
      if (k >= 0 && k <= taps) continue;
      residual[r++] = c[static_cast<std::size_t>(k + precursors)] / main;
    }
    return true;
  }
};

}  // namespace

class ModelBased final : public sdk::Optimizer {
 public:
  static constexpr sdk::MethodKind kKind = sdk::MethodKind::kModel;

  explicit ModelBased(const sdk::Options& options) : config_(ModelBasedFields().Read(options)) {}

  sdk::OptimizeResult Optimize(sdk::Task& task) override {
    if (task.equalizer == nullptr) return Failed("the task has no equalizer model (the harness always gives one)");
    if (task.input_v.size() != task.window_v.size())
      return Failed("the task has no transmitted window d_i of the received window's length");
    sdk::EqualizerModel& model = *task.equalizer;
    const int taps = static_cast<int>(model.dfe_taps());
    if (config_.postcursors <= taps)
      return Failed("postcursors must exceed the DFE's " + std::to_string(taps) + " taps");

    const double ui_samples = task.ui_ps / task.dt_ps;
    const model_based::ImpulseEstimate impulse =
        model_based::EstimateImpulse(task.input_v, task.window_v, config_.estimate);
    const double half_swing = 0.5 * model_based::Swing(task.input_v);
    const std::vector<double> pulse = model_based::PulseResponse(
        impulse, half_swing, ui_samples, static_cast<std::size_t>(std::ceil((config_.postcursors + 1) * ui_samples)));
    PulseShaper shaper(model, pulse);

    std::vector<double> front_end;
    std::string how = "zero-forcing DFE";
    if (model.front_end_params() == CtleParams01(kCtleStarts[0].data()).size()) {
      std::array<double, kCtleFree> best{};
      const double cost = FitCtle(shaper, ui_samples, taps, best);
      const std::array<double, 4> ctle = CtleParams01(best.data());
      front_end.assign(ctle.begin(), ctle.end());
      how = "CTLE at residual ISI " + std::to_string(std::sqrt(2.0 * cost)) + " of the main cursor, " + how;
    } else if (model.front_end_params() != 0) {
      return Failed("an equalizer front end of " + std::to_string(model.front_end_params()) +
                    " parameters is not a CTLE this method models");
    }

    const ShapedPulse shaped = shaper.Shape(front_end);
    const std::vector<double> weights = Cursors(shaped.pulse, shaped.peak, ui_samples, 1, taps);
    std::vector<double> answer = front_end;
    const std::vector<double> dfe = model.DfeTapsFor(front_end, weights);
    answer.insert(answer.end(), dfe.begin(), dfe.end());
    return {answer, sdk::Status::kConverged, 0,
            how + " from a " + std::to_string(impulse.h.size()) + "-tap channel estimate"};
  }

 private:
  static sdk::OptimizeResult Failed(std::string message) { return {{}, sdk::Status::kFailed, 0, std::move(message)}; }

  // The least residual ISI over the starts and the flat CTLE (G_p = 0, which no gradient leaves);
  // `best` gets the free CTLE parameters, the return value the cost, half the sum of squared
  // residuals as Ceres counts it.
  double FitCtle(PulseShaper& shaper, double ui_samples, int taps, std::array<double, kCtleFree>& best) const {
    const ResidualIsi flat_isi{&shaper, ui_samples, config_.precursors, taps, config_.postcursors};
    best = {0.5, 0.5, 0.0};
    std::vector<double> flat_residuals(static_cast<std::size_t>(flat_isi.residuals()));
    double best_cost = std::numeric_limits<double>::infinity();
    if (flat_isi(best.data(), flat_residuals.data())) {
      best_cost = 0.0;
      for (double r : flat_residuals) best_cost += 0.5 * r * r;
    }
    for (std::size_t s = 0; s < config_.ctle_starts; ++s) {
      std::array<double, kCtleFree> x = kCtleStarts[s];
      auto* isi = new ResidualIsi{&shaper, ui_samples, config_.precursors, taps, config_.postcursors};
      const int residuals = isi->residuals();
      ceres::Problem problem;
      problem.AddResidualBlock(
          new ceres::NumericDiffCostFunction<ResidualIsi, ceres::CENTRAL, ceres::DYNAMIC, kCtleFree>(
              isi, ceres::TAKE_OWNERSHIP, residuals),
          nullptr, x.data());
      for (int i = 0; i < kCtleFree; ++i) {
        problem.SetParameterLowerBound(x.data(), i, 0.0);
        problem.SetParameterUpperBound(x.data(), i, 1.0);
      }
      ceres::Solver::Options options;
      options.max_num_iterations = 50;
      options.logging_type = ceres::SILENT;
      options.num_threads = 1;
      ceres::Solver::Summary summary;
      ceres::Solve(options, &problem, &summary);
      if (summary.IsSolutionUsable() && summary.final_cost < best_cost) {
        best_cost = summary.final_cost;
        best = x;
      }
    }
    return best_cost;
  }

  const ModelBasedConfig config_;
};

}  // namespace eqbench::plugins

EQBENCH_PLUGIN(eqbench::plugins::ModelBased, "model-based", "1.0.0",
               "Model-based equalization: channel estimated by least squares from d_i/d_o, zero-forcing DFE, CTLE by "
               "least residual ISI (Ceres)",
               eqbench::plugins::ModelBasedSchema)
