#pragma once
// Input files of every kind (scenes, form diagrams, meshes, heightmaps, `blocks --from` reports):
// the checks that come before any byte is read, so that a device (/dev/zero), a FIFO, a folder, a
// path longer than the system's limit or a file too large to be an input is a one-line error
// instead of a hang, a misleading parse error or an exhausted memory.
#include <cstdint>
#include <string>

#include "generator/core/limits.h"

namespace masonry {

/// `path` shortened for messages: long paths keep their first and last 60 characters.
std::string shown_path(const std::string& path);

/// Checks that `path` names an existing regular file of at most `max_bytes` bytes. Messages read
/// "<path>: <what>: <problem>", or "<where>: <what> '<path>': <problem>" when the file is named
/// inside another input (`where` = "scene.json: /target/mesh").
/// \throws InvalidInput (path too long, not a regular file, too large), IoError (missing).
void check_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes,
                      const std::string& where = "");

/// check_input_file, then the whole file. \throws InvalidInput, IoError (unreadable).
std::string read_input_file(const std::string& path, const std::string& what, std::uintmax_t max_bytes,
                            const std::string& where = "");

}  // namespace masonry
