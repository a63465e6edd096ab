// SPDX-License-Identifier: Apache-2.0
/// @file census.h
/// A first pass over a YAML text with the event parser (internal to corral_scenario):
/// how many documents it holds, and whether it stays within what a scenario can need,
/// before any node tree is built. yaml-cpp's tree costs about 460 bytes per node and
/// walks aliases without limit; this pass costs nothing per node and stops at the first
/// node beyond a limit.
#pragma once

#include <yaml-cpp/mark.h>

#include <cstddef>
#include <optional>
#include <string>

namespace corral::scenario {

struct CensusLimits {
  std::size_t max_nodes;    ///< nodes, every alias counted as the nodes it stands for
  std::size_t max_depth;    ///< nested mappings and sequences
  std::size_t max_hunters;  ///< entries of the top-level `hunters` sequence
};

/// What the pass found.
struct Census {
  std::size_t documents = 0;  ///< 0, 1, or 2 meaning "more than one"
  YAML::Mark second;          ///< where the second document starts
  /// Where the text breaks a limit or the parser got stuck, and what to say there.
  std::optional<YAML::Mark> refused;
  std::string why;
  bool syntax = false;  ///< `why` is a syntax error (the stuck parser), not a limit
};

/// Counts the documents (reading at most three: in yaml-cpp 0.7 a document that starts
/// with a token the parser cannot use, a stray ',' for one, makes HandleNextDocument
/// return an empty document at the same place forever, jbeder/yaml-cpp#1040, so two lone
/// nulls at one position are that stuck state) and checks the limits.
/// @throws YAML::ParserException as the parser does.
Census take_census(const std::string& text, const CensusLimits& limits);

}  // namespace corral::scenario
