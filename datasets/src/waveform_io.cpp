#include "eqbench/datasets/waveform_io.hpp"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <system_error>

#include <fmt/format.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/signal.hpp"

namespace eqbench {

namespace fs = std::filesystem;

// Samples are copied to and from files with memcpy: the bytes are little-endian only on a
// little-endian host.
static_assert(std::endian::native == std::endian::little, "the .npy code assumes a little-endian host");

// ---------------------------------------------------------------------------------------------
// Text helpers

std::string ReadFileBytes(const fs::path& path) {
  std::error_code error;
  if (fs::is_directory(path, error)) throw InputError(path.string(), "is a directory, not a file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path.string(), "cannot open: " + std::string(std::strerror(errno)));
  const auto size = fs::file_size(path, error);
  if (error) throw InputError(path.string(), "cannot read: " + error.message());
  std::string bytes(size, '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(size));
  if (static_cast<std::uintmax_t>(in.gcount()) != size) throw InputError(path.string(), "read failed");
  return bytes;
}

std::vector<std::string_view> SplitLines(std::string_view text) {
  std::vector<std::string_view> lines;
  std::size_t start = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    if (text[i] != '\n' && text[i] != '\r') continue;
    lines.push_back(text.substr(start, i - start));
    if (text[i] == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
    start = i + 1;
  }
  if (start < text.size()) lines.push_back(text.substr(start));
  return lines;
}

std::optional<double> ParseNumber(std::string_view token) {
  // from_chars refuses a leading '+', which number writers often emit.
  if (token.size() > 1 && token.front() == '+' && token[1] != '-' && token[1] != '+') token.remove_prefix(1);
  double value = 0.0;
  const auto [end, error] = std::from_chars(token.data(), token.data() + token.size(), value);
  if (error != std::errc() || end != token.data() + token.size() || token.empty()) return std::nullopt;
  return value;
}

namespace {

std::string_view Trim(std::string_view text) {
  const auto first = text.find_first_not_of(" \t");
  if (first == std::string_view::npos) return {};
  const auto last = text.find_last_not_of(" \t");
  return text.substr(first, last - first + 1);
}

std::string Lowercase(std::string_view text) {
  std::string lower(text);
  std::transform(lower.begin(), lower.end(), lower.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return lower;
}

// "NaN", "+Inf" or "-Inf" for messages about non-finite samples.
std::string NonFiniteName(double value) {
  if (std::isnan(value)) return "NaN";
  return value > 0 ? "+Inf" : "-Inf";
}

bool FitsFloat(double value) { return std::abs(value) <= static_cast<double>(std::numeric_limits<float>::max()); }

// ---------------------------------------------------------------------------------------------
// .npy

constexpr std::string_view kNpyMagic = "\x93NUMPY";

// The three entries of an .npy header dict, with the file offsets of their values for messages.
struct NpyHeader {
  std::string descr;
  bool fortran_order = false;
  std::vector<std::uint64_t> shape;
  std::size_t descr_offset = 0;
  std::size_t fortran_order_offset = 0;
  std::size_t shape_offset = 0;
};

// Parses the header, a Python dict literal such as
//   {'descr': '<f4', 'fortran_order': False, 'shape': (10000,), }
// with exactly the keys 'descr', 'fortran_order' and 'shape' in any order.
class NpyHeaderParser {
 public:
  NpyHeaderParser(std::string_view text, std::size_t file_offset, const std::string& name)
      : text_(text), file_offset_(file_offset), name_(name) {}

  NpyHeader Parse() {
    NpyHeader header;
    bool seen_descr = false, seen_fortran_order = false, seen_shape = false;
    Expect('{');
    while (!Consume('}')) {
      const std::size_t key_offset = Offset();
      const std::string key = ParseString();
      Expect(':');
      SkipSpace();
      const std::size_t value_offset = Offset();
      auto mark_seen = [&](bool& seen) {
        if (seen) FailAt(key_offset, "key '" + key + "' appears twice");
        seen = true;
      };
      if (key == "descr") {
        mark_seen(seen_descr);
        if (Peek() != '\'' && Peek() != '"') Fail("descr must be a string such as '<f4'");
        header.descr = ParseString();
        header.descr_offset = value_offset;
      } else if (key == "fortran_order") {
        mark_seen(seen_fortran_order);
        header.fortran_order = ParseBool();
        header.fortran_order_offset = value_offset;
      } else if (key == "shape") {
        mark_seen(seen_shape);
        header.shape = ParseShape();
        header.shape_offset = value_offset;
      } else {
        FailAt(key_offset, "unknown key '" + key + "' (expected descr, fortran_order, shape)");
      }
      if (!Consume(',')) {
        Expect('}');
        break;
      }
    }
    SkipSpace();
    if (position_ != text_.size()) Fail("unexpected text after the header dict");
    if (!seen_descr || !seen_fortran_order || !seen_shape) {
      FailAt(file_offset_, "header lacks one of the keys descr, fortran_order, shape");
    }
    return header;
  }

 private:
  std::size_t Offset() const { return file_offset_ + position_; }
  char Peek() const { return position_ < text_.size() ? text_[position_] : '\0'; }

  [[noreturn]] void FailAt(std::size_t file_offset, const std::string& problem) const {
    throw InputError::AtByte(name_, file_offset, problem);
  }
  [[noreturn]] void Fail(const std::string& problem) const { FailAt(Offset(), problem); }

  void SkipSpace() {
    while (position_ < text_.size() && (text_[position_] == ' ' || text_[position_] == '\t' ||
                                        text_[position_] == '\n' || text_[position_] == '\r')) {
      ++position_;
    }
  }

  // Skips space, then consumes `c` if it is next.
  bool Consume(char c) {
    SkipSpace();
    if (Peek() != c) return false;
    ++position_;
    return true;
  }

  void Expect(char c) {
    if (!Consume(c)) Fail(std::string("expected '") + c + "' in the header");
  }

  // A quoted string without escapes ('...' or "...").
  std::string ParseString() {
    SkipSpace();
    const char quote = Peek();
    if (quote != '\'' && quote != '"') Fail("expected a quoted string in the header");
    const std::size_t end = text_.find(quote, position_ + 1);
    if (end == std::string_view::npos) Fail("unterminated string in the header");
    const std::string_view content = text_.substr(position_ + 1, end - position_ - 1);
    if (content.find('\\') != std::string_view::npos) Fail("escapes in header strings are not supported");
    // Keys and dtypes are quoted in messages, which must stay on one line.
    if (std::any_of(content.begin(), content.end(), [](unsigned char c) { return std::iscntrl(c); })) {
      Fail("control character in a header string");
    }
    position_ = end + 1;
    return std::string(content);
  }

  bool ParseBool() {
    const std::string_view rest = text_.substr(position_);
    if (rest.starts_with("True")) {
      position_ += 4;
      return true;
    }
    if (rest.starts_with("False")) {
      position_ += 5;
      return false;
    }
    Fail("fortran_order must be True or False");
  }

  // A tuple of non-negative integers: (), (n,), (n, m), ... Python 2 writers appended 'L'.
  std::vector<std::uint64_t> ParseShape() {
    const std::size_t open = Offset();
    Expect('(');
    std::vector<std::uint64_t> shape;
    bool trailing_comma = false;
    while (!Consume(')')) {
      SkipSpace();
      std::uint64_t extent = 0;
      const char* begin = text_.data() + position_;
      const auto [end, error] = std::from_chars(begin, text_.data() + text_.size(), extent);
      if (error == std::errc::result_out_of_range) Fail("shape extent is too large");
      if (error != std::errc() || end == begin) Fail("shape must be a tuple of non-negative integers");
      position_ += static_cast<std::size_t>(end - begin);
      if (Peek() == 'L') ++position_;
      shape.push_back(extent);
      trailing_comma = Consume(',');
      if (!trailing_comma) {
        Expect(')');
        break;
      }
    }
    if (shape.size() == 1 && !trailing_comma) FailAt(open, "shape (n) is not a tuple (numpy writes (n,))");
    return shape;
  }

  std::string_view text_;
  std::size_t position_ = 0;
  std::size_t file_offset_;
  const std::string& name_;
};

std::string ShapeText(const std::vector<std::uint64_t>& shape) {
  std::string text = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) text += (i ? ", " : "") + std::to_string(shape[i]);
  return text + (shape.size() == 1 ? ",)" : ")");
}

// Reads `count` samples of type T from `data` (starting at file offset `data_offset`), refusing
// non-finite values and values outside the float32 range.
template <typename T>
std::vector<float> ReadSamples(std::span<const std::byte> data, std::size_t data_offset, std::size_t count,
                               const std::string& name) {
  std::vector<float> samples(count);
  for (std::size_t i = 0; i < count; ++i) {
    T value;
    std::memcpy(&value, data.data() + i * sizeof(T), sizeof(T));
    const std::size_t offset = data_offset + i * sizeof(T);
    if (!std::isfinite(value)) {
      throw InputError::AtByte(name, offset, "sample " + std::to_string(i) + " is " + NonFiniteName(value));
    }
    if (!FitsFloat(static_cast<double>(value))) {
      throw InputError::AtByte(name, offset, "sample " + std::to_string(i) + " does not fit in float32");
    }
    samples[i] = static_cast<float>(value);
  }
  return samples;
}

std::uint32_t LittleEndianAt(std::span<const std::byte> bytes, std::size_t offset, std::size_t width) {
  std::uint32_t value = 0;
  for (std::size_t i = 0; i < width; ++i) value |= std::to_integer<std::uint32_t>(bytes[offset + i]) << (8 * i);
  return value;
}

// ---------------------------------------------------------------------------------------------
// CSV

// Splits a CSV row into fields: at commas or semicolons when the row has any, else at runs of
// whitespace. Fields are trimmed and lose one pair of surrounding double quotes.
std::vector<std::string_view> SplitFields(std::string_view row) {
  std::vector<std::string_view> fields;
  const bool delimited = row.find_first_of(",;") != std::string_view::npos;
  const char* separators = delimited ? ",;" : " \t";
  std::size_t start = 0;
  while (true) {
    const std::size_t end = row.find_first_of(separators, start);
    std::string_view field = Trim(row.substr(start, end == std::string_view::npos ? row.size() - start : end - start));
    // Unquote after the emptiness test: "" is an empty field, not an absent one.
    if (delimited || !field.empty()) {
      if (field.size() >= 2 && field.front() == '"' && field.back() == '"') field = field.substr(1, field.size() - 2);
      fields.push_back(field);
    }
    if (end == std::string_view::npos) break;
    start = end + 1;
  }
  return fields;
}

// What a CSV column holds, and the units a header may name for it (matched without regard to
// case, so "MV" is millivolts: no signal is in megavolts).
enum class Quantity { kTime, kVoltage };

struct Unit {
  std::string_view symbol;  // lower case, as matched
  Quantity quantity;
  double scale;  // picoseconds or volts per unit
};

constexpr Unit kUnits[] = {
    {"s", Quantity::kTime, 1e12},        {"ms", Quantity::kTime, 1e9},        {"us", Quantity::kTime, 1e6},
    {"\xc2\xb5s", Quantity::kTime, 1e6}, {"\xce\xbcs", Quantity::kTime, 1e6}, {"ns", Quantity::kTime, 1e3},
    {"ps", Quantity::kTime, 1.0},        {"fs", Quantity::kTime, 1e-3},       {"v", Quantity::kVoltage, 1.0},
    {"mv", Quantity::kVoltage, 1e-3},
};

const Unit* FindUnit(std::string_view symbol) {
  for (const Unit& unit : kUnits) {
    if (unit.symbol == symbol) return &unit;
  }
  return nullptr;
}

std::string_view QuantityName(Quantity quantity) { return quantity == Quantity::kTime ? "time" : "voltage"; }
std::string_view UnitChoices(Quantity quantity) {
  return quantity == Quantity::kTime ? "s, ms, us, ns, ps or fs" : "V or mV";
}

// The unit a header names for a column that holds `quantity`, nullptr when it names none:
// "time_ps", "t[ns]", "time (us)", "t/s", "v mV", or a bare unit ("V", "ps"). A bracketed unit must
// be known; a suffix that is no unit ("v_out") is part of the name. A unit of the other quantity
// (a time unit on the value column) is refused: the columns are time, then value.
const Unit* HeaderUnit(std::string_view column, Quantity quantity, const std::string& name, std::size_t line) {
  const std::string lower = Lowercase(Trim(column));
  std::optional<std::string_view> symbol;
  bool bracketed = false;
  if (!lower.empty() && (lower.back() == ']' || lower.back() == ')')) {
    const std::size_t open = lower.find_last_of(lower.back() == ']' ? '[' : '(');
    if (open != std::string::npos) {
      symbol = Trim(std::string_view(lower).substr(open + 1, lower.size() - open - 2));
      bracketed = true;
    }
  }
  if (!symbol) {
    const std::size_t separator = lower.find_last_of("_ /");
    symbol = separator == std::string::npos ? std::string_view(lower) : std::string_view(lower).substr(separator + 1);
  }
  const Unit* unit = FindUnit(*symbol);
  if (unit == nullptr) {
    if (!bracketed) return nullptr;
    throw InputError::AtLine(name, line,
                             fmt::format("unknown {} unit '{}' in column '{}' (expected {})", QuantityName(quantity),
                                         *symbol, Trim(column), UnitChoices(quantity)));
  }
  if (unit->quantity != quantity) {
    throw InputError::AtLine(
        name, line,
        fmt::format("column '{}' names a {} unit where the {} is expected (the columns are time, value; or value)",
                    Trim(column), QuantityName(unit->quantity), QuantityName(quantity)));
  }
  return unit;
}

std::string NumberText(double value) { return fmt::format("{:.6g}", value); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// .npy

Waveform ParseNpy(std::span<const std::byte> bytes, const std::string& name) {
  auto fail = [&](std::size_t offset, const std::string& problem) -> InputError {
    return InputError::AtByte(name, offset, problem);
  };
  const std::size_t kPreambleBytes = kNpyMagic.size() + 2;  // magic, major and minor version
  if (bytes.size() < kPreambleBytes || std::memcmp(bytes.data(), kNpyMagic.data(), kNpyMagic.size()) != 0) {
    throw fail(0, "not an .npy file (bad magic)");
  }
  const int major = std::to_integer<int>(bytes[6]);
  const int minor = std::to_integer<int>(bytes[7]);
  if (major < 1 || major > 3 || minor != 0) {
    throw fail(6, "unsupported .npy version " + std::to_string(major) + "." + std::to_string(minor) +
                      " (expected 1.0, 2.0 or 3.0)");
  }
  // Version 1.0 stores the header length in 2 bytes, 2.0 and 3.0 in 4.
  const std::size_t length_width = major == 1 ? 2 : 4;
  const std::size_t header_offset = kPreambleBytes + length_width;
  if (bytes.size() < header_offset) throw fail(kPreambleBytes, "file ends inside the header length");
  const std::size_t header_length = LittleEndianAt(bytes, kPreambleBytes, length_width);
  if (header_length > bytes.size() - header_offset) {
    throw fail(kPreambleBytes, "header length " + std::to_string(header_length) + " runs past the end of the file (" +
                                   std::to_string(bytes.size()) + " bytes)");
  }
  const std::string_view header_text(reinterpret_cast<const char*>(bytes.data()) + header_offset, header_length);
  const NpyHeader header = NpyHeaderParser(header_text, header_offset, name).Parse();

  std::size_t item_bytes = 0;
  if (header.descr == "<f4") {
    item_bytes = 4;
  } else if (header.descr == "<f8") {
    item_bytes = 8;
  } else if (header.descr == ">f4" || header.descr == ">f8") {
    throw fail(header.descr_offset,
               "big-endian dtype '" + header.descr + "' is not supported (expected '<f4' or '<f8')");
  } else {
    throw fail(header.descr_offset, "dtype '" + header.descr + "' is not supported (expected '<f4' or '<f8')");
  }
  if (header.fortran_order)
    throw fail(header.fortran_order_offset, "fortran_order True is not supported (expected C order)");
  if (header.shape.size() != 1) {
    throw fail(header.shape_offset, "shape " + ShapeText(header.shape) + " is " + std::to_string(header.shape.size()) +
                                        "-D (expected a 1-D array)");
  }

  const std::size_t data_offset = header_offset + header_length;
  const std::size_t data_bytes = bytes.size() - data_offset;
  const std::uint64_t count = header.shape[0];
  if (count > data_bytes / item_bytes) {
    throw fail(bytes.size(), "truncated: shape " + ShapeText(header.shape) + " needs " + std::to_string(count) +
                                 " samples but the data hold " + std::to_string(data_bytes / item_bytes));
  }
  if (data_bytes != count * item_bytes) {
    throw fail(data_offset + count * item_bytes,
               std::to_string(data_bytes - count * item_bytes) + " bytes follow the last sample");
  }
  const auto data = bytes.subspan(data_offset);
  Waveform waveform;
  waveform.samples_v = item_bytes == 4 ? ReadSamples<float>(data, data_offset, count, name)
                                       : ReadSamples<double>(data, data_offset, count, name);
  return waveform;
}

std::string EncodeNpy(std::span<const float> samples) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': (" + std::to_string(samples.size()) + ",), }";
  // numpy pads the header with spaces and a final newline so that the data start 64-byte aligned.
  const std::size_t kAlignment = 64;
  const std::size_t unpadded = kNpyMagic.size() + 2 + 2 + header.size() + 1;
  header.append((kAlignment - unpadded % kAlignment) % kAlignment, ' ');
  header += '\n';

  std::string bytes(kNpyMagic);
  bytes += '\x01';  // version 1.0
  bytes += '\x00';
  bytes += static_cast<char>(header.size() & 0xff);
  bytes += static_cast<char>(header.size() >> 8);
  bytes += header;
  const std::size_t data_offset = bytes.size();
  bytes.resize(data_offset + samples.size_bytes());
  if (!samples.empty()) std::memcpy(bytes.data() + data_offset, samples.data(), samples.size_bytes());
  return bytes;
}

void WriteNpy(const fs::path& path, std::span<const float> samples) { WriteFileAtomically(path, EncodeNpy(samples)); }

// ---------------------------------------------------------------------------------------------
// CSV

Waveform ParseCsv(std::string_view text, const std::string& name) {
  constexpr std::string_view kUtf8ByteOrderMark = "\xef\xbb\xbf";
  if (text.substr(0, kUtf8ByteOrderMark.size()) == kUtf8ByteOrderMark) text.remove_prefix(kUtf8ByteOrderMark.size());

  std::vector<double> times, values;
  std::vector<std::size_t> lines_of;  // file line of each row, for messages
  std::vector<std::string_view> header;
  std::size_t columns = 0;  // fixed by the first data row
  std::size_t header_line = 0;

  const auto lines = SplitLines(text);
  for (std::size_t index = 0; index < lines.size(); ++index) {
    const std::size_t line = index + 1;
    auto fail = [&](const std::string& problem) { return InputError::AtLine(name, line, problem); };
    const std::string_view row = Trim(lines[index]);
    if (row.empty() || row.front() == '#') continue;
    const auto fields = SplitFields(row);

    if (header_line == 0 && columns == 0) {
      // A header names its columns; a first row that merely fails to parse is an error below.
      const bool names_columns =
          std::isalpha(static_cast<unsigned char>(fields.front().empty() ? '0' : fields.front()[0]));
      if (names_columns && !ParseNumber(fields.front())) {
        header = fields;
        header_line = line;
        continue;
      }
    }
    if (columns == 0) {
      columns = fields.size();
      if (columns > 2) throw fail(std::to_string(columns) + " columns (expected value, or time,value)");
      if (header_line != 0 && header.size() != columns) {
        throw InputError::AtLine(
            name, header_line,
            "header has " + std::to_string(header.size()) + " columns but the data have " + std::to_string(columns));
      }
    } else if (fields.size() != columns) {
      throw fail(std::to_string(fields.size()) + " fields where the rows above have " + std::to_string(columns));
    }
    if (values.size() == kMaxWaveformSamples) {
      throw fail(fmt::format("more than {} samples (the longest waveform eqbench reads)", kMaxWaveformSamples));
    }

    std::array<double, 2> numbers{};
    for (std::size_t i = 0; i < columns; ++i) {
      if (fields[i].empty()) throw fail("empty field");
      const auto number = ParseNumber(fields[i]);
      if (!number) throw fail("'" + std::string(fields[i]) + "' is not a number");
      numbers[i] = *number;
    }
    const bool has_time = columns == 2;
    const double value = numbers[has_time ? 1 : 0];
    auto sample = [&] { return "sample " + std::to_string(values.size()); };
    if (!std::isfinite(value)) throw fail(sample() + " is " + NonFiniteName(value));
    if (has_time) {
      if (!std::isfinite(numbers[0])) throw fail("time of " + sample() + " is " + NonFiniteName(numbers[0]));
      times.push_back(numbers[0]);
    }
    values.push_back(value);
    lines_of.push_back(line);
  }
  if (values.empty()) throw InputError(name, "no data");

  // The units: the header's, else seconds and volts.
  const bool has_time = columns == 2;
  const bool has_header = header_line != 0;
  const Unit* time_unit = has_time && has_header ? HeaderUnit(header[0], Quantity::kTime, name, header_line) : nullptr;
  const Unit* value_unit = has_header ? HeaderUnit(header.back(), Quantity::kVoltage, name, header_line) : nullptr;
  const double volts_per_unit = value_unit ? value_unit->scale : 1.0;

  Waveform waveform;
  waveform.samples_v.resize(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    const double volts = values[i] * volts_per_unit;
    auto fail = [&](const std::string& problem) { return InputError::AtLine(name, lines_of[i], problem); };
    if (!(std::abs(volts) <= kMaxAbsSignalV)) {
      throw fail(fmt::format("sample {} is {} V, beyond the {} V a signal may reach{}", i, NumberText(volts),
                             NumberText(kMaxAbsSignalV),
                             value_unit ? std::string()
                                        : std::string(": a value column without a unit is read as volts; name the "
                                                      "unit in the header if it is another, e.g. v_mV")));
    }
    waveform.samples_v[i] = static_cast<float>(volts);
  }

  if (has_time) {
    if (times.size() < 2)
      throw InputError::AtLine(name, lines_of.front(), "a time,value file needs two rows to define the time step");
    const double mean_step = (times.back() - times.front()) / static_cast<double>(times.size() - 1);
    std::size_t worst = 1;  // the step farthest from the mean
    for (std::size_t i = 1; i < times.size(); ++i) {
      if (!(times[i] > times[i - 1])) throw InputError::AtLine(name, lines_of[i], "time does not increase");
      const double step = times[i] - times[i - 1], worst_step = times[worst] - times[worst - 1];
      if (std::abs(step - mean_step) > std::abs(worst_step - mean_step)) worst = i;
    }
    // 1% of the mean step: times printed with a few significant digits still pass, while a
    // missing or doubled sample (a step off by 100%) is caught.
    const double kUniformityTolerance = 1e-2;
    const double deviation = std::abs((times[worst] - times[worst - 1]) / mean_step - 1);
    if (!(deviation <= kUniformityTolerance)) {
      throw InputError::AtLine(name, lines_of[worst],
                               fmt::format("non-uniform time step: {:.3g} of the mean step "
                                           "off (the tolerance is 1%)",
                                           deviation));
    }
    // A time column without a unit is in seconds only if its step is one eqbench handles: a file
    // in picoseconds read as seconds would ask for a UI of 10^12 steps.
    double dt_ps = mean_step * (time_unit ? time_unit->scale : 1e12);
    // The step is known to the rounding of the printed times: one within 1e-9 of a bound is on it
    // (1e-9 s is 1000.0000000000001 ps).
    constexpr double kBoundTolerance = 1e-9;
    if (std::abs(dt_ps / kMinDtPs - 1) <= kBoundTolerance) dt_ps = kMinDtPs;
    if (std::abs(dt_ps / kMaxDtPs - 1) <= kBoundTolerance) dt_ps = kMaxDtPs;
    if (!(dt_ps >= kMinDtPs && dt_ps <= kMaxDtPs)) {
      const std::size_t line = header_line != 0 ? header_line : lines_of[1];
      const std::string range = fmt::format("{} ps to {} ps", NumberText(kMinDtPs), NumberText(kMaxDtPs));
      if (time_unit) {
        throw InputError::AtLine(name, line,
                                 fmt::format("time step of {} ps is outside the sample spacings eqbench "
                                             "handles ({})",
                                             NumberText(dt_ps), range));
      }
      throw InputError::AtLine(
          name, line,
          fmt::format("the time column has no unit, so it is read in seconds, but a step of {} s is no sample "
                      "spacing eqbench handles ({}): {}",
                      NumberText(mean_step), range,
                      header_line != 0 ? "name the unit in the header, e.g. time_ps"
                                       : "add a header naming the units, e.g. time_ps,v_V"));
    }
    waveform.dt_ps = dt_ps;
  }
  return waveform;
}

// ---------------------------------------------------------------------------------------------
// By extension

namespace {

enum class WaveformFormat { kNpy, kCsv };

// The format of a waveform file by its extension (any case): .npy, or .csv and .txt for CSV.
std::optional<WaveformFormat> FormatOf(const fs::path& path) {
  const std::string extension = Lowercase(path.extension().string());
  if (extension == ".npy") return WaveformFormat::kNpy;
  if (extension == ".csv" || extension == ".txt") return WaveformFormat::kCsv;
  return std::nullopt;
}

// The largest waveform file read: a CSV of kMaxWaveformSamples rows of 32 characters.
constexpr std::uintmax_t kMaxWaveformFileBytes = std::uintmax_t{32} * kMaxWaveformSamples;

}  // namespace

void CheckWaveformExtension(const fs::path& path) {
  if (!FormatOf(path)) {
    throw InputError(path.string(),
                     "unknown waveform extension '" + path.extension().string() + "' (expected .npy, .csv or .txt)");
  }
}

Waveform ReadWaveform(const fs::path& path) {
  CheckWaveformExtension(path);
  std::error_code error;
  if (const std::uintmax_t size = fs::file_size(path, error); !error && size > kMaxWaveformFileBytes) {
    throw InputError(path.string(), fmt::format("{} bytes: larger than the {} bytes of the longest waveform eqbench "
                                                "reads ({} samples)",
                                                size, kMaxWaveformFileBytes, kMaxWaveformSamples));
  }
  const std::string bytes = ReadFileBytes(path);
  if (FormatOf(path) == WaveformFormat::kCsv) return ParseCsv(bytes, path.string());
  Waveform waveform = ParseNpy(std::as_bytes(std::span(bytes)), path.string());
  // .npy samples are volts: the same bounds as a CSV's.
  if (waveform.samples_v.size() > kMaxWaveformSamples) {
    throw InputError(path.string(), fmt::format("{} samples: more than the {} of the longest waveform eqbench reads",
                                                waveform.samples_v.size(), kMaxWaveformSamples));
  }
  for (std::size_t i = 0; i < waveform.samples_v.size(); ++i) {
    if (!(std::abs(waveform.samples_v[i]) <= kMaxAbsSignalV)) {
      throw InputError(path.string(), fmt::format("sample {} is {} V, beyond the {} V a signal may reach (.npy samples "
                                                  "are volts)",
                                                  i, NumberText(waveform.samples_v[i]), NumberText(kMaxAbsSignalV)));
    }
  }
  return waveform;
}

std::vector<float> ReadNpy(const fs::path& path) {
  const std::string bytes = ReadFileBytes(path);
  return ParseNpy(std::as_bytes(std::span(bytes)), path.string()).samples_v;
}

std::string EncodeCsv(std::span<const float> samples, double dt_ps) {
  std::string text = "time_ps,v_V\n";
  text.reserve(text.size() + samples.size() * 24);
  // Times at full double precision, samples with the 9 significant digits that make every float
  // read back bit for bit.
  for (std::size_t i = 0; i < samples.size(); ++i)
    fmt::format_to(std::back_inserter(text), "{},{:.9g}\n", static_cast<double>(i) * dt_ps, samples[i]);
  return text;
}

void WriteWaveform(const fs::path& path, std::span<const float> samples, double dt_ps) {
  CheckWaveformExtension(path);
  WriteFileAtomically(path, FormatOf(path) == WaveformFormat::kCsv ? EncodeCsv(samples, dt_ps) : EncodeNpy(samples));
}

}  // namespace eqbench
