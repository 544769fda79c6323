#pragma once
// Helpers of the CLI tests: run the binary, scan outputs for non-finite numbers.
#include <sys/wait.h>

#include <array>
#include <cctype>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iterator>
#include <string>

namespace masonry::test {

struct Result {
  int code = -1;       ///< exit code; 128 + signal when killed
  std::string output;  ///< stdout and stderr, or stderr alone for run_stderr
};

/// Runs `masonry ARGS` through the shell, stdout and stderr together.
inline Result run_cli(const std::string& args, const std::string& redirect = "2>&1") {
  Result r;
  const std::string cmd = std::string(MASONRY_BINARY) + " " + args + " " + redirect;
  FILE* p = popen(cmd.c_str(), "r");
  std::array<char, 4096> buf{};
  while (p && fgets(buf.data(), int(buf.size()), p)) r.output += buf.data();
  const int status = p ? pclose(p) : -1;
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + (WIFSIGNALED(status) ? WTERMSIG(status) : 0);
  return r;
}

/// The whole file (empty when it cannot be opened).
inline std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

/// The first word "nan", "inf" or "infinity" (any case, any sign) standing alone in `text`, with
/// its surroundings; empty when there is none ("infeasible" is a word of its own).
inline std::string nonfinite_token(const std::string& text) {
  auto word = [](char c) { return std::isalnum(static_cast<unsigned char>(c)) || c == '_'; };
  std::string low(text);
  for (char& c : low) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  for (size_t i = 0; i < low.size(); ++i) {
    if (i > 0 && word(low[i - 1])) continue;
    for (const char* tok : {"infinity", "inf", "nan"}) {
      const size_t n = std::strlen(tok);
      if (low.compare(i, n, tok) == 0 && (i + n == low.size() || !word(low[i + n])))
        return text.substr(i >= 20 ? i - 20 : 0, n + 40);
    }
  }
  return {};
}

}  // namespace masonry::test
