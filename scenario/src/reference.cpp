// SPDX-License-Identifier: Apache-2.0
/// @file reference.cpp
/// docs/SCENARIO.md: the prose of scenario/SCENARIO.md.in with the limits and the key
/// tables of the schema filled in.
#include <string>

#include "corral/common/scenario_schema.h"
#include "corral/scenario/loader.h"

namespace corral::scenario {

const std::string& reference_template_text();  // embedded SCENARIO.md.in

namespace {

/// A table cell: `|` would end the cell, a newline the row.
std::string cell(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '|') {
      out += "\\|";
    } else if (c == '\n') {
      out += ' ';
    } else {
      out += c;
    }
  }
  return out;
}

std::string code(const std::string& s) {
  return s.empty() ? "" : "`" + s + "`";
}

std::string keys_markdown() {
  std::string md;
  for (const schema::SectionDoc& sec : schema::reference()) {
    md += "### " + (sec.path.empty() ? std::string("The top level") : code(sec.path)) + "\n\n";
    md += sec.doc + "\n\n";
    md += "| key | type | default | range | unit | meaning |\n";
    md += "|---|---|---|---|---|---|\n";
    for (const schema::KeyDoc& k : sec.keys) {
      md += "| " + code(k.path) + " | " + cell(k.type) + " | " +
            cell(k.default_is_value ? code(k.default_text) : k.default_text) + " | " +
            cell(k.range) + " | " + cell(k.unit) + " | " + cell(k.doc) + " |\n";
    }
    md += "\n";
  }
  while (!md.empty() && md.back() == '\n') md.pop_back();
  return md;
}

void replace_all(std::string& s, const std::string& from, const std::string& to) {
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
}

}  // namespace

std::string reference_markdown() {
  std::string md = reference_template_text();
  using namespace schema;
  replace_all(md, "@MAX_FILE_MIB@", std::to_string(kMaxFileBytes >> 20));
  replace_all(md, "@MAX_NODES@", std::to_string(kMaxNodes));
  replace_all(md, "@MAX_DEPTH@", std::to_string(kMaxDepth));
  replace_all(md, "@MAX_HUNTERS@", std::to_string(kMaxHunters));
  replace_all(md, "@MAX_HUNTER_ID@", std::to_string(kMaxHunterId));
  replace_all(md, "@MAX_COORDINATE@", number_text(kMaxCoordinate_m));
  replace_all(md, "@MAX_ARENA_SIDE@", number_text(kMaxArenaSide_m));
  replace_all(md, "@MAX_SPEED@", number_text(kMaxSpeed_mps));
  replace_all(md, "@KEYS@", keys_markdown());
  return md;
}

}  // namespace corral::scenario
