// SPDX-License-Identifier: Apache-2.0
/// @file read_file.h
/// Reading a scenario or rule file without trusting the path (internal to
/// corral_scenario): only a regular file, at most a given size, never blocking.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace corral::scenario {

/// The whole text of the regular file at `path`, or nullopt with `why` set: "no such
/// file", "a directory, not a file", "not a regular file (a FIFO)", "larger than 16 MiB
/// (N bytes)", "cannot be read (strerror)". A FIFO, a device (/dev/zero) or a symlink
/// to one is refused before a byte is read: opened without blocking, judged by fstat of
/// what was opened (so no race between a check and the open).
std::optional<std::string> read_regular_file(const std::string& path, std::size_t max_bytes,
                                             std::string& why);

}  // namespace corral::scenario
