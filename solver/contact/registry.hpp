// The registry of contact laws: one row per law. To add a law, write its header (a struct with
// Params/Geometry/Result/params()/evaluate()) and add one row here. The solver's loop is templated on the law.
#pragma once
#include <string_view>

#include "solver/contact/hertz_mindlin.hpp"

namespace cp {

enum class ContactLawId { HertzMindlin };

struct ContactLawRow {
  std::string_view key;  // config key [contact] law = "..."
  ContactLawId id;
  std::string_view source;
};

inline constexpr ContactLawRow kContactLaws[] = {
    {"hertz_mindlin", ContactLawId::HertzMindlin, "Ciantia et al. 2016 eqs 3-4; Hertz normal + Mindlin 8G*a tangential"},
};

}  // namespace cp
