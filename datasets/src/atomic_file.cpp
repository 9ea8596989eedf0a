#include "eqbench/datasets/atomic_file.hpp"

#include <fstream>
#include <random>
#include <string>
#include <system_error>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench {

namespace fs = std::filesystem;

void WriteFileAtomically(const fs::path& path, const std::function<void(std::ostream&)>& write) {
  std::random_device entropy;
  fs::path tmp = path;
  tmp += ".tmp-" + std::to_string(entropy());
  try {
    {
      std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
      if (!out) throw InputError(path.string(), "cannot open for writing");
      write(out);
      out.flush();
      if (!out) throw InputError(path.string(), "write failed (disk full?)");
    }
    std::error_code ec;
    fs::rename(tmp, path, ec);
    if (ec) throw InputError(path.string(), "cannot rename temporary file: " + ec.message());
  } catch (...) {
    std::error_code ignored;
    fs::remove(tmp, ignored);
    throw;
  }
}

void WriteFileAtomically(const fs::path& path, std::string_view bytes) {
  WriteFileAtomically(path,
                      [&](std::ostream& out) { out.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

}  // namespace eqbench
