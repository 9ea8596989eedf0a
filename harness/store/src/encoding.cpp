#include "encoding.hpp"

#include <fmt/format.h>

#include <array>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>

#include <nlohmann/json.hpp>

namespace eqbench::store::detail {

namespace {

constexpr std::array<std::string_view, 3> kStatusNames = {"ok", "failed", "incomplete"};

}  // namespace

}  // namespace eqbench::store::detail

namespace eqbench::store {

std::string_view ToString(TrialStatus status) { return detail::kStatusNames.at(static_cast<std::size_t>(status)); }

}  // namespace eqbench::store

namespace eqbench::store::detail {

std::string FormatTimestamp(Timestamp time) {
  const auto day = std::chrono::floor<std::chrono::days>(time);
  const std::chrono::year_month_day date{day};
  const std::chrono::hh_mm_ss clock{time - day};
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}.{:03}Z", static_cast<int>(date.year()),
                     static_cast<unsigned>(date.month()), static_cast<unsigned>(date.day()), clock.hours().count(),
                     clock.minutes().count(), clock.seconds().count(), clock.subseconds().count());
}

std::optional<Timestamp> ParseTimestamp(std::string_view text) {
  const std::string terminated(text);
  int year = 0;
  unsigned month = 0, day = 0;
  int hours = 0, minutes = 0, seconds = 0, milliseconds = 0, length = 0;
  if (std::sscanf(terminated.c_str(), "%4d-%2u-%2uT%2d:%2d:%2d.%3dZ%n", &year, &month, &day, &hours, &minutes, &seconds,
                  &milliseconds, &length) != 7 ||
      static_cast<std::size_t>(length) != text.size())
    return std::nullopt;
  const std::chrono::year_month_day date{std::chrono::year(year), std::chrono::month(month), std::chrono::day(day)};
  if (!date.ok() || hours > 23 || minutes > 59 || seconds > 59) return std::nullopt;
  return Timestamp(std::chrono::sys_days(date)) + std::chrono::hours(hours) + std::chrono::minutes(minutes) +
         std::chrono::seconds(seconds) + std::chrono::milliseconds(milliseconds);
}

std::optional<TrialStatus> ParseTrialStatus(std::string_view text) {
  for (std::size_t i = 0; i < kStatusNames.size(); ++i)
    if (kStatusNames[i] == text) return static_cast<TrialStatus>(i);
  return std::nullopt;
}

std::optional<std::string> CanonicalJsonObject(std::string_view text) {
  const nlohmann::json parsed = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!parsed.is_object()) return std::nullopt;
  return parsed.dump();  // nlohmann's objects are sorted maps: equal options give equal text
}

std::optional<std::vector<double>> DoublesFromBlob(std::span<const std::byte> blob) {
  static_assert(std::endian::native == std::endian::little, "the params column holds little-endian doubles");
  if (blob.size() % sizeof(double) != 0) return std::nullopt;
  std::vector<double> values(blob.size() / sizeof(double));
  std::memcpy(values.data(), blob.data(), blob.size());
  return values;
}

std::vector<double> TraceToDoubles(const std::vector<TracePoint>& trace) {
  std::vector<double> values;
  values.reserve(2 * trace.size());
  for (const TracePoint& p : trace) {
    values.push_back(static_cast<double>(p.evaluation));  // exact: budgets are far below 2^53
    values.push_back(p.best_area_mv_ps);
  }
  return values;
}

std::optional<std::vector<TracePoint>> TraceFromBlob(std::span<const std::byte> blob) {
  const std::optional<std::vector<double>> values = DoublesFromBlob(blob);
  if (!values || values->size() % 2 != 0) return std::nullopt;
  std::vector<TracePoint> trace;
  for (std::size_t i = 0; i < values->size(); i += 2) {
    const double evaluation = (*values)[i];
    if (!(evaluation >= 1.0 && evaluation < 9.0e15) || evaluation != std::floor(evaluation)) return std::nullopt;
    trace.push_back({static_cast<std::int64_t>(evaluation), (*values)[i + 1]});
  }
  return trace;
}

}  // namespace eqbench::store::detail
