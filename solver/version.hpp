// The version of this build: "<project version> (git <commit>[-dirty])", written into every output's metadata.
#pragma once

namespace cp {
const char* version_string();
}  // namespace cp
