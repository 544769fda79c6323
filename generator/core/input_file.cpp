#include "generator/core/input_file.h"

#include <sys/stat.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

#include "generator/core/errors.h"

namespace masonry {

std::string shown_path(const std::string& path) {
  if (path.size() <= 140) return path;
  return path.substr(0, 60) + "..." + path.substr(path.size() - 60) + " (" + std::to_string(path.size()) + " characters)";
}

namespace {
std::string subject(const std::string& path, const std::string& what, const std::string& where) {
  return where.empty() ? shown_path(path) + ": " + what : where + ": " + what + " '" + shown_path(path) + "'";
}
}  // namespace

void check_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes, const std::string& where) {
  const std::string s = subject(path, what, where);
  if (path.empty()) throw InvalidInput((where.empty() ? what : where + ": " + what) + ": empty path");
  if (path.size() > kMaxPathLength) throw InvalidInput(s + ": path longer than " + std::to_string(kMaxPathLength) + " characters");
  if (path.find('\0') != std::string::npos) throw InvalidInput(s + ": path contains a NUL character");
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) {
    const int err = errno;
    if (err == ENAMETOOLONG) throw InvalidInput(s + ": a path component is longer than the file system allows");
    throw IoError(s + ": cannot open (" + std::strerror(err) + ")");
  }
  if (S_ISDIR(st.st_mode)) throw InvalidInput(s + ": is a folder, not a file");
  if (!S_ISREG(st.st_mode)) throw InvalidInput(s + ": is not a regular file (a device, FIFO or socket)");
  if (static_cast<std::uintmax_t>(st.st_size) > max_bytes)
    throw InvalidInput(s + ": has " + std::to_string(st.st_size) + " bytes (at most " + std::to_string(max_bytes) + ")");
}

std::string read_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes, const std::string& where) {
  check_input_file(path, what, max_bytes, where);
  std::ifstream in(path, std::ios::binary);
  if (!in) throw IoError(subject(path, what, where) + ": cannot open (" + std::strerror(errno) + ")");
  std::ostringstream ss;
  ss << in.rdbuf();
  if (in.bad()) throw IoError(subject(path, what, where) + ": cannot read");
  return ss.str();
}

}  // namespace masonry
