// matchstick/io/atomic_file.hpp — write a whole file atomically: the text (a string, or whatever
// a writer function streams) goes to a temporary file next to the target ("NAME.tmp.PID"), is
// flushed, and is then renamed over the target, so a reader never sees a half-written file and an
// interrupted or failed write leaves the old file intact and no temporary file behind.
// Missing parent directories are created. Errors throw std::runtime_error naming the path.
// Standard library only (no fmt), so any component or driver can use it.
#pragma once

#include <concepts>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <system_error>

#if defined(__unix__) || defined(__APPLE__)
#include <unistd.h>
#endif

namespace matchstick::io {

namespace detail {
inline long process_id() noexcept {
#if defined(__unix__) || defined(__APPLE__)
  return static_cast<long>(::getpid());
#else
  return 0;
#endif
}
} // namespace detail

/// Creates `dir` and its parents if needed; throws std::runtime_error naming it on failure.
inline void ensure_directory(const std::filesystem::path& dir) {
  if (dir.empty()) return;
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec)
    throw std::runtime_error("cannot create directory '" + dir.string() + "': " + ec.message());
}

/// Writes the file `path` by calling `write(std::ostream&)` on a stream to a temporary file in
/// the same directory, then renaming it over `path`. If `write` throws, or the stream fails, the
/// temporary file is removed, `path` is left as it was, and the error is thrown on. Lets a large
/// file (a VTK frame) be produced piece by piece instead of as one string in memory.
template <class Writer>
requires std::invocable<Writer&, std::ostream&>
void write_file_atomically(const std::filesystem::path& path, Writer&& write) {
  ensure_directory(path.parent_path());
  std::filesystem::path tmp = path;
  tmp += ".tmp." + std::to_string(detail::process_id());
  auto discard = [&tmp] {
    std::error_code ignore;
    std::filesystem::remove(tmp, ignore);
  };
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot open '" + tmp.string() + "' for writing");
    try {
      write(static_cast<std::ostream&>(out));
    } catch (...) {
      out.close();
      discard();
      throw;
    }
    out.flush();
    if (!out) {
      out.close();
      discard();
      throw std::runtime_error("write to '" + tmp.string() + "' failed");
    }
    out.close();
    if (!out) {
      discard();
      throw std::runtime_error("closing '" + tmp.string() + "' failed");
    }
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    discard();
    throw std::runtime_error("cannot rename '" + tmp.string() + "' to '" + path.string() +
                             "': " + ec.message());
  }
}

/// Writes `text` to `path` through a temporary file in the same directory and a rename.
inline void write_file_atomically(const std::filesystem::path& path, std::string_view text) {
  write_file_atomically(path, [text](std::ostream& out) {
    out.write(text.data(), static_cast<std::streamsize>(text.size()));
  });
}

} // namespace matchstick::io
