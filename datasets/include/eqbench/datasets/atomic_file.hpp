// Writing files so that a failure never leaves a half-written result behind.
#pragma once

#include <filesystem>
#include <functional>
#include <ostream>
#include <string_view>

namespace eqbench {

// Writes `path` by calling `write` on a stream to a temporary file in the same folder, then
// renames it over `path`. On any failure the temporary file is removed and `path` is left
// untouched: a stream or rename failure throws an InputError naming `path`, and an exception
// thrown by `write` itself propagates unchanged.
void WriteFileAtomically(const std::filesystem::path& path, const std::function<void(std::ostream&)>& write);

// Convenience for text and binary blobs.
void WriteFileAtomically(const std::filesystem::path& path, std::string_view bytes);

}  // namespace eqbench
