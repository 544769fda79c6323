#pragma once
// Shared by the libFuzzer targets (tests/fuzz, scripts/fuzz.sh): a private scratch folder for the
// files a reader takes by path, and the one rule every target checks — a reader either returns or
// throws masonry::InvalidInput / IoError (exit 3 / 4 in the CLI). Any other exception would be
// "internal" (exit 1) in the CLI: the target aborts so that libFuzzer records the input.
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <string>
#include <typeinfo>

#include "generator/core/errors.h"

namespace masonry::fuzz {

inline const std::filesystem::path& scratch() {
  static const std::filesystem::path dir = [] {
    auto d = std::filesystem::temp_directory_path() / ("masonry-fuzz-" + std::to_string(::getpid()));
    std::filesystem::create_directories(d);
    return d;
  }();
  return dir;
}

inline std::string write_file(const std::string& name, const char* data, size_t size) {
  const auto p = scratch() / name;
  std::ofstream(p, std::ios::binary).write(data, static_cast<std::streamsize>(size));
  return p.string();
}

/// Runs `f`; input errors are the expected outcome of most inputs, anything else aborts.
template <class F>
void expect_clean(F&& f) {
  try {
    f();
  } catch (const masonry::InvalidInput&) {
  } catch (const masonry::IoError&) {
  } catch (const std::exception& e) {
    std::fprintf(stderr, "fuzz: not an input error: %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  }
}

}  // namespace masonry::fuzz
