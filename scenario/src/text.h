// SPDX-License-Identifier: Apache-2.0
/// @file text.h
/// Text checks and quoting for the loader's messages (internal to corral_scenario).
#pragma once

#include <string>

namespace corral::scenario::text {

/// What is wrong with `s` as a printable UTF-8 text (empty: nothing): invalid UTF-8
/// (an overlong form, a surrogate, a stray byte), or a control character (C0, DEL, C1).
std::string printable_problem(const std::string& s);

/// A message stays one line and shows no raw control character or invalid byte: "\n",
/// "\t", "\r" as written, any other control or invalid byte as "\xNN".
std::string one_line(const std::string& s);

/// A scalar as quoted in a message: cut after 40 bytes (at a character boundary).
std::string quote(const std::string& s);

}  // namespace corral::scenario::text
