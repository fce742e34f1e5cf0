// The key reference and templates of every file kind, generated from the schema: `crushprobe keys` (the text of
// docs/keys.md, kept current by tests/test_config.cpp) and `crushprobe default-config [job|campaign|targets]`.
#pragma once
#include <string>

namespace cp {

std::string key_reference();      // markdown: one table per file kind, every key with type, unit, range, default, doc
std::string campaign_template();  // a campaign file with every key (a prepared state; optional sections commented)
std::string targets_template();   // a calibration targets file with every key

}  // namespace cp
